"""The SDK loop against a fake controller: limits, extras, END codes, refusals, exit status."""

import math
import random
import signal
import time
import unittest

from mannhil_plant import wire

from .fake_controller import PACKAGE_ROOT, FakeController, start_plant

MSD = str(PACKAGE_ROOT.parents[1] / "examples" / "python" / "mass_spring_damper.py")
FAILING = """
from mannhil_plant import Simulator, serve
class Failing(Simulator):
    n_outputs, n_inputs = 1, 1
    def reset(self, run):
        return [0.0]
    def advance(self, u, h):
        raise RuntimeError("the solver diverged")
serve(Failing())
"""


def run_with(args, env_id=False, **controller):
    """Runs a plant process against a FakeController; returns (controller, exit status, stderr)."""
    run_id = random.getrandbits(64)
    if env_id:
        plant = start_plant(args, env_run_id=run_id)
    else:
        plant = start_plant([*args, "--run-id", f"{run_id:016x}"])
    fake = FakeController(run_id, **controller)
    fake.serve()
    stderr = plant.communicate(timeout=20)[1]
    return fake, plant.returncode, stderr


class Sdk(unittest.TestCase):
    """What a plant built on the SDK puts on the wire and how it exits."""

    def test_the_example_declares_limits_and_extras_and_applies_clipped_input(self):
        fake, status, stderr = run_with([MSD], env_id=True, steps=20,
                                        law=lambda tick, state: ([100.0], 0.0))
        self.assertEqual(status, 0, stderr)
        h = fake.hello
        self.assertEqual((h.n, h.m, h.flags, h.n_extra), (2, 1, wire.HELLO_HAS_LIMITS, 1))
        self.assertEqual((h.u_min[0], h.u_max[0]), (-20.0, 20.0))
        self.assertEqual(wire.get_str(h.extra_names[0]), "spring_force_n")
        self.assertEqual(wire.get_str(h.plant_id), "msd m=1 c=0.4 k=4 k3=2")
        for k, (_, msg) in enumerate(fake.states):
            self.assertEqual(msg.u_applied[0], 0.0 if k == 0 else 20.0)
            x = msg.x[0]
            self.assertEqual(msg.extra[0], 4.0 * x + 2.0 * x**3)
        self.assertGreater(fake.states[-1][1].x[0], 0.0)

    def test_a_controller_end_stops_the_plant_and_diverged_exits_0(self):
        fake, status, stderr = run_with(
            [MSD], steps=50, end_at=(10, wire.END_DIVERGED, "|x| left the envelope"))
        self.assertEqual(status, 0, stderr)
        self.assertIn("mannhil_plant: the controller ended the run: diverged: |x| left the envelope",
                      stderr)
        hdr, end = fake.states[-1]
        self.assertEqual((hdr.flags, hdr.tick, end.end_code), (wire.FLAG_END, 10, wire.END_DIVERGED))

    def test_a_controller_end_for_another_reason_exits_1(self):
        _, status, stderr = run_with([MSD], steps=50, end_at=(3, wire.END_FAILED, "boom"))
        self.assertEqual(status, 1, stderr)
        self.assertIn("the controller ended the run: failed: boom", stderr)

    def test_a_refusal_shows_the_reason_and_exits_1(self):
        _, status, stderr = run_with([MSD], accept=False,
                                     reason="rate_hz mismatch: plant says 500, controller expects 1000")
        self.assertEqual(status, 1, stderr)
        self.assertIn("the controller refused the run: rate_hz mismatch: plant says 500", stderr)

    def test_a_failing_simulator_ends_the_run_as_failed_with_its_message(self):
        fake, status, stderr = run_with(["-c", FAILING], steps=50)
        self.assertEqual(status, 1, stderr)
        hdr, end = fake.states[-1]
        self.assertEqual((hdr.flags, hdr.tick, end.end_code), (wire.FLAG_END, 0, wire.END_FAILED))
        self.assertEqual(wire.get_str(end.end_text), "RuntimeError: the solver diverged")
        self.assertIn("mannhil_plant: failed: RuntimeError: the solver diverged; 0 ticks", stderr)

    def test_a_realtime_run_completes(self):
        fake, status, stderr = run_with(["-m", "mannhil_plant"], steps=300,
                                        clock=wire.CLOCK_REALTIME, rate_hz=500.0)
        self.assertEqual(status, 0, stderr)
        hdr, end = fake.states[-1]
        self.assertEqual((hdr.tick, end.end_code), (300, wire.END_COMPLETE))
        # Every tick was published (the END's seq counts them) or skipped; on
        # a busy host the fake controller may lose some from its ring.
        skipped = int(stderr.split("skipped ")[1].split(",")[0])
        self.assertEqual(hdr.seq + skipped, 300, stderr)

    def test_the_nan_fault_sends_one_nan(self):
        fake, status, stderr = run_with(["-m", "mannhil_plant", "--fault", "nan-state@5"], steps=10)
        self.assertEqual(status, 0, stderr)
        nans = [h.tick for h, m in fake.states if math.isnan(m.x[0])]
        self.assertEqual(nans, [5])

    def test_a_vanished_controller_ends_the_run_as_peer_gone_in_both_clocks(self):
        for clock in (wire.CLOCK_LOCKSTEP, wire.CLOCK_REALTIME):
            run_id = random.getrandbits(64)
            plant = start_plant(["-m", "mannhil_plant", "--run-id", f"{run_id:016x}"])
            fake = FakeController(run_id, steps=5000, clock=clock, quiet_at=100)
            fake.serve()
            fake.close()
            started = time.monotonic()
            stderr = plant.communicate(timeout=20)[1]
            self.assertLess(time.monotonic() - started, 2.0, stderr)
            self.assertEqual(plant.returncode, 1, stderr)
            self.assertIn("mannhil_plant: peer_gone: the controller is gone", stderr)

    def test_sigterm_ends_the_run_as_interrupted(self):
        run_id = random.getrandbits(64)
        plant = start_plant(["-m", "mannhil_plant", "--run-id", f"{run_id:016x}"])
        fake = FakeController(run_id, steps=5000, quiet_at=50)
        fake.serve()
        plant.send_signal(signal.SIGTERM)
        stderr = plant.communicate(timeout=20)[1]
        self.assertEqual(plant.returncode, 1, stderr)
        self.assertIn("mannhil_plant: interrupted: stopped by a signal; 50 ticks", stderr)
        sample = fake.state_sub.receive()
        self.assertIsNotNone(sample, "the END state")
        end = wire.StateMsg.from_buffer_copy(bytes(sample.payload().contents))
        sample.delete()
        self.assertEqual(end.end_code, wire.END_INTERRUPTED)

    def test_no_run_id_is_a_usage_error(self):
        plant = start_plant(["-m", "mannhil_plant"])
        stderr = plant.communicate(timeout=20)[1]
        self.assertEqual(plant.returncode, 2, stderr)
        self.assertIn("MANNHIL_RUN_ID", stderr)


if __name__ == "__main__":
    unittest.main()
