"""The external plant's loop: handshake, clock, deadlines, hold/discard, END.

It follows ``harness/src/run/plant_loop.rs`` (the built-in plant) and
docs/protocol.md step by step:

1. open the four services of the run ``mannhil/<run_id>/{hello,hello_ack,state,control}``
   with exactly the QoS the controller uses;
2. send :class:`~mannhil_plant.wire.Hello` and wait for the
   :class:`~mannhil_plant.wire.HelloAck`; a refusal ends the plant with its reason;
3. every tick ``k``: wake (realtime: on the absolute ``CLOCK_MONOTONIC`` tick,
   sleep then spin; lockstep: at once), publish ``x_k``, wait for the control
   answering it until the deadline (realtime: one period after the tick;
   lockstep: for ever, watching that the controller still lives), hold the
   last ``u`` on a miss, discard late controls, integrate one period;
4. after the last tick publish a state with ``FLAG_END`` and ``tick = steps``.
"""

import ctypes
import math
import os
import signal
import time
from dataclasses import dataclass
from typing import List, Optional

import iceoryx2 as iox2

from . import wire
from .model import Plant, StepCommand, example

#: Subscriber ring of the ``state`` and ``control`` services (safe overflow).
STEP_BUFFER = 4
#: Subscribers allowed on every service: the peer plus one observer.
MAX_SUBSCRIBERS = 2
#: How long a handshake wait sleeps between two looks, s.
HANDSHAKE_POLL_S = 200e-6
#: How often a plant waiting for a control checks that the controller lives, ns.
PEER_CHECK_NS = 50_000_000
#: A hanging plant (``--fault hang``) lingers at most this long, s, so a test never leaks it.
HANG_LIMIT_S = 60.0
#: The fault kinds of the hidden ``--fault KIND@TICK`` test option.
FAULTS = ("wrong-seq", "wrong-run-id", "wrong-version", "nan-state", "hang", "die")

_now = time.clock_gettime_ns
_MONO = time.CLOCK_MONOTONIC


def now_ns() -> int:
    """``CLOCK_MONOTONIC`` time in nanoseconds (the clock both processes share)."""
    return _now(_MONO)


def sleep_until_then_spin(deadline_ns: int, spin_ns: int) -> int:
    """Sleeps until ``spin_ns`` before ``deadline_ns``, spins to it; returns the wake time."""
    ahead = deadline_ns - spin_ns - _now(_MONO)
    if ahead > 0:
        time.sleep(ahead / 1e9)
    while True:
        t = _now(_MONO)
        if t >= deadline_ns:
            return t


class PlantError(Exception):
    """The run failed: refused, timed out, the controller vanished, or broke the protocol."""


@dataclass
class Options:
    """Everything the plant needs to run; the command line fills it (see ``--help``)."""

    run_id: int
    example: int = 1
    rate_hz: float = 1000.0
    duration_s: float = 50.0
    clock: str = "lockstep"
    substeps: int = 10
    amplitude_deg: float = 3.0
    startup_timeout_s: float = 10.0
    deadline_periods: float = 1.0
    spin_us: float = 300.0
    fault: Optional[str] = None
    fault_tick: int = 0

    @property
    def realtime(self) -> bool:
        """Whether the plant runs on the wall clock (else lockstep)."""
        return self.clock == "realtime"

    @property
    def steps(self) -> int:
        """Ticks in the run, ``round(duration_s · rate_hz)`` like the harness."""
        return int(round(self.duration_s * self.rate_hz))

    @property
    def period_ns(self) -> int:
        """The period in whole nanoseconds, like the harness."""
        return int(round(1e9 / self.rate_hz))


@dataclass
class Outcome:
    """What the plant did: how it ended and its counters."""

    ending: str
    ticks: int
    misses: int
    late_discarded: int
    skipped: int
    max_gap_ns: int

    def summary(self) -> str:
        """One line for the terminal."""
        return (
            f"mannhil_plant: {self.ending} after {self.ticks} ticks; misses {self.misses}, "
            f"late discarded {self.late_discarded}, skipped {self.skipped}, "
            f"longest wait gap {self.max_gap_ns / 1e3:.0f} µs"
        )


def service_name(run_id: int, leaf: str) -> "iox2.ServiceName":
    """``mannhil/<run_id as 16 lower-case hex digits>/<leaf>``."""
    return iox2.ServiceName.new(f"mannhil/{run_id:016x}/{leaf}")


