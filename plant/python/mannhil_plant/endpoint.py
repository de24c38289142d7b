"""The plant's side of the transport: iceoryx2 services, ports, handshake, clock.

It opens the four services of a run, ``mannhil/<run_id>/{hello,hello_ack,state,control}``,
with exactly the QoS the controller uses (docs/protocol.md §1.2), offers the
run with a :class:`~mannhil_plant.wire.Hello` and waits for the
:class:`~mannhil_plant.wire.HelloAck`.
"""

import ctypes
import resource
import time
from typing import Callable, NamedTuple, Tuple

import iceoryx2 as iox2

from . import wire

#: Subscriber ring of the ``state`` and ``control`` services (safe overflow).
STEP_BUFFER = 4
#: Subscribers allowed on every service: the peer plus one observer.
MAX_SUBSCRIBERS = 2
#: How long a handshake wait sleeps between two looks, s.
HANDSHAKE_POLL_S = 200e-6

#: A pause shorter than this cannot hide a stall, so its kind is not read, ns.
SLOW_NS = 50_000

_now = time.clock_gettime_ns
_MONO = time.CLOCK_MONOTONIC
_cpu = time.thread_time_ns
_getrusage = resource.getrusage
_RUSAGE_THREAD = resource.RUSAGE_THREAD


def now_ns() -> int:
    """``CLOCK_MONOTONIC`` time in nanoseconds (the clock both processes share)."""
    return _now(_MONO)


class Usage(NamedTuple):
    """One reading of the calling thread's scheduler accounting."""

    #: CPU time the thread has run, ns (``CLOCK_THREAD_CPUTIME_ID``).
    cpu_ns: int
    #: Times the thread gave up its CPU by itself (blocked, slept, yielded).
    voluntary: int
    #: Times the kernel took its CPU for another task.
    involuntary: int


def thread_usage() -> Usage:
    """The calling thread's usage now: its CPU clock and ``getrusage(RUSAGE_THREAD)``'s switches.

    The CPU time is not getrusage's: that one has µs resolution and was seen
    to jump by 1.8 ms over a 100 µs spin without any context switch.
    """
    r = _getrusage(_RUSAGE_THREAD)
    return Usage(_cpu(), r.ru_nvcsw, r.ru_nivcsw)


def pause_kind(before: Usage, after: Usage) -> int:
    """Why the thread paused between two readings, as a ``wire.KIND_*``.

    A voluntary switch means it blocked by itself (I/O, a sleep, a lock):
    its own time, untold. Else an involuntary switch means another task ran;
    no switch at all, the hypervisor.
    """
    if after.voluntary > before.voluntary:
        return wire.KIND_UNTOLD
    if after.involuntary > before.involuntary:
        return wire.KIND_PREEMPTED
    return wire.KIND_HYPERVISOR


def off_cpu(before: Usage, after: Usage, wall_ns: int) -> Tuple[int, int]:
    """``(ns, kind)``: the time off the CPU in ``wall_ns`` of wall time between two readings.

    Time the thread blocked by itself is its own, so it counts 0 (untold).
    """
    kind = pause_kind(before, after)
    ns = 0 if kind == wire.KIND_UNTOLD else max(wall_ns - (after.cpu_ns - before.cpu_ns), 0)
    return (ns, kind) if ns else (0, wire.KIND_UNTOLD)


class Wake(NamedTuple):
    """What :func:`sleep_until_then_spin` reached."""

    #: The time reached, ns.
    at_ns: int
    #: The longest time the caller did not run on the way, ns.
    gap_ns: int
    #: The kind of that gap, a ``wire.KIND_*``.
    kind: int


def sleep_until_then_spin(deadline_ns: int, spin_ns: int) -> Wake:
    """Sleeps until ``spin_ns`` before ``deadline_ns``, then spins to it.

    The gap is an oversleep (untold) or a pause in the spin, as the Rust
    ``sleep_until_then_spin`` measures it. The usage is read once the sleep
    returned and, after a spin gap of at least :data:`SLOW_NS`, again, to
    tell that gap's kind.
    """
    sleep_until = deadline_ns - spin_ns
    ahead = sleep_until - _now(_MONO)
    if ahead > 0:
        time.sleep(ahead / 1e9)
    # Read after the sleep returned, so the sleep's own switch is not counted.
    mark = thread_usage()
    last = _now(_MONO)
    oversleep = max(last - sleep_until, 0) if ahead > 0 else 0
    gap = 0
    while True:
        t = _now(_MONO)
        if t - last > gap:
            gap = t - last
        last = t
        if t >= deadline_ns:
            break
    if gap <= oversleep:
        return Wake(t, oversleep, wire.KIND_UNTOLD)
    kind = pause_kind(mark, thread_usage()) if gap >= SLOW_NS else wire.KIND_UNTOLD
    return Wake(t, gap, kind)


class PlantError(Exception):
    """The run cannot go on; ``code`` is the wire ``end_code`` the plant ends with."""

    def __init__(self, code: int, text: str) -> None:
        super().__init__(text)
        self.code = code


def accepted(ack: wire.HelloAck) -> wire.HelloAck:
    """``ack`` if the controller accepted the run; else a ``failed`` :class:`PlantError`
    with its reason (either transport's handshake)."""
    if ack.accepted == 0:
        raise PlantError(wire.END_FAILED, f"the controller refused the run: {ack.reason_str()}")
    return ack


