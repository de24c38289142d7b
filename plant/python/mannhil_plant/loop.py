"""The plant's tick loop, after ``harness/src/run/plant/process.rs`` and docs/protocol.md §4.

Every tick ``k``: wake (realtime: on the absolute ``CLOCK_MONOTONIC`` tick,
sleep then spin; lockstep: at once); in realtime, a plant that wakes only at or
after ``tick + deadline`` skips the tick (a miss, nothing published); otherwise
publish ``x_k`` and wait for the control answering it (realtime: until the
deadline; lockstep: as long as the controller lives), discarding late ones and
holding the last ``u`` and ``s`` on a miss; then integrate one period. The
last state carries ``FLAG_END``, ``tick`` = ticks run, and the end code.
"""

import math
import time
import traceback

from . import wire
from .endpoint import (SLOW_NS, Endpoint, PlantError, Wake, now_ns, off_cpu,
                       sleep_until_then_spin, thread_usage)
from .faults import inject
from .simulator import Diverged, Outputs, RunParams, Simulator, Unfit

#: After this long without a control (across ticks) the plant checks thoroughly
#: that the controller lives (its node is not dead), ns.
PEER_CHECK_NS = 50_000_000
#: Polls between two quick liveness checks (its control publisher exists).
POLLS_PER_PEER_CHECK = 4096

_now = time.clock_gettime_ns
_MONO = time.CLOCK_MONOTONIC
_isfinite = math.isfinite
_TAKEN, _LATE, _ENDED = 0, 1, 2


class Stop:
    """Set by the signal handlers; the loop polls ``requested``."""

    requested = False


class Outcome:
    """How the run ended and the plant's counters, for the summary line and the exit status."""

    def __init__(self, loop: "TickLoop", ticks: int, code: int, text: str, by_controller: bool):
        self.loop, self.ticks, self.code, self.text = loop, ticks, code, text
        self.by_controller = by_controller

    @property
    def exit_status(self) -> int:
        """0 after a complete run or when the controller ended it as diverged, 2 when the
        simulator found the run unfit for its options (:class:`Unfit`), else 1."""
        if self.loop.unfit:
            return 2
        ok = (wire.END_COMPLETE, wire.END_DIVERGED) if self.by_controller else (wire.END_COMPLETE,)
        return 0 if self.code in ok else 1

    def summary(self) -> str:
        """One line for the terminal."""
        how = wire.end_name(self.code) + (f": {self.text}" if self.text else "")
        if self.by_controller:
            how = "the controller ended the run: " + how
        c = self.loop
        return (
            f"mannhil_plant: {how}; {self.ticks} ticks, misses {c.misses}, "
            f"late discarded {c.late_discarded}, skipped {c.skipped}, "
            f"controls lost {c.controls_lost}, longest wait gap {c.max_gap_ns / 1e3:.0f} µs"
        )


def _violation(text: str) -> PlantError:
    return PlantError(wire.END_PROTOCOL_VIOLATION, "the controller broke the protocol: " + text)


