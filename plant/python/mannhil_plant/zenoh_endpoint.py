"""The plant's side of the Zenoh transport (docs/protocol.md §8), beside
:mod:`mannhil_plant.endpoint`'s iceoryx2 one, with the same methods.

The payloads are the same ``repr(C)`` bytes: ``hello`` and ``hello_ack`` carry
the bare message, ``state`` and ``control`` a :class:`~mannhil_plant.wire.StepHeader`
then the message, under the keys ``mannhil/<run_id>/…``. Zenoh keeps no history,
so the hello goes out again every 50 ms until the answer comes. Each side
declares a liveliness token ``mannhil/<run_id>/alive/<side>``; the plant
watches the controller's. The session is configured as the Rust SDK's from
the ``MANNHIL_ZENOH_*`` variables ``mannhil run`` sets for a plant it starts
(or a user sets for a plant on another host): nothing listens unless asked,
scouting is off.

Waits block (``blocking = True``): the controls come through a Python queue
fed by Zenoh's own thread, and the loop sleeps on it rather than spinning,
so that Zenoh's I/O threads get a core.
"""

import ctypes
import json
import os
import queue
import time
from typing import Callable, Dict, List, Optional, Tuple

from . import wire
from .endpoint import PlantError, accepted, now_ns

#: How often an unanswered hello goes out again, s.
RESEND_S = 0.05
#: Controls the queue holds before Zenoh's thread waits (the loop takes one per tick).
QUEUE = 16
_HDR = ctypes.sizeof(wire.StepHeader)


def _env(name: str) -> Optional[str]:
    value = os.environ.get(name, "")
    return value or None


def _paths(env: Dict[str, Optional[str]]) -> List[Tuple[str, str]]:
    """The TLS entries of the Zenoh config from ``MANNHIL_ZENOH_TLS_*``."""
    root_ca = env["MANNHIL_ZENOH_TLS_ROOT_CA"]
    if root_ca is None:
        return []
    entries = [("transport/link/tls/root_ca_certificate", json.dumps(root_ca))]
    cert, key = env["MANNHIL_ZENOH_TLS_CERTIFICATE"], env["MANNHIL_ZENOH_TLS_PRIVATE_KEY"]
    if cert and key:
        for side in ("listen", "connect"):
            entries.append((f"transport/link/tls/{side}_certificate", json.dumps(cert)))
            entries.append((f"transport/link/tls/{side}_private_key", json.dumps(key)))
    mutual = env["MANNHIL_ZENOH_TLS_MUTUAL"] == "true"
    entries.append(("transport/link/tls/enable_mtls", json.dumps(mutual)))
    return entries


def config_entries() -> List[Tuple[str, str]]:
    """The JSON5 entries of the session config, as the Rust SDK's ``session_config``."""
    names = ("MODE", "LISTEN", "CONNECT", "LEASE_MS", "TLS_ROOT_CA", "TLS_CERTIFICATE",
             "TLS_PRIVATE_KEY", "TLS_MUTUAL")
    env = {f"MANNHIL_ZENOH_{n}": _env(f"MANNHIL_ZENOH_{n}") for n in names}
    mode = env["MANNHIL_ZENOH_MODE"] or "peer"
    if mode not in ("peer", "client"):
        raise PlantError(wire.END_FAILED, f"MANNHIL_ZENOH_MODE = {mode!r}: peer or client")
    lease = env["MANNHIL_ZENOH_LEASE_MS"] or "1000"
    if not lease.isdigit() or int(lease) == 0:
        raise PlantError(wire.END_FAILED, f"MANNHIL_ZENOH_LEASE_MS = {lease!r}: a whole number of ms > 0")

    def endpoints(name: str) -> str:
        value = env[name]
        return json.dumps(value.split(",") if value else [])

    return [
        ("mode", json.dumps(mode)),
        ("listen/endpoints", endpoints("MANNHIL_ZENOH_LISTEN")),
        ("connect/endpoints", endpoints("MANNHIL_ZENOH_CONNECT")),
        ("scouting/multicast/enabled", "false"),
        ("scouting/gossip/enabled", "false"),
        ("transport/link/tx/lease", lease),
        ("connect/retry", "{period_init_ms: 100, period_max_ms: 500}"),
    ] + _paths(env)


def open_session():
    """A Zenoh session configured from the environment (config file first)."""
    import zenoh  # only a Zenoh plant needs it (requirements.txt pins it)

    path = _env("MANNHIL_ZENOH_CONFIG")
    conf = zenoh.Config.from_file(path) if path else zenoh.Config()
    for key, value in config_entries():
        conf.insert_json5(key, value)
    return zenoh.open(conf)


class _Control:
    """One received control, shaped like an iceoryx2 sample for the tick loop."""

    __slots__ = ("_hdr", "_msg")

    def __init__(self, hdr: wire.StepHeader, msg: wire.ControlMsg) -> None:
        self._hdr, self._msg = hdr, msg

    def user_header(self):
        return ctypes.pointer(self._hdr)

    def payload(self):
        return ctypes.pointer(self._msg)

    def delete(self) -> None:
        """Nothing to give back (the bytes were copied)."""


