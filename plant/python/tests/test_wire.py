"""The ctypes structs have the sizes and field offsets of harness/sdk/src/transport/wire.rs."""

import ctypes
import unittest

from mannhil_plant import wire


class Layout(unittest.TestCase):
    """Sizes, alignments, offsets, type names and the string helpers."""

    def test_sizes_and_alignments(self):
        for struct, size in [(wire.StepHeader, 48), (wire.StateMsg, 432), (wire.ControlMsg, 392),
                             (wire.Hello, 408), (wire.HelloAck, 184)]:
            self.assertEqual((ctypes.sizeof(struct), ctypes.alignment(struct)), (size, 8), struct)

    def test_offsets(self):
        expected = {
            wire.StateMsg: {"t": 0, "n": 8, "x": 16, "f": 144, "u_applied": 176, "extra": 208,
                            "wake_ns": 272, "controls_lost": 312, "prev_status": 320,
                            "wake_gap_us": 324, "end_code": 328, "prev_step_ns": 332, "end_text": 336},
            wire.ControlMsg: {"m": 72, "n": 76, "s": 80, "u": 88, "u_ad": 120, "x_ref": 152,
                              "states_lost": 280, "end_code": 288, "end_text": 296},
            wire.Hello: {"rate_hz": 16, "run_id": 24, "iceoryx2_version": 32, "flags": 48,
                         "n_extra": 52, "u_trim": 56, "u_min": 88, "u_max": 120, "plant_id": 152,
                         "extra_names": 216},
            wire.HelloAck: {"rate_hz": 8, "period_ns": 16, "deadline_ns": 24, "steps": 32,
                            "peer_timeout_ns": 40, "n": 48, "m": 52, "reason": 56},
        }
        for struct, fields in expected.items():
            for name, offset in fields.items():
                self.assertEqual(getattr(struct, name).offset, offset, f"{struct.__name__}.{name}")

    def test_type_names(self):
        for struct in wire.LAYOUT:
            self.assertEqual(struct.type_name(), "mannhil::" + struct.__name__)

    def test_end_codes(self):
        self.assertEqual(wire.END_NAMES[wire.END_PEER_GONE], "peer_gone")
        self.assertEqual(len(wire.END_NAMES), 7)
        self.assertEqual(wire.end_name(3), "diverged")
        self.assertEqual(wire.end_name(9), "unknown(9)")

    def test_strings_round_trip_and_truncate_at_a_char_boundary(self):
        msg = wire.StateMsg()
        wire.put_str(msg.end_text, "é" * 100)
        self.assertEqual(wire.get_str(msg.end_text), "é" * 48)
        wire.put_str(msg.end_text, "short")
        self.assertEqual(wire.get_str(msg.end_text), "short")
        hello = wire.Hello()
        wire.put_str(hello.extra_names[1], "spring_force_n")
        self.assertEqual(wire.get_str(hello.extra_names[1]), "spring_force_n")
        self.assertEqual(bytes(hello)[216 + 24: 216 + 24 + 6], b"spring")


if __name__ == "__main__":
    unittest.main()
