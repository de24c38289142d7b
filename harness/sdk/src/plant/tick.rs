//! The plant's per-tick loop: wake (realtime: on the absolute tick, sleep
//! then spin; lockstep: at once), publish `x_k`, wait for `u_k` until the
//! deadline, hold the last control on a miss and discard late ones, then
//! advance one period. It never stalls for the controller in realtime, and
//! watches that the controller lives in both clock modes.

use std::sync::atomic::Ordering;

use super::PlantMonitor;
use super::holds::TakenControls;
use super::info::{Outputs, PlantInfo, RunParams, Simulator, Step};
use super::report::{PlantEnding, PlantReport};
use super::runner::{OnStall, PlantRunner};
use crate::clock::{now_ns, sleep_until_then_spin_marking};
use crate::transport::wire::{EndCode, FLAG_END, MAX_INPUT, PREV_MISSED, PREV_NONE};
use crate::transport::{PeerStatus, PlantEndpoint, SeqTracker, StepHeader};
use crate::usage::{Pause, PauseKind, UsageProbe};

/// Polls between two peer-liveness checks while waiting.
pub(super) const POLLS_PER_PEER_CHECK: u32 = 4096;
/// The first tick is scheduled this many periods (at least 1 ms each) after
/// the loop starts, so that both sides are spinning when it comes.
const START_PERIODS: u64 = 2;
/// A step or a gap of at least this wall time is read against the usage
/// mark: a shorter one cannot hide a stall (the controller's default
/// `run.stall_us`).
pub(super) const STALL_NS: u64 = 50_000;

/// The evidence and counters the states carry (docs/protocol.md §4).
#[derive(Default)]
pub(super) struct Counters {
    pub(super) misses: u64,
    pub(super) late_discarded: u64,
    pub(super) skipped: u64,
    pub(super) streak: u64,
    pub(super) max_gap_ns: u64,
    pub(super) prev_status: u32,
    pub(super) prev_receive_ns: u64,
    pub(super) tick_gap: Pause,
    pub(super) wake_gap: Pause,
    pub(super) busy_off_cpu: Pause,
    /// The usage mark taken in the wake's slack, read after a slow step.
    pub(super) probe: UsageProbe,
    /// The longest step since the last state went out, ns (sent as
    /// `prev_step_ns`, so a slow step outlives the ticks skipped after it).
    pub(super) step_ns: u64,
    /// Ticks were skipped since the last state went out.
    pub(super) catching_up: bool,
    /// A control came in the last wait.
    pub(super) control_came: bool,
    /// Since when (ns) and for how many ticks the plant has skipped every
    /// tick: behind its schedule, catching up.
    pub(super) behind: Option<(u64, u64)>,
}

/// One tick's schedule: when it was due, when the plant woke, and until when
/// it waits for the control and still counts it as on time.
#[derive(Clone, Copy)]
pub(super) struct TickPlan {
    pub(super) tick: u64,
    pub(super) tick_ns: u64,
    pub(super) wake_ns: u64,
    pub(super) wait_until: u64,
    pub(super) deadline: u64,
}

/// How one exchange ended the tick.
pub(super) enum Exchange {
    Continue,
    ControllerEnded(EndCode, String),
}

/// The running loop of one plant.
pub(super) struct TickLoop<'r> {
    pub(super) runner: &'r PlantRunner,
    pub(super) endpoint: PlantEndpoint,
    pub(super) params: RunParams,
    pub(super) n: usize,
    pub(super) m: usize,
    pub(super) limits: Option<([f64; MAX_INPUT], [f64; MAX_INPUT])>,
    pub(super) out: Outputs,
    pub(super) seq: SeqTracker,
    pub(super) held_u: [f64; MAX_INPUT],
    pub(super) held_s: f64,
    /// Which ticks' own controls were taken (the rest held an older one).
    pub(super) taken: TakenControls,
    pub(super) c: Counters,
}

impl<'r> TickLoop<'r> {
    pub(super) fn new(
        runner: &'r PlantRunner,
        endpoint: PlantEndpoint,
        params: RunParams,
        info: &PlantInfo,
    ) -> Self {
        let limits = info.limits.as_ref().map(|(lo, hi)| {
            let (mut a, mut b) = ([f64::NEG_INFINITY; MAX_INPUT], [f64::INFINITY; MAX_INPUT]);
            a[..info.m].copy_from_slice(&lo[..info.m]);
            b[..info.m].copy_from_slice(&hi[..info.m]);
            (a, b)
        });
        TickLoop {
            runner,
            endpoint,
            params,
            n: info.n,
            m: info.m,
            limits,
            out: Outputs::default(),
            seq: SeqTracker::new(),
            held_u: [0.0; MAX_INPUT],
            held_s: 0.0,
            taken: TakenControls::for_steps(params.steps),
            c: Counters {
                prev_status: PREV_NONE,
                ..Counters::default()
            },
        }
    }

