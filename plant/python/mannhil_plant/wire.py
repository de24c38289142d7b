"""The mannhil wire protocol, version 2, as ctypes structures (docs/protocol.md).

Every structure mirrors ``harness/sdk/src/transport/wire.rs`` field for field:
same order, same types, same size and alignment, and the same iceoryx2 type
name (returned by the ``type_name()`` static method, which iceoryx2's Python
bindings use to describe the payload). iceoryx2 refuses to connect two ports
whose type name, size or alignment differ, so any drift shows up as an open
error rather than as garbage; the sizes are also checked at import.

All integers are native-endian and all times are ``CLOCK_MONOTONIC``
nanoseconds: both processes run on one host.
"""

import ctypes
from typing import Tuple

#: Capacity of every state-sized array (``x``, ``x_ref``).
MAX_STATE = 16
#: Capacity of every input-sized array (``u``, ``u_ad``, ``f``, ``u_applied``, limits).
MAX_INPUT = 4
#: Capacity of the named extra signals a plant may send with each state.
MAX_EXTRA = 8
#: Bytes of one extra signal's name in ``Hello.extra_names`` (UTF-8, NUL padded).
EXTRA_NAME_LEN = 24
#: Bytes of ``Hello.plant_id``.
PLANT_ID_LEN = 64
#: Bytes of the ``end_text`` of ``StateMsg`` and ``ControlMsg``.
END_TEXT_LEN = 96
#: Version of the protocol; a peer with another version is refused at the handshake.
PROTOCOL_VERSION = 2
#: ``StepHeader.flags`` bit 0: the sender ends the run with this message.
FLAG_END = 1
#: ``Hello.clock_mode`` / ``HelloAck.clock_mode`` of a lockstep run.
CLOCK_LOCKSTEP = 0
#: ``Hello.clock_mode`` / ``HelloAck.clock_mode`` of a real-time run.
CLOCK_REALTIME = 1
#: ``Hello.clock_mode``: the plant runs in whichever mode the controller says.
CLOCK_ANY = 2
#: ``Hello.flags`` bit 0: ``u_min`` / ``u_max`` are the plant's input limits.
HELLO_HAS_LIMITS = 1
#: ``Hello.flags`` bit 1: ``u_trim`` is the plant's operating-point input.
HELLO_HAS_TRIM = 2
#: ``StateMsg.prev_status``: no previous tick (the first state).
PREV_NONE = 0
#: ``StateMsg.prev_status``: the previous tick's control arrived in time.
PREV_ON_TIME = 1
#: ``StateMsg.prev_status``: the previous tick missed its deadline.
PREV_MISSED = 2
#: ``StateMsg.wake_gap_us`` bits 0-29: the gap in µs, saturating at this value.
WAKE_GAP_US_MAX = (1 << 30) - 1
#: ``StateMsg.wake_gap_us`` bits 30-31 hold the kind of the gap (``KIND_*``).
WAKE_GAP_KIND_SHIFT = 30
#: Gap kind: not told (the plant does not say, or the pause was its own blocking).
KIND_UNTOLD = 0
#: Gap kind: no context switch during the pause (the hypervisor took the vCPU).
KIND_HYPERVISOR = 1
#: Gap kind: an involuntary context switch (another task of the host ran).
KIND_PREEMPTED = 2
#: Gap kind: a voluntary switch in a busy-poll wait (the plant was stopped).
KIND_BLOCKED = 3
#: The iceoryx2 version this package speaks, as put into ``Hello``.
ICEORYX2_VERSION = "0.10.0"

#: ``end_code``: not an END message.
END_NONE = 0
#: ``end_code``: every tick ran.
END_COMPLETE = 1
#: ``end_code``: stopped by a signal (Ctrl-C, SIGTERM) or by the user.
END_INTERRUPTED = 2
#: ``end_code``: the closed loop left its envelope.
END_DIVERGED = 3
#: ``end_code``: the peer broke the protocol; ``end_text`` names the field.
END_PROTOCOL_VIOLATION = 4
#: ``end_code``: the sender's simulator or controller failed; ``end_text`` says how.
END_FAILED = 5
#: ``end_code``: the peer stopped answering.
END_PEER_GONE = 6
#: The name of every ``end_code``, indexed by its wire value.
END_NAMES = (
    "none", "complete", "interrupted", "diverged", "protocol_violation", "failed", "peer_gone",
)


def end_name(code: int) -> str:
    """The name of wire ``end_code`` ``code`` (``"unknown(N)"`` if undefined)."""
    return END_NAMES[code] if 0 <= code < len(END_NAMES) else f"unknown({code})"