class Endpoint:
    """The plant's iceoryx2 node, its four services and ports (QoS as the controller's)."""

    def __init__(self, run_id: int) -> None:
        iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
        self.run_id = run_id
        self.node = (
            iox2.NodeBuilder.new()
            .name(iox2.NodeName.new("mannhil-plant-py"))
            .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc)
        )
        self.node.try_cleanup_dead_nodes()
        self.hello_svc = self._hello_service("hello", wire.Hello)
        self.ack_svc = self._hello_service("hello_ack", wire.HelloAck)
        self.state_svc = self._step_service("state", wire.StateMsg)
        self.control_svc = self._step_service("control", wire.ControlMsg)
        self.hello_pub = self.hello_svc.publisher_builder().create()
        self.ack_sub = self.ack_svc.subscriber_builder().history_request(1).create()
        self.state_pub = self.state_svc.publisher_builder().max_loaned_samples(1).create()
        self.control_sub = self.control_svc.subscriber_builder().create()
        self.next_seq = 0
        self.protocol_version = wire.PROTOCOL_VERSION

    def _hello_service(self, leaf: str, payload: type):
        return (
            self.node.service_builder(service_name(self.run_id, leaf))
            .publish_subscribe(payload)
            .subscriber_max_buffer_size(1)
            .enable_safe_overflow(True)
            .history_size(1)
            .max_publishers(1)
            .max_subscribers(MAX_SUBSCRIBERS)
            .open_or_create()
        )

    def _step_service(self, leaf: str, payload: type):
        return (
            self.node.service_builder(service_name(self.run_id, leaf))
            .publish_subscribe(payload)
            .user_header(wire.StepHeader)
            .subscriber_max_buffer_size(STEP_BUFFER)
            .enable_safe_overflow(True)
            .history_size(0)
            .max_publishers(1)
            .max_subscribers(MAX_SUBSCRIBERS)
            .open_or_create()
        )

    def handshake(self, hello: wire.Hello, timeout_s: float) -> None:
        """Offers the run and waits for the answer; raises :class:`PlantError` if refused."""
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
                if ack.accepted == 0:
                    raise PlantError(f"the controller refused the run: {ack.reason_str()}")
                return
            if now_ns() >= deadline:
                raise PlantError(
                    f"no controller answered within {timeout_s} s (--startup-timeout-s): "
                    f"is `mannhil run … --plant external` waiting on run {self.run_id:016x}?"
                )
            time.sleep(HANDSHAKE_POLL_S)

    def publish_state(self, fill, tick: int, tick_ns: int, flags: int = 0) -> int:
        """Loans a state sample, lets ``fill(payload)`` write it, stamps the header, sends it.

        Returns the sequence number used.
        """
        sample = self.state_pub.loan_uninit()
        ctypes.memset(sample.payload_ptr, 0, ctypes.sizeof(wire.StateMsg))
        fill(sample.payload().contents)
        hdr = sample.user_header().contents
        seq = self.next_seq
        hdr.protocol_version = self.protocol_version
        hdr.flags = flags
        hdr.run_id = self.run_id
        hdr.seq = seq
        hdr.tick = tick
        hdr.tick_time_ns = tick_ns
        hdr.publish_ns = now_ns()
        sample.assume_init().send()
        self.next_seq += 1
        return seq

    def controller_alive(self) -> bool:
        """False once the controller closed its publisher or its process died."""
        if self.control_svc.dynamic_config.number_of_publishers == 0:
            return False
        return not any(isinstance(s, iox2.NodeState.Dead) for s in self.control_svc.nodes)