    pub(super) fn run<S: Simulator, M: PlantMonitor>(
        mut self,
        sim: &mut S,
        monitor: &mut M,
    ) -> PlantReport {
        let (ending, error, ticks) = match sim.reset(&self.params, &mut self.out) {
            Ok(()) => self.ticks(sim, monitor),
            Err(e) => (
                PlantEnding::SimulatorFailed,
                Some(format!("reset failed: {e}")),
                0,
            ),
        };
        let mut error = error;
        if ending.sends_end() {
            let text = error.clone().unwrap_or_default();
            let now = now_ns();
            if let Err(e) = self.publish(ticks, now, now, Some((ending.end_code(), &text))) {
                error.get_or_insert_with(|| format!("sending the final END failed: {e}"));
            }
        }
        PlantReport {
            ending,
            params: Some(self.params),
            ticks,
            misses: self.c.misses,
            late_discarded: self.c.late_discarded,
            skipped: self.c.skipped,
            max_gap_ns: self.c.max_gap_ns,
            control_seq: self.seq.counts(),
            holds: self.taken.holds(ticks),
            error,
        }
    }

    fn ticks<S: Simulator, M: PlantMonitor>(
        &mut self,
        sim: &mut S,
        monitor: &mut M,
    ) -> (PlantEnding, Option<String>, u64) {
        let p = self.params;
        let start_ns = now_ns() + START_PERIODS * p.period_ns.max(1_000_000);
        let mut tick = 0;
        while tick < p.steps {
            if self.runner.stop.load(Ordering::Relaxed) {
                return (
                    PlantEnding::Interrupted,
                    Some(crate::signals::interrupted()),
                    tick,
                );
            }
            let plan = self.wake(tick, start_ns);
            if p.realtime()
                && plan.wake_ns >= plan.deadline
                && self.runner.on_stall == OnStall::Skip
            {
                self.c.skipped += 1;
                self.c.catching_up = true;
                self.miss();
                if let Some(e) = self.overloaded(plan.wake_ns) {
                    return (PlantEnding::Overloaded, Some(e), tick);
                }
            } else {
                self.c.behind = None;
                match self.exchange(plan) {
                    Ok(Exchange::Continue) => {}
                    Ok(Exchange::ControllerEnded(code, text)) => {
                        return (PlantEnding::ControllerEnded(code), Some(text), tick);
                    }
                    Err((ending, e)) => return (ending, Some(e), tick),
                }
            }
            if let Err(e) = self.advance(sim, monitor, tick) {
                return (
                    PlantEnding::SimulatorFailed,
                    Some(format!("advance from tick {tick} failed: {e}")),
                    tick,
                );
            }
            tick += 1;
            let abort = self.runner.abort_after_misses;
            if abort > 0 && self.c.streak >= abort {
                let e = format!(
                    "aborted after {} consecutive misses (run.abort_after_misses)",
                    self.c.streak
                );
                return (PlantEnding::Aborted, Some(e), tick);
            }
        }
        (PlantEnding::Complete, None, tick)
    }

    /// Counts a skipped tick that woke at `now`; after a peer time-out spent
    /// skipping every tick, the loop cannot keep the rate: why, in words.
    /// A catch-up after a stall takes a few ticks; one that never ends means
    /// each tick's own work takes longer than its period.
    fn overloaded(&mut self, now: u64) -> Option<String> {
        let (since, ticks) = self.c.behind.get_or_insert((now, 0));
        *ticks += 1;
        let behind_ns = now - *since;
        if behind_ns < self.params.peer_timeout_ns.max(1) {
            return None;
        }
        let achieved = *ticks as f64 / (behind_ns as f64 / 1e9);
        // Short enough for the END's text (96 bytes).
        Some(format!(
            "the loop cannot keep run.rate_hz = {} Hz: it ran {achieved:.0} ticks/s, skipping all for {} ms",
            self.params.rate_hz,
            behind_ns / 1_000_000,
        ))
    }

    /// Waits for `tick` (realtime: its absolute time, sleeping then spinning;
    /// lockstep: not at all) and plans its exchange.
    fn wake(&mut self, tick: u64, start_ns: u64) -> TickPlan {
        let p = self.params;
        if !p.realtime() {
            let now = now_ns();
            self.c.wake_gap = Pause::default();
            return TickPlan {
                tick,
                tick_ns: now,
                wake_ns: now,
                wait_until: u64::MAX,
                deadline: u64::MAX,
            };
        }
        let tick_ns = start_ns + tick * p.period_ns;
        let spin = self.runner.spin_ns.unwrap_or(p.period_ns);
        let wake = sleep_until_then_spin_marking(tick_ns, spin, &mut self.c.probe);
        let gap = self.wake_pause(wake.max_gap_ns).longer(self.c.busy_off_cpu);
        // While catching up after skipped ticks, the pause that made the plant
        // late was seen by an earlier wake-up or step of the catch-up: the
        // next state carries the longest, not the last.
        self.c.wake_gap = if self.c.catching_up {
            self.c.wake_gap.longer(gap)
        } else {
            gap
        };
        self.c.max_gap_ns = self.c.max_gap_ns.max(wake.max_gap_ns);
        let passed = wake.at_ns >= tick_ns + p.deadline_ns;
        TickPlan {
            tick,
            tick_ns,
            wake_ns: wake.at_ns,
            wait_until: if passed { wake.at_ns } else { tick_ns } + p.deadline_ns,
            deadline: tick_ns + p.deadline_ns,
        }
    }

