"""How the plant loop names its pauses: the step's time off the CPU, the longest
step, the kind of a wake-up gap and the ``wake_gap_us`` field.

No test bounds a time from above: on a busy host any step may take longer.
The scripted ones replace the clock and the usage readings.
"""

import random
import time
import unittest
from unittest import mock

from mannhil_plant import RunParams, Simulator, wire
from mannhil_plant import endpoint
from mannhil_plant.endpoint import SLOW_NS, Usage, Wake, off_cpu, sleep_until_then_spin
from mannhil_plant.loop import Stop, TickLoop

from .fake_controller import FakeController, start_plant

SLEEP_S = 0.030
SLEEP_NS = 30_000_000
#: The plant of the end-to-end test: its advance after tick SLOW_TICK sleeps 30 ms.
SLOW_TICK = 3
SLEEPER = f"""
import time
from mannhil_plant import Simulator, serve
class Sleeper(Simulator):
    n_outputs, n_inputs = 1, 1
    def reset(self, run):
        self.k = 0
        return [0.0]
    def advance(self, u, h):
        if self.k == {SLOW_TICK}:
            time.sleep({SLEEP_S})
        self.k += 1
        return [0.0]
serve(Sleeper())
"""


class Stepper(Simulator):
    """One output; each advance runs the next of ``steps`` (the last one again at the end)."""

    n_outputs, n_inputs = 1, 1

    def __init__(self, *steps):
        self.steps = list(steps)

    def reset(self, run):
        return [0.0]

    def advance(self, u, h):
        step = self.steps.pop(0) if len(self.steps) > 1 else self.steps[0]
        step()
        return [0.0]


class StubEndpoint:
    """Keeps the states a TickLoop publishes instead of sending them."""

    blocking = False

    def __init__(self):
        self.states = []

    def loan_state(self):
        msg = wire.StateMsg()
        return msg, msg

    def send(self, sample, tick, tick_ns, flags=0):
        self.states.append(wire.StateMsg.from_buffer_copy(sample))
        return len(self.states) - 1


def loop_with(*steps) -> TickLoop:
    """A realtime 1 kHz TickLoop of a Stepper, publishing into a StubEndpoint."""
    run = RunParams(run_id=1, realtime=True, rate_hz=1000.0, period_s=1e-3,
                    period_ns=1_000_000, deadline_ns=1_000_000, steps=10,
                    peer_timeout_ns=200_000_000, n=1, m=1)
    return TickLoop(Stepper(*steps), StubEndpoint(), run, 300_000, Stop())


def spin_cpu(ns):
    """Runs on the CPU until the thread used ``ns`` of it."""
    start = time.thread_time_ns()
    while time.thread_time_ns() - start < ns:
        pass


def nothing():
    """A step that does nothing."""


def scripted_clock(times, step_ns=10_000):
    """A ``clock_gettime_ns`` stand-in returning ``times``, then advancing ``step_ns`` per call."""
    it, now = iter(times), [0]

    def clock(_clock_id):
        now[0] = next(it, now[0] + step_ns)
        return now[0]

    return clock


def readings(*usages):
    """A ``thread_usage`` stand-in returning ``usages`` in turn; ``call_count`` counts the reads."""
    return mock.Mock(side_effect=list(usages))


class WakeGapField(unittest.TestCase):
    """``wake_gap_us``: the gap in bits 0-29, its kind in bits 30-31."""

    def test_it_packs_and_unpacks_the_gap_and_kind(self):
        for kind in (wire.KIND_UNTOLD, wire.KIND_HYPERVISOR, wire.KIND_PREEMPTED):
            field = wire.wake_gap_field(1_234_567, kind)
            self.assertEqual(field, 1234 | kind << 30)
            self.assertEqual(wire.wake_gap_parts(field), (1234, kind))

    def test_it_saturates_the_gap_but_keeps_the_kind(self):
        field = wire.wake_gap_field(10**15, wire.KIND_PREEMPTED)
        self.assertEqual(wire.wake_gap_parts(field), (wire.WAKE_GAP_US_MAX, wire.KIND_PREEMPTED))
        self.assertEqual(wire.WAKE_GAP_US_MAX, 2**30 - 1)
        self.assertEqual(wire.wake_gap_parts(wire.wake_gap_field(-5, wire.KIND_UNTOLD)), (0, 0))

    def test_every_value_fits_the_u32_field(self):
        msg = wire.StateMsg()
        field = wire.wake_gap_field(10**15, wire.KIND_PREEMPTED)
        msg.wake_gap_us = field
        self.assertEqual(msg.wake_gap_us, field)


