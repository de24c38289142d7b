"""The mannhil wire protocol as ctypes structures (docs/protocol.md).

Every structure mirrors ``harness/src/transport/wire.rs`` field for field:
same order, same types, same size and alignment, and the same iceoryx2 type
name (returned by the ``type_name()`` classmethod, which iceoryx2's Python
bindings use to describe the payload). iceoryx2 refuses to connect two ports
whose type name, size or alignment differ, so any drift shows up as an open
error rather than as garbage.

All integers are native-endian and all times are ``CLOCK_MONOTONIC``
nanoseconds: both processes run on one host.
"""

import ctypes

#: Capacity of every state-sized array (``x``, ``x_ref``).
MAX_STATE = 16
#: Capacity of every input-sized array (``u``, ``u_ad``, ``f``).
MAX_INPUT = 4
#: Version of the protocol; the controller refuses any other.
PROTOCOL_VERSION = 1
#: ``StepHeader.flags`` bit 0: the sender ends the run with this message.
FLAG_END = 1
#: ``Hello.clock_mode`` of a lockstep run.
CLOCK_LOCKSTEP = 0
#: ``Hello.clock_mode`` of a real-time run.
CLOCK_REALTIME = 1
#: ``StateMsg.prev_status``: no previous tick (the first state).
PREV_NONE = 0
#: ``StateMsg.prev_status``: the previous tick's control arrived in time.
PREV_ON_TIME = 1
#: ``StateMsg.prev_status``: the previous tick missed its deadline.
PREV_MISSED = 2
#: The iceoryx2 version this package speaks, as put into ``Hello``.
ICEORYX2_VERSION = "0.10.0"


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
    """The plant's state at the start of a tick (232 bytes)."""

    _fields_ = [
        ("t", ctypes.c_double),
        ("s", ctypes.c_double),
        ("n", ctypes.c_uint32),
        ("m", ctypes.c_uint32),
        ("x", ctypes.c_double * MAX_STATE),
        ("f", ctypes.c_double * MAX_INPUT),
        ("wake_ns", ctypes.c_uint64),
        ("prev_control_receive_ns", ctypes.c_uint64),
        ("max_gap_ns", ctypes.c_uint64),
        ("misses", ctypes.c_uint64),
        ("late_discarded", ctypes.c_uint64),
        ("prev_status", ctypes.c_uint32),
        ("wake_gap_us", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::StateMsg"


class ControlMsg(ctypes.Structure):
    """The controller's answer to one state (272 bytes)."""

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
        ("u", ctypes.c_double * MAX_INPUT),
        ("u_ad", ctypes.c_double * MAX_INPUT),
        ("x_ref", ctypes.c_double * MAX_STATE),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::ControlMsg"


class Hello(ctypes.Structure):
    """Handshake offer, plant to controller (48 bytes)."""

    _fields_ = [
        ("protocol_version", ctypes.c_uint32),
        ("n", ctypes.c_uint32),
        ("m", ctypes.c_uint32),
        ("clock_mode", ctypes.c_uint32),
        ("rate_hz", ctypes.c_double),
        ("run_id", ctypes.c_uint64),
        ("iceoryx2_version", ctypes.c_uint8 * 16),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::Hello"


class HelloAck(ctypes.Structure):
    """Handshake answer, controller to plant (124 bytes)."""

    _fields_ = [
        ("accepted", ctypes.c_uint32),
        ("reason", ctypes.c_uint8 * 120),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, identical to the Rust side's."""
        return "mannhil::HelloAck"

    def reason_str(self) -> str:
        """The rejection reason as text (NUL padding stripped)."""
        return get_str(self.reason)


def put_str(dst: ctypes.Array, text: str) -> None:
    """Writes ``text`` as UTF-8 into the byte array ``dst``, truncated, NUL padded."""
    data = text.encode("utf-8")[: len(dst)]
    for i in range(len(dst)):
        dst[i] = data[i] if i < len(data) else 0


def get_str(src: ctypes.Array) -> str:
    """Reads a NUL-padded UTF-8 byte array as text."""
    data = bytes(src)
    end = data.find(b"\0")
    return (data if end < 0 else data[:end]).decode("utf-8", errors="replace")


#: Expected (size, alignment) of every structure, checked at import time so a
#: platform with another ABI fails loudly instead of corrupting messages.
LAYOUT = {
    StepHeader: (48, 8),
    StateMsg: (232, 8),
    ControlMsg: (272, 8),
    Hello: (48, 8),
    HelloAck: (124, 4),
}

for _struct, (_size, _align) in LAYOUT.items():
    if ctypes.sizeof(_struct) != _size or ctypes.alignment(_struct) != _align:
        raise ImportError(
            f"{_struct.__name__} is {ctypes.sizeof(_struct)} bytes aligned to "
            f"{ctypes.alignment(_struct)}, the protocol needs {_size} aligned to {_align}"
        )