    /// The wake-up's longest gap, with its kind when it reached a stall
    /// (read against the mark of the spin: one system call, late anyway).
    fn wake_pause(&mut self, gap_ns: u64) -> Pause {
        if gap_ns < STALL_NS {
            return Pause::untold(gap_ns);
        }
        let kind = match self.c.probe.read() {
            // The sleep's own switch came before the mark.
            Some(off) if off.kind() != PauseKind::Blocked => off.kind(),
            _ => PauseKind::Untold,
        };
        Pause { ns: gap_ns, kind }
    }

    /// Whether the controller is still there. A controller that answered
    /// once and whose publisher can no longer be found is gone too (its
    /// ports closed before this plant first looked).
    pub(super) fn controller_alive(&mut self) -> bool {
        match self.endpoint.peer_status() {
            PeerStatus::Alive => true,
            PeerStatus::Gone => false,
            PeerStatus::NotSeen => self.seq.counts().received == 0,
        }
    }

    pub(super) fn miss(&mut self) {
        self.c.misses += 1;
        self.c.streak += 1;
        self.c.prev_status = PREV_MISSED;
        self.c.prev_receive_ns = 0;
    }

    /// Advances one period with the held control (clipped to the limits);
    /// a slow step's wall time off the CPU is kept as evidence for a late
    /// wake-up (a plant busy with its own step is not stalled, one kept from
    /// its CPU is; one that blocked by itself is not either).
    fn advance<S: Simulator, M: PlantMonitor>(
        &mut self,
        sim: &mut S,
        monitor: &mut M,
        tick: u64,
    ) -> Result<(), super::SimError> {
        let m = self.m;
        let mut u = self.held_u;
        if let Some((lo, hi)) = &self.limits {
            for i in 0..m {
                u[i] = u[i].clamp(lo[i], hi[i]);
            }
        }
        let h = self.params.h();
        self.out.t = (tick + 1) as f64 * h;
        self.out.u_applied[..m].copy_from_slice(&u[..m]);
        let step = Step {
            u: &u[..m],
            s: self.held_s,
            h,
            tick,
        };
        let start = now_ns();
        let result = sim.advance(&step, &mut self.out);
        let wall = now_ns() - start;
        // Off the CPU since the wake's mark, read only after a slow step; a
        // step that blocked by itself (I/O, a sleep, a lock) is its own time.
        self.c.busy_off_cpu = match wall >= STALL_NS {
            true => self
                .c
                .probe
                .read()
                .map_or(Pause::default(), |off| match off.kind() {
                    PauseKind::Blocked => Pause::default(),
                    _ => off.pause(),
                }),
            false => Pause::default(),
        };
        self.c.step_ns = self.c.step_ns.max(wall);
        monitor.plant_step(wall);
        result
    }

    pub(super) fn publish(
        &mut self,
        tick: u64,
        tick_ns: u64,
        wake_ns: u64,
        end: Option<(EndCode, &str)>,
    ) -> Result<u64, String> {
        let (n, m, out, c) = (self.n, self.m, &self.out, &self.c);
        let controls_lost = self.seq.counts().lost;
        let published = self
            .endpoint
            .publish_state(|hdr: &mut StepHeader, msg| {
                hdr.tick = tick;
                hdr.tick_time_ns = tick_ns;
                msg.t = out.t;
                msg.n = n as u32;
                msg.m = m as u32;
                msg.x[..n].copy_from_slice(&out.x[..n]);
                msg.f[..m].copy_from_slice(&out.f[..m]);
                msg.u_applied[..m].copy_from_slice(&out.u_applied[..m]);
                msg.extra = out.extra;
                msg.wake_ns = wake_ns;
                msg.prev_status = c.prev_status;
                msg.prev_control_receive_ns = c.prev_receive_ns;
                msg.set_wait_gap(c.tick_gap);
                msg.misses = c.misses;
                msg.late_discarded = c.late_discarded;
                msg.controls_lost = controls_lost;
                msg.set_wake_gap(c.wake_gap);
                msg.prev_step_ns = u32::try_from(c.step_ns).unwrap_or(u32::MAX);
                if let Some((code, text)) = end {
                    hdr.flags = FLAG_END;
                    msg.set_end(code, text);
                }
            })
            .map_err(|e| e.to_string())?;
        self.c.step_ns = 0;
        Ok(published.seq)
    }
}