class Step(unittest.TestCase):
    """The step's time off the CPU and the longest step sent as ``prev_step_ns``."""

    def test_a_sleeping_step_is_its_own_time_never_off_the_cpu(self):
        loop = loop_with(lambda: time.sleep(SLEEP_S))
        loop.advance()
        self.assertGreaterEqual(loop.step_ns, SLEEP_NS)
        self.assertEqual((loop.busy_off_cpu_ns, loop.busy_kind), (0, wire.KIND_UNTOLD))

    def test_a_spinning_step_is_on_the_cpu(self):
        loop = loop_with(lambda: spin_cpu(5_000_000))
        loop.advance()
        # Whatever the host did meanwhile, the 5 ms spun are not off the CPU.
        self.assertLessEqual(loop.busy_off_cpu_ns, loop.step_ns - 5_000_000)
        self.assertEqual(loop.busy_off_cpu_ns == 0, loop.busy_kind == wire.KIND_UNTOLD)

    def test_the_longest_step_since_the_last_state_is_sent_then_forgotten(self):
        loop = loop_with(lambda: time.sleep(SLEEP_S), nothing)
        for _ in range(3):
            loop.advance()
        self.assertGreaterEqual(loop.step_ns, SLEEP_NS, "the fast steps after it keep it")
        loop.publish(3, 0, 0)
        self.assertGreaterEqual(loop.ep.states[-1].prev_step_ns, SLEEP_NS)
        self.assertEqual(loop.step_ns, 0)

    def scripted_step(self, wall_ns, before, after):
        """Runs one step of ``wall_ns`` between the usage readings ``before`` and ``after``."""
        loop = loop_with(nothing)
        usage = readings(before, after)
        with mock.patch("mannhil_plant.loop._now", scripted_clock([0, wall_ns])), \
                mock.patch("mannhil_plant.loop.thread_usage", usage):
            loop.advance()
        return loop.busy_off_cpu_ns, loop.busy_kind, usage.call_count

    def test_a_slow_step_is_told_by_its_context_switches(self):
        start = Usage(1_000_000, 5, 5)
        cases = [
            (Usage(1_030_000, 5, 5), (70_000, wire.KIND_HYPERVISOR, 2)),
            (Usage(1_030_000, 5, 6), (70_000, wire.KIND_PREEMPTED, 2)),
            (Usage(1_030_000, 6, 6), (0, wire.KIND_UNTOLD, 2)),
        ]
        for after, expected in cases:
            self.assertEqual(self.scripted_step(100_000, start, after), expected, after)

    def test_a_step_under_50_us_is_not_read_after(self):
        told = self.scripted_step(SLOW_NS - 1, Usage(0, 0, 0), Usage(0, 0, 9))
        self.assertEqual(told, (0, wire.KIND_UNTOLD, 1))

    def test_more_cpu_than_wall_time_is_nothing_off_the_cpu(self):
        self.assertEqual(off_cpu(Usage(0, 0, 0), Usage(90_000, 0, 1), 80_000), (0, wire.KIND_UNTOLD))