def service_name(run_id: int, leaf: str) -> "iox2.ServiceName":
    """``mannhil/<run_id as 16 lower-case hex digits>/<leaf>``."""
    return iox2.ServiceName.new(f"mannhil/{run_id:016x}/{leaf}")


def create_node(name: str) -> "iox2.Node":
    """An iceoryx2 IPC node with signal handling off (the SDK handles signals), after
    removing what dead nodes left behind."""
    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    node = (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new(name))
        .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
        .create(iox2.ServiceType.Ipc)
    )
    node.try_cleanup_dead_nodes()
    return node


def hello_service(node, run_id: int, leaf: str, payload: type):
    """Opens (or creates) ``hello`` or ``hello_ack``: no header, buffer 1, history 1."""
    return (
        node.service_builder(service_name(run_id, leaf))
        .publish_subscribe(payload)
        .subscriber_max_buffer_size(1)
        .enable_safe_overflow(True)
        .history_size(1)
        .max_publishers(1)
        .max_subscribers(MAX_SUBSCRIBERS)
        .open_or_create()
    )


def step_service(node, run_id: int, leaf: str, payload: type):
    """Opens (or creates) ``state`` or ``control``: a StepHeader, buffer 4, history 0."""
    return (
        node.service_builder(service_name(run_id, leaf))
        .publish_subscribe(payload)
        .user_header(wire.StepHeader)
        .subscriber_max_buffer_size(STEP_BUFFER)
        .enable_safe_overflow(True)
        .history_size(0)
        .max_publishers(1)
        .max_subscribers(MAX_SUBSCRIBERS)
        .open_or_create()
    )


class Endpoint:
    """The plant's iceoryx2 node, its four services and ports (QoS as the controller's)."""

    #: The loop busy-polls ``control_sub`` (shared memory: nothing else needs the core).
    blocking = False

    def __init__(self, run_id: int) -> None:
        self.run_id = run_id
        self.node = create_node("mannhil-plant-py")
        self.hello_svc = hello_service(self.node, run_id, "hello", wire.Hello)
        self.ack_svc = hello_service(self.node, run_id, "hello_ack", wire.HelloAck)
        self.state_svc = step_service(self.node, run_id, "state", wire.StateMsg)
        self.control_svc = step_service(self.node, run_id, "control", wire.ControlMsg)
        self.hello_pub = self.hello_svc.publisher_builder().create()
        self.ack_sub = self.ack_svc.subscriber_builder().history_request(1).create()
        self.state_pub = self.state_svc.publisher_builder().max_loaned_samples(1).create()
        self.control_sub = self.control_svc.subscriber_builder().create()
        self.next_seq = 0
        self.protocol_version = wire.PROTOCOL_VERSION

    def handshake(self, hello: wire.Hello, timeout_s: float,
                  stopped: Callable[[], bool]) -> wire.HelloAck:
        """Offers the run and returns the controller's answer.

        Raises :class:`PlantError` on a refusal, when no answer comes within
        ``timeout_s``, or when ``stopped()`` turns true (a signal).
        """
        self.hello_pub.send_copy(hello)
        deadline = now_ns() + int(timeout_s * 1e9)
        while True:
            # A history-1 service delivers its history to a late subscriber
            # only when the publisher updates its connections.
            self.hello_pub.update_connections()
            sample = self.ack_sub.receive()
            if sample is not None:
                ack = wire.HelloAck()
                ctypes.memmove(ctypes.byref(ack), sample.payload_ptr, ctypes.sizeof(ack))
                sample.delete()
                return accepted(ack)
            if stopped():
                raise PlantError(wire.END_INTERRUPTED, "interrupted during the handshake")
            if now_ns() >= deadline:
                raise PlantError(
                    wire.END_PEER_GONE,
                    f"no controller answered within {timeout_s:g} s (--startup-timeout-s): "
                    f"is `mannhil run` waiting on run {self.run_id:016x}?",
                )
            time.sleep(HANDSHAKE_POLL_S)

    def loan_state(self):
        """Loans a zeroed state sample; returns ``(sample, payload)`` to fill and :meth:`send`."""
        sample = self.state_pub.loan_uninit()
        ctypes.memset(sample.payload_ptr, 0, ctypes.sizeof(wire.StateMsg))
        return sample, sample.payload().contents

    def send(self, sample, tick: int, tick_ns: int, flags: int = 0) -> int:
        """Stamps the header of a loaned state sample and sends it; returns its ``seq``."""
        hdr = sample.user_header().contents
        seq = self.next_seq
        hdr.protocol_version = self.protocol_version
        hdr.flags = flags
        hdr.run_id = self.run_id
        hdr.seq = seq
        hdr.tick = tick
        hdr.tick_time_ns = tick_ns
        hdr.publish_ns = _now(_MONO)
        sample.assume_init().send()
        self.next_seq = seq + 1
        return seq

    def controller_alive(self, thorough: bool = True) -> bool:
        """False once the controller closed its publisher or (``thorough``) its process died.

        The quick look reads one counter (< 1 µs); the thorough one lists
        the service's nodes (~0.2 ms in Python), so the loop takes it only
        after a silence.
        """
        if self.control_svc.dynamic_config.number_of_publishers == 0:
            return False
        return not thorough or not any(
            isinstance(s, iox2.NodeState.Dead) for s in self.control_svc.nodes
        )

    def close(self) -> None:
        """Nothing to flush: a sent sample is already in shared memory."""