def decode_control(data: bytes) -> _Control:
    """A header and a control from one payload: the version first, then the exact length."""
    if len(data) < _HDR:
        raise PlantError(wire.END_PROTOCOL_VIOLATION,
                         f"a control payload of {len(data)} bytes is shorter than a StepHeader")
    hdr = wire.StepHeader.from_buffer_copy(data, 0)
    if hdr.protocol_version != wire.PROTOCOL_VERSION:
        raise PlantError(wire.END_PROTOCOL_VIOLATION,
                         f"control header protocol_version {hdr.protocol_version}, "
                         f"expected {wire.PROTOCOL_VERSION}")
    want = _HDR + ctypes.sizeof(wire.ControlMsg)
    if len(data) != want:
        raise PlantError(wire.END_PROTOCOL_VIOLATION,
                         f"a control payload of {len(data)} bytes, expected {want}")
    return _Control(hdr, wire.ControlMsg.from_buffer_copy(data, _HDR))


class ZenohEndpoint:
    """The plant's Zenoh session, its publishers, subscribers and liveliness token."""

    #: The loop blocks on :meth:`next_control` instead of spinning.
    blocking = True

    def __init__(self, run_id: int) -> None:
        import zenoh

        self.run_id = run_id
        self.session = open_session()
        key = lambda leaf: f"mannhil/{run_id:016x}/{leaf}"  # noqa: E731
        self.hello_pub = self.session.declare_publisher(
            key("hello"), congestion_control=zenoh.CongestionControl.BLOCK)
        self.ack_sub = self.session.declare_subscriber(key("hello_ack"))
        self.state_pub = self.session.declare_publisher(
            key("state"), congestion_control=zenoh.CongestionControl.DROP,
            priority=zenoh.Priority.REAL_TIME, express=True)
        self.controls: "queue.Queue[bytes]" = queue.Queue(QUEUE)
        self.control_sub = self.session.declare_subscriber(
            key("control"), lambda sample: self.controls.put(sample.payload.to_bytes()))
        self.token = self.session.liveliness().declare_token(key("alive/plant"))
        self.peer_sub = self.session.liveliness().declare_subscriber(
            key("alive/controller"), history=True)
        self.peer_gone = False
        self._delete = zenoh.SampleKind.DELETE
        self.next_seq = 0
        self.protocol_version = wire.PROTOCOL_VERSION
        self._state = wire.StateMsg()

    def handshake(self, hello: wire.Hello, timeout_s: float,
                  stopped: Callable[[], bool]) -> wire.HelloAck:
        """Offers the run (again every 50 ms) and returns the controller's answer.

        Raises :class:`PlantError` as :meth:`Endpoint.handshake` does.
        """
        deadline = now_ns() + int(timeout_s * 1e9)
        hello_bytes = bytes(hello)
        while True:
            self.hello_pub.put(hello_bytes)
            sent = now_ns()
            while now_ns() - sent < RESEND_S * 1e9:
                sample = self.ack_sub.try_recv()
                if sample is not None:
                    return accepted(wire.HelloAck.from_buffer_copy(sample.payload.to_bytes()))
                if stopped():
                    raise PlantError(wire.END_INTERRUPTED, "interrupted during the handshake")
                time.sleep(0.001)
            if now_ns() >= deadline:
                raise PlantError(
                    wire.END_PEER_GONE,
                    f"no controller answered over Zenoh within {timeout_s:g} s: is `mannhil run` "
                    f"waiting on run {self.run_id:016x}, and do the MANNHIL_ZENOH_* endpoints meet?",
                )

    def loan_state(self):
        """A zeroed state to fill and :meth:`send` (``(sample, payload)``, as over iceoryx2)."""
        ctypes.memset(ctypes.byref(self._state), 0, ctypes.sizeof(self._state))
        return None, self._state

    def send(self, sample, tick: int, tick_ns: int, flags: int = 0) -> int:
        """Stamps a header, puts header and state as one payload; returns its ``seq``."""
        seq = self.next_seq
        hdr = wire.StepHeader(self.protocol_version, flags, self.run_id, seq, tick, tick_ns,
                              now_ns())
        self.state_pub.put(bytes(hdr) + bytes(self._state))
        self.next_seq = seq + 1
        return seq

    def next_control(self, until_ns: int):
        """The next control, waiting until ``until_ns`` at most (``None`` then)."""
        timeout = (until_ns - now_ns()) / 1e9
        try:
            data = self.controls.get(timeout=timeout) if timeout > 0 else self.controls.get_nowait()
        except queue.Empty:
            return None
        return decode_control(data)

    def controller_alive(self, thorough: bool = True) -> bool:
        """False once the controller's liveliness token went away (its process ended,
        its session closed, or the link's lease ran out)."""
        while True:
            sample = self.peer_sub.try_recv()
            if sample is None:
                return not self.peer_gone
            if sample.kind == self._delete:
                self.peer_gone = True

    def close(self) -> None:
        """Closes the session, which sends what is queued (the END state) first."""
        self.session.close()