class WakeUp(unittest.TestCase):
    """The kind of the longest gap of a wake-up (sleep, then spin)."""

    def wake(self, times, *usages, deadline_ns=2_000_000, spin_ns=10**9):
        """Runs ``sleep_until_then_spin`` on a scripted clock; returns (wake, usage reads, log)."""
        log = []
        usage = mock.Mock(side_effect=self.logged(log, "usage", list(usages)))
        sleep = self.logged(log, "sleep", [None])
        with mock.patch("mannhil_plant.endpoint._now", scripted_clock(times)), \
                mock.patch("mannhil_plant.endpoint.thread_usage", usage), \
                mock.patch.object(endpoint.time, "sleep", sleep):
            return sleep_until_then_spin(deadline_ns, spin_ns), usage.call_count, log

    @staticmethod
    def logged(log, name, results):
        """A stand-in that notes ``name`` in ``log`` and returns ``results`` in turn."""
        def call(*_args):
            log.append(name)
            return results.pop(0)
        return call

    def test_a_spin_gap_is_told_by_the_context_switches_around_the_spin(self):
        start = Usage(0, 3, 3)
        cases = [(Usage(0, 3, 3), wire.KIND_HYPERVISOR), (Usage(0, 3, 4), wire.KIND_PREEMPTED),
                 (Usage(0, 4, 4), wire.KIND_UNTOLD)]
        for after, kind in cases:
            # No sleep (the spin covers it all); a 200 µs gap in the spin.
            wake, reads, _ = self.wake([1_000_000, 1_000_000, 1_010_000, 1_210_000], start, after)
            self.assertEqual((wake.gap_ns, wake.kind, reads), (200_000, kind, 2), after)
            self.assertGreaterEqual(wake.at_ns, 2_000_000)

    def test_a_short_spin_gap_is_untold_and_not_read_after(self):
        wake, reads, _ = self.wake([1_000_000, 1_000_000, 1_040_000], Usage(0, 0, 0))
        self.assertEqual((wake.gap_ns, wake.kind, reads), (40_000, wire.KIND_UNTOLD, 1))

    def test_an_oversleep_is_untold_and_the_sleep_is_not_counted(self):
        # Sleep until 800 µs, wake at 1100 µs (300 µs late), then a 200 µs gap in the spin.
        times = [0, 1_100_000, 1_110_000, 1_310_000]
        wake, reads, log = self.wake(times, Usage(0, 0, 0), deadline_ns=2_000_000, spin_ns=1_200_000)
        self.assertEqual((wake.gap_ns, wake.kind, reads), (300_000, wire.KIND_UNTOLD, 1))
        self.assertEqual(log, ["sleep", "usage"], "the usage is read after the sleep returned")

    def test_a_real_wake_up_reaches_its_deadline_and_tells_only_a_long_gap(self):
        deadline = endpoint.now_ns() + 2_000_000
        wake = sleep_until_then_spin(deadline, 500_000)
        self.assertGreaterEqual(wake.at_ns, deadline)
        self.assertGreaterEqual(wake.gap_ns, 0)
        if wake.kind != wire.KIND_UNTOLD:
            self.assertGreaterEqual(wake.gap_ns, SLOW_NS)

    def test_a_catch_up_keeps_the_longest_gap_with_its_kind(self):
        loop = loop_with(nothing)
        loop.note_wake_gap(Wake(0, 20_000, wire.KIND_UNTOLD))
        loop.catching_up = True
        loop.note_wake_gap(Wake(0, 300_000, wire.KIND_HYPERVISOR))
        loop.note_wake_gap(Wake(0, 100_000, wire.KIND_PREEMPTED))
        self.assertEqual((loop.wake_gap_ns, loop.wake_gap_kind), (300_000, wire.KIND_HYPERVISOR))
        loop.busy_off_cpu_ns, loop.busy_kind = 500_000, wire.KIND_PREEMPTED
        loop.note_wake_gap(Wake(0, 10, wire.KIND_UNTOLD))
        self.assertEqual((loop.wake_gap_ns, loop.wake_gap_kind), (500_000, wire.KIND_PREEMPTED))
        loop.catching_up, loop.busy_off_cpu_ns = False, 0
        loop.note_wake_gap(Wake(0, 10, wire.KIND_UNTOLD))
        self.assertEqual((loop.wake_gap_ns, loop.wake_gap_kind), (10, wire.KIND_UNTOLD))


class Realtime(unittest.TestCase):
    """A realtime run against the fake controller."""

    def test_a_slow_step_reaches_the_next_state_across_skipped_ticks(self):
        run_id = random.getrandbits(64)
        plant = start_plant(["-c", SLEEPER, "--run-id", f"{run_id:016x}"])
        fake = FakeController(run_id, steps=20, clock=wire.CLOCK_REALTIME, rate_hz=200.0)
        fake.serve()
        stderr = plant.communicate(timeout=20)[1]
        self.assertEqual(plant.returncode, 0, stderr)
        hdr, after = next((h, m) for h, m in fake.states if h.tick > SLOW_TICK)
        # The 30 ms step made the plant skip at least the next tick (deadline 5 ms).
        self.assertGreater(hdr.tick, SLOW_TICK + 1, stderr)
        self.assertGreaterEqual(after.prev_step_ns, SLEEP_NS, f"tick {hdr.tick}: {stderr}")


if __name__ == "__main__":
    unittest.main()