class TickLoop:
    """One run of ``sim`` against the controller that accepted it with ``run``."""

    def __init__(self, sim: Simulator, ep: Endpoint, run: RunParams, spin_ns: int,
                 stop: Stop, fault=None) -> None:
        self.sim, self.ep, self.run, self.spin_ns, self.stop = sim, ep, run, spin_ns, stop
        self.fault, self.fault_tick = fault if fault else (None, 0)
        self.n, self.m, self.n_extra = run.n, run.m, len(sim.extra_names)
        self.limits = sim.limits()
        self.zeros_m = [0.0] * self.m
        self.zeros_extra = [0.0] * self.n_extra
        self.held_u = [0.0] * self.m
        self.held_s = 0.0
        # What the next state sends (zeros until reset returns, e.g. if it raises).
        self.x = [0.0] * self.n
        self.f = self.u_applied = self.zeros_m
        self.extra = self.zeros_extra
        self.misses = self.late_discarded = self.skipped = self.controls_lost = 0
        self.max_gap_ns = self.tick_gap_ns = self.wake_gap_ns = self.busy_off_cpu_ns = 0
        self.busy_kind = self.wake_gap_kind = wire.KIND_UNTOLD
        # The longest step since the last state published (sent as prev_step_ns).
        self.step_ns = 0
        self.prev_status, self.prev_receive_ns = wire.PREV_NONE, 0
        self.catching_up = self.control_came = False
        #: (since when, how many ticks) every tick has been skipped, or None.
        self.behind = None
        self.next_control_seq = 0
        self.peer_check_ns = min(PEER_CHECK_NS, run.peer_timeout_ns or PEER_CHECK_NS)
        self.next_peer_check = 0
        self.peer_end = None
        #: ``reset`` raised :class:`Unfit`: the plant exits with status 2.
        self.unfit = False

    def execute(self) -> Outcome:
        """Runs every tick, then publishes the END state; never raises for a failed run."""
        r = self.run
        period, deadline = r.period_ns, r.deadline_ns
        start_ns = now_ns() + 2 * max(period, 1_000_000)
        self.next_peer_check = now_ns() + self.peer_check_ns
        code, text, tick = wire.END_COMPLETE, "", 0
        try:
            self.take(self.call(self.sim.reset, r), self.zeros_m)
            while tick < r.steps:
                if self.stop.requested:
                    raise PlantError(wire.END_INTERRUPTED, "stopped by a signal")
                if r.realtime:
                    tick_ns = start_ns + tick * period
                    wake = sleep_until_then_spin(tick_ns, self.spin_ns)
                    wake_ns = wake.at_ns
                    self.note_wake_gap(wake)
                    if wake_ns >= tick_ns + deadline:
                        self.skipped += 1
                        self.catching_up = True
                        self.miss()
                        self.check_overload(wake_ns)
                    else:
                        self.behind = None
                        if not self.exchange(tick, tick_ns, wake_ns, tick_ns + deadline):
                            break
                else:
                    tick_ns = wake_ns = now_ns()
                    if not self.exchange(tick, tick_ns, wake_ns, None):
                        break
                self.advance()
                tick += 1
        except PlantError as e:
            code, text = e.code, str(e)
        except KeyboardInterrupt:
            code, text = wire.END_INTERRUPTED, "stopped by a signal"
        if self.peer_end is not None:
            code, text = self.peer_end
        try:
            now = now_ns()
            self.publish(tick, now, now, wire.FLAG_END, code, text)
        except Exception as e:  # the run's outcome stands; say why the END is missing
            text = f"{text}; sending the END state failed: {e}" if text else f"sending the END state failed: {e}"
            code = code if code != wire.END_COMPLETE else wire.END_FAILED
        return Outcome(self, tick, code, text, self.peer_end is not None)

    def note_wake_gap(self, wake: Wake) -> None:
        """Keeps the pause the next state reports and its kind: the wake-up's or the last step's.

        While catching up after skipped ticks, the next state carries the
        longest pause of the catch-up, not the last.
        """
        self.max_gap_ns = max(self.max_gap_ns, wake.gap_ns)
        gap, kind = wake.gap_ns, wake.kind
        if self.busy_off_cpu_ns > gap:
            gap, kind = self.busy_off_cpu_ns, self.busy_kind
        if not self.catching_up or gap > self.wake_gap_ns:
            self.wake_gap_ns, self.wake_gap_kind = gap, kind

    def check_overload(self, now: int) -> None:
        """Counts a skipped tick; after a peer time-out of skipping every tick, ends the run.

        A catch-up after a stall takes a few ticks; one that never ends means
        each tick's own work takes longer than its period.
        """
        since, ticks = self.behind or (now, 0)
        self.behind = (since, ticks + 1)
        behind_ns = now - since
        if behind_ns < max(self.run.peer_timeout_ns, 1):
            return
        achieved = (ticks + 1) / (behind_ns / 1e9)
        raise PlantError(
            wire.END_FAILED,
            f"the loop cannot keep run.rate_hz = {self.run.rate_hz:g} Hz: it ran {achieved:.0f} "
            f"ticks/s, skipping all for {behind_ns // 1_000_000} ms")

    def call(self, method, *args):
        """Calls a simulator method; an exception becomes a ``failed`` END with its message."""
        try:
            return method(*args)
        except Diverged as e:
            raise PlantError(wire.END_DIVERGED, str(e)) from e
        except Unfit as e:
            self.unfit = True
            raise PlantError(wire.END_FAILED, str(e)) from e
        except Exception as e:
            traceback.print_exc()
            raise PlantError(wire.END_FAILED, f"{type(e).__name__}: {e}") from e

    def take(self, out, applied) -> None:
        """Keeps what ``reset``/``advance`` returned for the next state, checking it."""
        if isinstance(out, Outputs):
            x, f, u_applied, extra = out.x, out.f, out.u_applied, out.extra
        else:
            x, f, u_applied, extra = out, None, None, None
        self.x = _checked("x", x, self.n)
        self.f = self.zeros_m if f is None else _checked("f", f, self.m)
        self.u_applied = applied if u_applied is None else _checked("u_applied", u_applied, self.m)
        self.extra = self.zeros_extra if extra is None else _checked("extra", extra, self.n_extra)

    def advance(self) -> None:
        """Integrates one period with the held ``u`` and ``s``, timing its time off the CPU.

        A plant busy with its own step is not stalled, nor one whose
        simulator blocked by itself (a voluntary switch); one kept from its
        CPU is. A step under ``SLOW_NS`` cannot hide a stall.
        """
        sim = self.sim
        sim.s = self.held_s
        before = thread_usage()
        wall0 = _now(_MONO)
        out = self.call(sim.advance, self.held_u, self.run.period_s)
        wall = _now(_MONO) - wall0
        if wall >= SLOW_NS:
            self.busy_off_cpu_ns, self.busy_kind = off_cpu(before, thread_usage(), wall)
        else:
            self.busy_off_cpu_ns, self.busy_kind = 0, wire.KIND_UNTOLD
        self.step_ns = max(self.step_ns, wall)
        self.take(out, self.held_u)

    def miss(self) -> None:
        """Counts a missed deadline; the held ``u`` and ``s`` stay."""
        self.misses += 1
        self.prev_status = wire.PREV_MISSED
        self.prev_receive_ns = 0

    def publish(self, tick: int, tick_ns: int, wake_ns: int, flags: int = 0,
                code: int = wire.END_NONE, text: str = "") -> int:
        """Publishes the kept outputs and the counters as the state of ``tick``; returns its seq."""
        fault = None
        if self.fault is not None and flags == 0 and tick >= self.fault_tick:
            # The first state published at or after the fault's tick (a
            # realtime plant may skip the tick itself).
            fault, self.fault = self.fault, None
            inject(fault, self)
        n, m = self.n, self.m
        sample, msg = self.ep.loan_state()
        msg.t = float(tick) * self.run.period_s
        msg.n = n
        msg.m = m
        msg.x[:n] = self.x
        msg.f[:m] = self.f
        msg.u_applied[:m] = self.u_applied
        if self.n_extra:
            msg.extra[: self.n_extra] = self.extra
        if fault == "nan-state":
            msg.x[0] = math.nan
        msg.wake_ns = wake_ns
        msg.prev_control_receive_ns = self.prev_receive_ns
        msg.max_gap_ns = self.tick_gap_ns
        msg.misses = self.misses
        msg.late_discarded = self.late_discarded
        msg.controls_lost = self.controls_lost
        msg.prev_status = self.prev_status
        msg.wake_gap_us = wire.wake_gap_field(self.wake_gap_ns, self.wake_gap_kind)
        msg.prev_step_ns = min(self.step_ns, 0xFFFF_FFFF)
        if flags & wire.FLAG_END:
            msg.end_code = code
            wire.put_str(msg.end_text, text)
        seq = self.ep.send(sample, tick, tick_ns, flags)
        self.step_ns = 0
        return seq

    def exchange(self, tick: int, tick_ns: int, wake_ns: int, deadline) -> bool:
        """Publishes the state of ``tick`` and waits for its control.

        ``deadline`` is the absolute on-time limit (``None`` in lockstep:
        wait as long as the controller lives). Returns False when the
        controller ended the run.
        """
        seq = self.publish(tick, tick_ns, wake_ns)
        # The state just sent reported the pauses of the waits since the last
        # control came: after ticks without one, those of all of them.
        if self.control_came:
            self.tick_gap_ns = 0
        self.control_came = self.catching_up = False
        sub, stop, blocking = self.ep.control_sub, self.stop, self.ep.blocking
        last = min(wake_ns, _now(_MONO))
        polls = 0
        while True:
            if blocking:
                until = self.next_peer_check if deadline is None else min(deadline, self.next_peer_check)
                sample = self.ep.next_control(until)
            else:
                sample = sub.receive()
            now = _now(_MONO)
            # A blocking wait is no evidence that the plant was kept from its CPU.
            gap = 0 if blocking else now - last
            last = now
            if gap > self.tick_gap_ns:
                self.tick_gap_ns = gap
                if gap > self.max_gap_ns:
                    self.max_gap_ns = gap
            if sample is not None:
                self.next_peer_check = now + self.peer_check_ns
                got = self.receive(sample, seq, now, deadline)
                if got == _LATE:
                    continue
                return got == _TAKEN
            if deadline is not None and now >= deadline:
                self.miss()
                return True
            polls += 1
            silent = now >= self.next_peer_check
            if silent or polls % POLLS_PER_PEER_CHECK == 0:
                if silent:
                    self.next_peer_check = now + self.peer_check_ns
                if not self.ep.controller_alive(thorough=silent):
                    raise PlantError(wire.END_PEER_GONE,
                                     f"the controller is gone (no control for tick {tick})")
            if stop.requested:
                raise PlantError(wire.END_INTERRUPTED, "stopped by a signal")

    def receive(self, sample, seq: int, now: int, deadline) -> int:
        """Handles one control sample: taken (held), late (discarded) or the controller's END."""
        try:
            hdr = sample.user_header().contents
            if hdr.protocol_version != wire.PROTOCOL_VERSION:
                raise _violation(f"control header protocol_version {hdr.protocol_version}, "
                                 f"expected {wire.PROTOCOL_VERSION}")
            if hdr.run_id != self.run.run_id:
                raise _violation(f"control header run_id {hdr.run_id:016x}, "
                                 f"expected {self.run.run_id:016x}")
            if hdr.seq > self.next_control_seq:
                self.controls_lost += hdr.seq - self.next_control_seq
            self.next_control_seq = max(self.next_control_seq, hdr.seq + 1)
            msg = sample.payload().contents
            if hdr.flags & wire.FLAG_END:
                code = msg.end_code if msg.end_code < len(wire.END_NAMES) else wire.END_FAILED
                self.peer_end = (code, wire.get_str(msg.end_text))
                return _ENDED
            if msg.state_seq < seq:
                self.late_discarded += 1
                return _LATE
            if msg.state_seq > seq:
                raise _violation(f"control.state_seq {msg.state_seq} answers a state "
                                 f"not sent yet (the last was seq {seq})")
            if msg.m != self.m:
                raise _violation(f"control.m {msg.m}, the handshake agreed m = {self.m}")
            self.hold(msg)
        finally:
            sample.delete()
        self.control_came = True
        if deadline is None or now <= deadline:
            self.prev_status = wire.PREV_ON_TIME
            self.prev_receive_ns = now
        else:
            self.miss()
        return _TAKEN

    def hold(self, msg) -> None:
        """Holds the control's ``s`` and its ``u``, clipped to the declared limits."""
        s, u, held = msg.s, msg.u, self.held_u
        if not _isfinite(s):
            raise _violation(f"control.s is {s}")
        for j in range(self.m):
            v = u[j]
            if not _isfinite(v):
                raise _violation(f"control.u[{j}] is {v}")
            if self.limits is not None:
                v = min(max(v, self.limits[0][j]), self.limits[1][j])
            held[j] = v
        self.held_s = s


def _checked(what: str, values, count: int):
    """``values`` if it has ``count`` finite entries; else a ``failed`` PlantError."""
    if len(values) != count:
        raise PlantError(wire.END_FAILED,
                         f"the simulator returned {len(values)} values of {what}, expected {count}")
    for v in values:
        if not _isfinite(v):
            raise PlantError(wire.END_FAILED, f"the simulator returned a non-finite {what}: {v}")
    return values