def wake_gap_field(gap_ns: int, kind: int) -> int:
    """The ``wake_gap_us`` value of a gap of ``gap_ns`` of kind ``kind`` (a ``KIND_*``)."""
    return min(max(gap_ns, 0) // 1000, WAKE_GAP_US_MAX) | (kind << WAKE_GAP_KIND_SHIFT)


def wake_gap_parts(field: int) -> Tuple[int, int]:
    """``(gap_us, kind)`` of a ``wake_gap_us`` value, as :func:`wake_gap_field` packed them."""
    return field & WAKE_GAP_US_MAX, field >> WAKE_GAP_KIND_SHIFT


class StepHeader(ctypes.Structure):
    """User header of every ``state`` and ``control`` sample (48 bytes)."""

    _fields_ = [
        ("protocol_version", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("run_id", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),
        ("tick", ctypes.c_uint64),
        ("tick_time_ns", ctypes.c_uint64),
        ("publish_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::StepHeader"


class StateMsg(ctypes.Structure):
    """What the plant measured at the start of a tick (432 bytes)."""

    _fields_ = [
        ("t", ctypes.c_double),
        ("n", ctypes.c_uint32),
        ("m", ctypes.c_uint32),
        ("x", ctypes.c_double * MAX_STATE),
        ("f", ctypes.c_double * MAX_INPUT),
        ("u_applied", ctypes.c_double * MAX_INPUT),
        ("extra", ctypes.c_double * MAX_EXTRA),
        ("wake_ns", ctypes.c_uint64),
        ("prev_control_receive_ns", ctypes.c_uint64),
        ("max_gap_ns", ctypes.c_uint64),
        ("misses", ctypes.c_uint64),
        ("late_discarded", ctypes.c_uint64),
        ("controls_lost", ctypes.c_uint64),
        ("prev_status", ctypes.c_uint32),
        ("wake_gap_us", ctypes.c_uint32),
        ("end_code", ctypes.c_uint32),
        ("prev_step_ns", ctypes.c_uint32),
        ("end_text", ctypes.c_uint8 * END_TEXT_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::StateMsg"


class ControlMsg(ctypes.Structure):
    """The controller's answer to one state (392 bytes)."""

    _fields_ = [
        ("state_seq", ctypes.c_uint64),
        ("state_publish_ns", ctypes.c_uint64),
        ("state_receive_ns", ctypes.c_uint64),
        ("control_publish_ns", ctypes.c_uint64),
        ("prev_step_total_ns", ctypes.c_uint64),
        ("prev_mem_read_ns", ctypes.c_uint64),
        ("prev_forward_ns", ctypes.c_uint64),
        ("prev_mem_write_ns", ctypes.c_uint64),
        ("prev_nn_grad_ns", ctypes.c_uint64),
        ("m", ctypes.c_uint32),
        ("n", ctypes.c_uint32),
        ("s", ctypes.c_double),
        ("u", ctypes.c_double * MAX_INPUT),
        ("u_ad", ctypes.c_double * MAX_INPUT),
        ("x_ref", ctypes.c_double * MAX_STATE),
        ("states_lost", ctypes.c_uint64),
        ("end_code", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("end_text", ctypes.c_uint8 * END_TEXT_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::ControlMsg"


class Hello(ctypes.Structure):
    """Handshake offer, plant to controller (408 bytes): what the plant is and needs."""

    _fields_ = [
        ("protocol_version", ctypes.c_uint32),
        ("n", ctypes.c_uint32),
        ("m", ctypes.c_uint32),
        ("clock_mode", ctypes.c_uint32),
        ("rate_hz", ctypes.c_double),
        ("run_id", ctypes.c_uint64),
        ("iceoryx2_version", ctypes.c_uint8 * 16),
        ("flags", ctypes.c_uint32),
        ("n_extra", ctypes.c_uint32),
        ("u_trim", ctypes.c_double * MAX_INPUT),
        ("u_min", ctypes.c_double * MAX_INPUT),
        ("u_max", ctypes.c_double * MAX_INPUT),
        ("plant_id", ctypes.c_uint8 * PLANT_ID_LEN),
        ("extra_names", (ctypes.c_uint8 * EXTRA_NAME_LEN) * MAX_EXTRA),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::Hello"


class HelloAck(ctypes.Structure):
    """Handshake answer, controller to plant (184 bytes): the run's parameters or a refusal."""

    _fields_ = [
        ("accepted", ctypes.c_uint32),
        ("clock_mode", ctypes.c_uint32),
        ("rate_hz", ctypes.c_double),
        ("period_ns", ctypes.c_uint64),
        ("deadline_ns", ctypes.c_uint64),
        ("steps", ctypes.c_uint64),
        ("peer_timeout_ns", ctypes.c_uint64),
        ("n", ctypes.c_uint32),
        ("m", ctypes.c_uint32),
        ("reason", ctypes.c_uint8 * 128),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::HelloAck"

    def reason_str(self) -> str:
        """The rejection reason as text (NUL padding stripped)."""
        return get_str(self.reason)


def put_str(dst: ctypes.Array, text: str) -> None:
    """Writes ``text`` as UTF-8 into the byte array ``dst``, NUL padded.

    Like the Rust side it truncates at a character boundary to fit.
    """
    data = text.encode("utf-8")[: len(dst)].decode("utf-8", errors="ignore").encode("utf-8")
    ctypes.memset(dst, 0, len(dst))
    ctypes.memmove(dst, data, len(data))


def get_str(src: ctypes.Array) -> str:
    """Reads a NUL-padded UTF-8 byte array as text."""
    data = bytes(src)
    end = data.find(b"\0")
    return (data if end < 0 else data[:end]).decode("utf-8", errors="replace")


#: Expected (size, alignment) of every structure, checked at import time so a
#: platform with another ABI fails loudly instead of corrupting messages.
LAYOUT = {
    StepHeader: (48, 8),
    StateMsg: (432, 8),
    ControlMsg: (392, 8),
    Hello: (408, 8),
    HelloAck: (184, 8),
}

for _struct, (_size, _align) in LAYOUT.items():
    if ctypes.sizeof(_struct) != _size or ctypes.alignment(_struct) != _align:
        raise ImportError(
            f"{_struct.__name__} is {ctypes.sizeof(_struct)} bytes aligned to "
            f"{ctypes.alignment(_struct)}, the protocol needs {_size} aligned to {_align}"
        )
