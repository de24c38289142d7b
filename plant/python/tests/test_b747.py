"""The SDK's B747 plant, run as ``python -m mannhil_plant`` against a fake controller,
sends exactly the trajectory of model.py integrated directly with the same u and s."""

import math
import random
import unittest

from mannhil_plant import wire
from mannhil_plant.b747 import B747
from mannhil_plant.model import Plant, example

from .fake_controller import FakeController, start_plant

STEPS = 100
S = 3.0 * (math.pi / 180.0)


def law(tick, state):
    """A state feedback plus a disturbance, so every step has another u."""
    return [-2.0 * state.x[1] + 0.5 * state.x[2] + 0.01 * math.sin(tick)], S


class B747Trajectory(unittest.TestCase):
    """Bit-exact against model.py; the handshake, END and exit status along the way."""

    def test_lockstep_run_equals_the_direct_integration(self):
        run_id = random.getrandbits(64)
        plant = start_plant(["-m", "mannhil_plant", "--run-id", f"{run_id:016x}",
                             "--example", "1", "--substeps", "10"])
        controller = FakeController(run_id, steps=STEPS, law=law)
        controller.serve()
        stderr = plant.communicate(timeout=20)[1]
        self.assertEqual(plant.returncode, 0, stderr)
        self.assertIn("mannhil_plant: complete; 100 ticks, misses 0", stderr)

        hello = controller.hello
        self.assertEqual((hello.protocol_version, hello.n, hello.m), (2, 3, 1))
        self.assertEqual((hello.clock_mode, hello.rate_hz, hello.flags, hello.n_extra),
                         (wire.CLOCK_ANY, 0.0, 0, 0))
        self.assertEqual(wire.get_str(hello.plant_id), "mannhil-b747 example=1 substeps=10")
        self.assertEqual(wire.get_str(hello.iceoryx2_version), "0.10.0")

        reference = Plant(example(1), 1.0 / 1000.0, 10)
        states = controller.states
        self.assertEqual(len(states), STEPS + 1)
        u_prev = 0.0
        for k, (hdr, msg) in enumerate(states):
            self.assertEqual((hdr.tick, hdr.seq, hdr.run_id), (k, k, run_id))
            self.assertEqual(list(msg.x[:3]), reference.x, f"tick {k}")
            self.assertEqual(msg.f[0], reference.uncertainty_now(), f"tick {k}")
            self.assertEqual(msg.t, reference.time())
            self.assertEqual(msg.u_applied[0], u_prev)
            if k < STEPS:
                self.assertEqual(hdr.flags, 0)
                u, s = law(k, msg)
                reference.advance(u, s)
                u_prev = u[0]
        end_hdr, end = states[-1]
        self.assertEqual((end_hdr.flags, end.end_code), (wire.FLAG_END, wire.END_COMPLETE))

    def test_the_simulator_alone_follows_model_py(self):
        sim = B747(2, 5)

        class Run:
            period_s = 1.0 / 500.0

        first = sim.reset(Run)
        reference = Plant(example(2), 1.0 / 500.0, 5)
        self.assertEqual(list(first.x), reference.x)
        for k in range(50):
            sim.s = S if k > 10 else 0.0
            out = sim.advance([0.1 * k], Run.period_s)
            reference.advance([0.1 * k], sim.s)
            self.assertEqual(list(out.x), reference.x)
            self.assertEqual(out.f, [reference.uncertainty_now()])


if __name__ == "__main__":
    unittest.main()
