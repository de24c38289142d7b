"""``mannhil_plant.jsbsim_747 --uncertainty``: the paper's matched uncertainty on JSBSim's 747.

The expected ``C_f`` values, forms and change times are copied from the
table of docs/model.md §1 (the built-in plant's ``plant/src/uncertainty.rs``
holds the same): ``C_f`` starts at 0.1 and changes at 5 s and 25 s; example 1
is ``C_f xᵀx`` (×50, then ×2), examples 2-4 ``xᵀx + 0.1 C_f`` (×10 then ×2;
×100 then ×2; ``‖x‖`` then ``10 ‖x‖``).
"""

import math
import random
import unittest

from mannhil_plant import wire
from mannhil_plant.jsbsim_747 import paper_uncertainty

from .fake_controller import FakeController, start_plant

#: A short-period deviation state ``[α − α_trim (rad), q (rad/s)]``.
X = (0.02, -0.01)
XTX = X[0] ** 2 + X[1] ** 2
NORM = math.sqrt(XTX)
#: docs/model.md §1: ``C_f`` before the first change, after it, after the second.
C_F = {1: (0.1, 5.0, 10.0), 2: (0.1, 1.0, 2.0), 3: (0.1, 10.0, 20.0), 4: (0.1, NORM, 10.0 * NORM)}
H = 1e-3
PLANT = ["-m", "mannhil_plant.jsbsim_747"]


def expected_f(number: int, c_f: float) -> float:
    """docs/model.md §1: ``C_f xᵀx`` for example 1, ``xᵀx + 0.1 C_f`` for 2-4."""
    return c_f * XTX if number == 1 else XTX + 0.1 * c_f


class Schedule(unittest.TestCase):
    """f(x) and the jumps of ``C_f`` against the docs/model.md §1 table."""

    def test_f_in_each_phase_of_each_example_is_the_tables(self):
        for number, c_fs in C_F.items():
            u = paper_uncertainty(number)
            for phase, c_f in enumerate(c_fs):
                with self.subTest(example=number, phase=phase):
                    self.assertAlmostEqual(u.value(phase, X), expected_f(number, c_f), delta=1e-15)

    def test_the_changes_come_at_5_and_25_s_within_half_a_period(self):
        u = paper_uncertainty(1)
        for t, phase in ((0.0, 0), (4.999, 0), (4.9995, 1), (5.0, 1), (24.999, 1), (25.0, 2), (50.0, 2)):
            with self.subTest(t=t):
                self.assertEqual(u.phase_at(t, H), phase)

    def test_a_jump_replaces_the_first_change_and_the_second_keeps_its_rule(self):
        one = paper_uncertainty(1, jump=20.0)
        self.assertAlmostEqual(one.value(1, X), 2.0 * XTX, delta=1e-15)
        self.assertAlmostEqual(one.value(2, X), 4.0 * XTX, delta=1e-15)
        four = paper_uncertainty(4, jump=3.0)
        self.assertAlmostEqual(four.value(1, X), XTX + 0.1 * 3.0 * NORM, delta=1e-15)
        self.assertAlmostEqual(four.value(2, X), XTX + 0.1 * 30.0 * NORM, delta=1e-15)

    def test_times_move_the_changes(self):
        u = paper_uncertainty(2, times=(1.0, 2.0))
        self.assertEqual(u.change_times, (1.0, 2.0))
        self.assertEqual([u.phase_at(t, H) for t in (0.999, 1.0, 1.999, 2.0)], [0, 1, 1, 2])


def run_plant(args, steps=100, law=None):
    """Runs the JSBSim plant with ``args`` against a FakeController; (controller, status, stderr)."""
    run_id = random.getrandbits(64)
    plant = start_plant([*PLANT, *args, "--run-id", f"{run_id:016x}"])
    fake = FakeController(run_id, steps=steps, law=law)
    fake.serve(timeout_s=60.0)
    stderr = plant.communicate(timeout=60)[1]
    return fake, plant.returncode, stderr


class Options(unittest.TestCase):
    """The plant's handshake, its ``f`` on the wire, and its refusals of bad values."""

    def test_bad_values_exit_2_naming_the_option(self):
        cases = [(["--uncertainty", "5"], "--uncertainty: invalid choice: 5"),
                 (["--uncertainty", "1", "--uncertainty-jump", "-1"], "--uncertainty-jump: must be"),
                 (["--uncertainty", "1", "--uncertainty-jump", "nan"], "--uncertainty-jump: must be"),
                 (["--uncertainty", "1", "--uncertainty-times", "25,5"], "--uncertainty-times: must be"),
                 (["--uncertainty-jump", "2"], "need --uncertainty"),
                 (["--uncertainty", "1", "--events"], "--uncertainty and --events")]
        for args, expected in cases:
            with self.subTest(args=args):
                plant = start_plant([*PLANT, "--run-id", "1", *args])
                stderr = plant.communicate(timeout=60)[1]
                self.assertEqual(plant.returncode, 2, stderr)
                self.assertIn(expected, stderr)

    def test_a_change_past_the_run_exits_2_naming_it(self):
        # 100 ticks at 1 kHz end at 0.099 s, long before the default 5 s and 25 s.
        fake, status, stderr = run_plant(["--uncertainty", "1"])
        self.assertEqual(status, 2, stderr)
        self.assertIn("--uncertainty-times: the change at 5 s is past the run (0.1 s)", stderr)
        end = fake.states[-1][1]
        self.assertEqual(end.end_code, wire.END_FAILED)

    def test_the_id_names_the_example_and_f_jumps_at_the_given_times(self):
        fake, status, stderr = run_plant(["--uncertainty", "1", "--uncertainty-times", "0.03,0.06"],
                                         law=lambda tick, state: ([0.01], 0.0))
        self.assertEqual(status, 0, stderr)
        self.assertEqual(wire.get_str(fake.hello.plant_id),
                         "jsbsim-B747 mach=0.8 h=19685ft autothrottle=0 ex=1@0.03,0.06")
        for hdr, msg in fake.states[1:-1]:
            c_f = C_F[1][0 if hdr.tick < 30 else 1 if hdr.tick < 60 else 2]
            xtx = msg.x[0] * msg.x[0] + msg.x[1] * msg.x[1]
            self.assertGreater(xtx, 0.0, f"tick {hdr.tick}")
            self.assertAlmostEqual(msg.f[0] / xtx, c_f, delta=1e-9 * c_f, msg=f"tick {hdr.tick}")
            # The controller's share of the elevator: its own u, not u + f.
            self.assertAlmostEqual(msg.u_applied[0], 0.01, delta=1e-12, msg=f"tick {hdr.tick}")


if __name__ == "__main__":
    unittest.main()