class PlantLoop:
    """One run of the plant against a controller (see the module docstring)."""

    def __init__(self, options: Options) -> None:
        self.o = options
        self.h = 1.0 / options.rate_hz
        self.plant = Plant(example(options.example), self.h, options.substeps)
        self.command = StepCommand.from_degrees(options.amplitude_deg)
        self.held_u: List[float] = [0.0] * self.plant.m
        self.misses = 0
        self.late_discarded = 0
        self.skipped = 0
        self.max_gap_ns = 0
        self.tick_gap_ns = 0
        self.prev_status = wire.PREV_NONE
        self.prev_receive_ns = 0
        self.endpoint: Optional[Endpoint] = None
        self.fault = options.fault

    def hello(self) -> wire.Hello:
        """The handshake offer of this plant."""
        h = wire.Hello()
        h.protocol_version = wire.PROTOCOL_VERSION
        h.n = self.plant.n
        h.m = self.plant.m
        h.clock_mode = wire.CLOCK_REALTIME if self.o.realtime else wire.CLOCK_LOCKSTEP
        h.rate_hz = self.o.rate_hz
        h.run_id = self.o.run_id
        wire.put_str(h.iceoryx2_version, wire.ICEORYX2_VERSION)
        return h

    def run(self) -> Outcome:
        """Opens the endpoint, shakes hands and runs every tick; raises :class:`PlantError`."""
        self.endpoint = Endpoint(self.o.run_id)
        self.endpoint.handshake(self.hello(), self.o.startup_timeout_s)
        period = self.o.period_ns
        deadline_ns = int(self.o.deadline_periods * period)
        spin_ns = int(self.o.spin_us * 1e3)
        steps = self.o.steps
        start_ns = now_ns() + 2 * max(period, 1_000_000)
        ending = "complete"
        tick = 0
        try:
            while tick < steps:
                if self.o.realtime:
                    tick_ns = start_ns + tick * period
                    wake_ns = sleep_until_then_spin(tick_ns, spin_ns)
                    if wake_ns >= tick_ns + deadline_ns:
                        # Woke after the whole deadline: skip the tick, hold u.
                        self.skipped += 1
                        self.miss()
                        self.advance()
                        tick += 1
                        continue
                    wait_until = tick_ns + deadline_ns
                else:
                    wake_ns = tick_ns = now_ns()
                    wait_until = None
                if not self.exchange(tick, tick_ns, wake_ns, wait_until):
                    ending = "ended by the controller"
                    break
                self.advance()
                tick += 1
        except KeyboardInterrupt:
            ending = "interrupted"
        self.publish(tick, now_ns(), now_ns(), wire.FLAG_END)
        return Outcome(ending, tick, self.misses, self.late_discarded, self.skipped, self.max_gap_ns)

    def miss(self) -> None:
        """Counts a missed deadline; the held control stays."""
        self.misses += 1
        self.prev_status = wire.PREV_MISSED
        self.prev_receive_ns = 0

    def advance(self) -> None:
        """Integrates one period with the held control (zero-order hold)."""
        s = self.command.value(self.plant.time())
        self.plant.advance(self.held_u, s)

    def publish(self, tick: int, tick_ns: int, wake_ns: int, flags: int = 0) -> int:
        """Publishes ``x_k`` and the counters; returns the sequence number."""
        t = self.plant.time()
        s = self.command.value(t)
        f = self.plant.uncertainty_now()
        x = self.plant.x
        n, m = self.plant.n, self.plant.m
        fault = None
        if self.fault is not None and tick >= self.o.fault_tick and flags == 0:
            # The first state published at or after the fault's tick (a
            # realtime plant may skip the tick itself).
            fault, self.fault = self.fault, None

        def fill(msg: wire.StateMsg) -> None:
            msg.t = t
            msg.s = s
            msg.n = n
            msg.m = m
            for i in range(n):
                msg.x[i] = x[i]
            for j in range(m):
                msg.f[j] = f
            if fault == "nan-state":
                msg.x[0] = math.nan
            msg.wake_ns = wake_ns
            msg.prev_control_receive_ns = self.prev_receive_ns
            msg.max_gap_ns = self.tick_gap_ns
            msg.misses = self.misses
            msg.late_discarded = self.late_discarded
            msg.prev_status = self.prev_status

        ep = self.endpoint
        if fault is not None:
            inject(fault, ep)
        return ep.publish_state(fill, tick, tick_ns, flags)

    def exchange(self, tick: int, tick_ns: int, wake_ns: int, wait_until: Optional[int]) -> bool:
        """Publishes the state of ``tick`` and waits for its control.

        ``wait_until`` is the deadline (``None`` in lockstep: wait for ever).
        Returns False when the controller ended the run.
        """
        seq = self.publish(tick, tick_ns, wake_ns)
        self.tick_gap_ns = 0
        sub = self.endpoint.control_sub
        m = self.plant.m
        last = now_ns()
        next_check = last + PEER_CHECK_NS
        while True:
            sample = sub.receive()
            now = _now(_MONO)
            gap = now - last
            last = now
            if gap > self.tick_gap_ns:
                self.tick_gap_ns = gap
                if gap > self.max_gap_ns:
                    self.max_gap_ns = gap
            if sample is not None:
                hdr = sample.user_header().contents
                msg = sample.payload().contents
                flags, state_seq = hdr.flags, msg.state_seq
                u = [msg.u[j] for j in range(m)]
                sample.delete()
                if flags & wire.FLAG_END:
                    return False
                if state_seq == seq:
                    self.held_u = u
                    if wait_until is None or now <= wait_until:
                        self.prev_status = wire.PREV_ON_TIME
                        self.prev_receive_ns = now
                    else:
                        self.miss()
                    return True
                if state_seq < seq:
                    self.late_discarded += 1
                    continue
                raise PlantError(
                    f"protocol violation: control answers state seq {state_seq} "
                    f"but the last state sent was {seq}"
                )
            if wait_until is not None and now >= wait_until:
                self.miss()
                return True
            if now >= next_check:
                next_check = now + PEER_CHECK_NS
                if not self.endpoint.controller_alive():
                    raise PlantError(f"the controller is gone (no control for tick {tick})")


def inject(fault: str, endpoint: Endpoint) -> None:
    """Test-only faults of ``--fault KIND@TICK`` that act before a state is published.

    ``nan-state`` is applied to the payload by the caller; the others are here.
    """
    if fault == "die":
        os.kill(os.getpid(), signal.SIGKILL)
    elif fault == "hang":
        # Stop publishing but stay alive (and keep the services open) until the
        # controller gives up, or HANG_LIMIT_S at most.
        give_up = now_ns() + int(HANG_LIMIT_S * 1e9)
        while now_ns() < give_up and endpoint.controller_alive():
            time.sleep(PEER_CHECK_NS / 1e9)
        raise PlantError("--fault hang: stopped publishing and hung until the controller left")
    elif fault == "wrong-seq":
        endpoint.next_seq -= 1
    elif fault == "wrong-run-id":
        endpoint.run_id ^= 0x1
    elif fault == "wrong-version":
        endpoint.protocol_version = wire.PROTOCOL_VERSION + 1
