//! Deadline monitoring: every tick's timestamps go in, every miss comes out
//! counted and attributed to the segment of the loop that made it late.
//!
//! A tick's life (all `CLOCK_MONOTONIC` ns): scheduled `tick` → plant `wake` →
//! state `published` → controller `received` → control `published` → plant
//! received it (or the deadline passed). A miss is blamed on the segment that
//! overshot its share the most.
//!
//! A miss is also *explained by a host stall* when a process saw time in which
//! it did not run during the tick. That pause must reach the stall threshold
//! and last at least as long as the control was late. For the controller the
//! tick spans the state's wait, which after a stall includes the states queued
//! behind it. A pause is a gap between two polls of a busy-poll loop, an
//! oversleep, or compute wall time its thread spent off the CPU. A long
//! segment on its own is never a stall: time spent computing is the harness's
//! or the controller's own.
//!
//! Over a network transport (Zenoh) a late state or control delivery, and a
//! state lost on the way, are the network's: the message was in flight past
//! the deadline ([`MissCause::Network`]). The controller's timestamps are then
//! moved onto the plant's clock by the running offset estimate before a tick
//! is judged.

use mannhil_sdk::usage::{Pause, PerPause};
use serde::{Deserialize, Serialize};

mod summary;
mod weakly_hard;
pub use summary::{DeadlineSummary, MissEvent, WORST_KEPT};
pub use weakly_hard::{WINDOWS, WeaklyHard, WindowProfile, WindowTracker};

/// Why a control missed its deadline. Adding a cause is adding a variant
/// here: counts, the report, the summary line and the budget iterate over
/// [`MissCause::ALL`].
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    enum_map::Enum,
    strum::VariantArray,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum MissCause {
    /// The plant woke up late for the tick (or skipped it after a stall).
    PlantWokeLate,
    /// The plant's own step (its simulator's advance) ran past the tick:
    /// the plant could not wake in time however it was scheduled.
    PlantStepOverrun,
    /// The state reached the controller late (it was busy or descheduled).
    StateLate,
    /// The controller's compute overran.
    ComputeOverrun,
    /// The control was published in time but reached the plant late.
    ControlLate,
    /// No control came for the tick (the state or the control was lost).
    NoControl,
    /// Over a network transport: the state or the control was in flight
    /// (published, not yet delivered, or lost on the way) past the deadline.
    Network,
}

impl MissCause {
    /// Every cause, in report order.
    pub const ALL: &'static [MissCause] = <MissCause as strum::VariantArray>::VARIANTS;

    /// The snake_case name used in reports (the same as its serde name).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// One count per miss cause, serialised as a map keyed by cause name; reading
/// one back requires every cause.
pub type PerCause<T> = enum_map::EnumMap<MissCause, T>;

/// The timestamps of one tick the controller handled.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TickTimes {
    /// Tick number.
    pub tick: u64,
    /// Scheduled tick time.
    pub tick_ns: u64,
    /// The plant's wake-up.
    pub wake_ns: u64,
    /// The plant published the state.
    pub state_published_ns: u64,
    /// The controller received the state.
    pub state_received_ns: u64,
    /// The controller published the control.
    pub control_published_ns: u64,
    /// The controller's CPU time from the state's receipt to the control's
    /// publication, ns.
    pub compute_cpu_ns: u64,
    /// How long a process did not run during the tick, and why: for the
    /// controller, its pauses while the state waited for it plus its
    /// compute's wall time off the CPU; for the plant, its longest pause
    /// (busy-poll gap, oversleep, step time off the CPU); whichever is longer.
    pub max_gap: Pause,
    /// The plant's longest step since its previous state, ns
    /// (`StateMsg::prev_step_ns`; 0 when it does not tell).
    pub plant_step_ns: u64,
}

/// Accumulates misses, streaks and the worst events without allocating.
#[derive(Debug, Clone)]
pub struct DeadlineMonitor {
    deadline_ns: u64,
    period_ns: u64,
    stall_ns: u64,
    met: u64,
    misses: u64,
    streak: u64,
    max_streak: u64,
    by_cause: PerCause<u64>,
    unexplained_by_cause: PerCause<u64>,
    stall_kinds: PerPause<u64>,
    worst: [Option<MissEvent>; WORST_KEPT],
    log: std::collections::VecDeque<MissEvent>,
    networked: bool,
    miss_windows: WindowTracker,
    lost_windows: WindowTracker,
}

impl DeadlineMonitor {
    /// `deadline_ns` after the scheduled tick; `stall_ns` is the gap that
    /// counts as the host taking the CPU away.
    pub fn new(deadline_ns: u64, stall_ns: u64) -> DeadlineMonitor {
        DeadlineMonitor {
            deadline_ns,
            period_ns: deadline_ns,
            stall_ns,
            met: 0,
            misses: 0,
            streak: 0,
            max_streak: 0,
            by_cause: PerCause::default(),
            unexplained_by_cause: PerCause::default(),
            stall_kinds: PerPause::default(),
            worst: [None; WORST_KEPT],
            log: std::collections::VecDeque::new(),
            networked: false,
            miss_windows: WindowTracker::default(),
            lost_windows: WindowTracker::default(),
        }
    }

    /// Ticks come every `period_ns` (without this call: the deadline).
    pub fn with_period(mut self, period_ns: u64) -> DeadlineMonitor {
        self.period_ns = period_ns;
        self
    }

    /// The messages cross a network: late deliveries are
    /// [`MissCause::Network`] (see [`DeadlineMonitor::delivery_cause`]).
    pub fn over_network(mut self, networked: bool) -> DeadlineMonitor {
        self.networked = networked;
        self
    }

    /// What a late or lost delivery is blamed on: `local` (the receiver was
    /// busy or away, or a ring overflowed) on one host, the network across
    /// hosts.
    pub fn delivery_cause(&self, local: MissCause) -> MissCause {
        if self.networked {
            MissCause::Network
        } else {
            local
        }
    }

    /// Also keeps every miss, up to `capacity` of them between two drains
    /// (reserved now, never grown; the excess is only counted).
    pub fn with_miss_log(mut self, capacity: usize) -> DeadlineMonitor {
        self.log = std::collections::VecDeque::with_capacity(capacity);
        self
    }

    /// Takes at most `max` of the misses kept by
    /// [`DeadlineMonitor::with_miss_log`], oldest first; the reservation
    /// stays (no allocation).
    pub fn drain_miss_log(
        &mut self,
        max: usize,
    ) -> std::collections::vec_deque::Drain<'_, MissEvent> {
        let n = self.log.len().min(max);
        self.log.drain(..n)
    }

    /// A tick whose control reached the plant in time.
    pub fn on_time(&mut self) {
        self.met += 1;
        self.streak = 0;
    }

    /// A tick whose control missed; `control_received_ns` is when the late
    /// control reached the plant, if it did.
    pub fn missed(&mut self, t: &TickTimes, control_received_ns: Option<u64>) {
        let deadline = t.tick_ns + self.deadline_ns;
        let wake_late = t.wake_ns.saturating_sub(t.tick_ns);
        let state = t.state_received_ns.saturating_sub(t.state_published_ns);
        let compute = t.control_published_ns.saturating_sub(t.state_received_ns);
        let cause = if t.control_published_ns == 0 {
            MissCause::NoControl
        } else if t.control_published_ns <= deadline {
            self.delivery_cause(MissCause::ControlLate)
        } else {
            let woke = self.plant_cause(t.plant_step_ns, t.max_gap);
            [
                (woke, wake_late),
                (self.delivery_cause(MissCause::StateLate), state),
                (MissCause::ComputeOverrun, compute),
            ]
            .into_iter()
            .max_by_key(|&(_, ns)| ns)
            .expect("three candidates")
            .0
        };
        let late_ns = match control_received_ns {
            Some(r) => r.saturating_sub(deadline),
            None if t.control_published_ns == 0 => self.deadline_ns,
            None => t.control_published_ns.saturating_sub(deadline),
        };
        let explains = cause != MissCause::PlantStepOverrun
            && self.stall_explains(t.max_gap.ns, late_ns)
            && t.compute_cpu_ns < self.deadline_ns;
        let event = MissEvent {
            tick: t.tick,
            cause,
            stall: explains.then_some(t.max_gap.kind),
            late_ns,
            wake_late_ns: wake_late,
            state_ns: state,
            compute_ns: compute,
            max_gap_ns: t.max_gap.ns,
        };
        self.record(event);
    }

    /// `count` ticks the controller never saw, all missed for `cause`
    /// (a plant stall or the network's silence); a stall as `gap` tells.
    pub fn unseen(&mut self, first_tick: u64, count: u64, cause: MissCause, gap: Pause) {
        let explains =
            cause != MissCause::PlantStepOverrun && self.stall_explains(gap.ns, self.deadline_ns);
        for i in 0..count {
            self.record(MissEvent {
                tick: first_tick + i,
                cause,
                stall: explains.then_some(gap.kind),
                late_ns: self.deadline_ns,
                wake_late_ns: 0,
                state_ns: 0,
                compute_ns: 0,
                max_gap_ns: gap.ns,
            });
        }
    }

    /// `count` ticks whose states the controller never read (lost in the
    /// ring, or on the network), missed like [`DeadlineMonitor::unseen`]
    /// ones and counted in the lost states' profile too.
    pub fn states_lost(&mut self, first_tick: u64, count: u64, cause: MissCause, gap: Pause) {
        self.unseen(first_tick, count, cause, gap);
        for tick in first_tick..first_tick + count {
            self.lost_windows.event(tick);
        }
    }

    /// Why the plant woke late: its own step, when that step (less the
    /// pause seen in it, `gap`) took longer than a period by itself; else
    /// its wake-up.
    pub fn plant_cause(&self, plant_step_ns: u64, gap: Pause) -> MissCause {
        if plant_step_ns.saturating_sub(gap.ns) >= self.period_ns {
            MissCause::PlantStepOverrun
        } else {
            MissCause::PlantWokeLate
        }
    }

    /// A pause explains a miss when it is a stall (at least the threshold)
    /// and at least as long as the control was late: without it, the control
    /// would have been in time. A 60 µs pause inside a 3 ms compute does not
    /// excuse the other 2.9 ms; and no pause excuses a compute that needed
    /// more CPU than the whole deadline.
    fn stall_explains(&self, pause_ns: u64, late_ns: u64) -> bool {
        pause_ns >= self.stall_ns && pause_ns >= late_ns
    }

    /// A miss settled before, counted again (a report rebuilt from
    /// `misses.csv`).
    pub fn replay(&mut self, event: MissEvent) {
        self.record(event);
    }

    fn record(&mut self, event: MissEvent) {
        if self.log.len() < self.log.capacity() {
            self.log.push_back(event);
        }
        self.misses += 1;
        self.miss_windows.event(event.tick);
        self.streak += 1;
        self.max_streak = self.max_streak.max(self.streak);
        self.by_cause[event.cause] += 1;
        if let Some(kind) = event.stall {
            self.stall_kinds[kind] += 1;
        } else {
            self.unexplained_by_cause[event.cause] += 1;
        }
        let slot = self.worst.iter().position(Option::is_none).or_else(|| {
            let (i, least) = self
                .worst
                .iter()
                .enumerate()
                .min_by_key(|(_, e)| e.map_or(0, |e| e.late_ns))
                .expect("non-empty");
            (least.map_or(0, |e| e.late_ns) < event.late_ns).then_some(i)
        });
        if let Some(i) = slot {
            self.worst[i] = Some(event);
        }
    }

    /// Misses so far.
    pub fn misses(&self) -> u64 {
        self.misses
    }

    /// The report section, given the counts kept elsewhere.
    pub fn summary(&self, overruns: u64, late_discarded: u64) -> DeadlineSummary {
        let mut worst: Vec<MissEvent> = self.worst.iter().flatten().copied().collect();
        worst.sort_by_key(|e| std::cmp::Reverse(e.late_ns));
        DeadlineSummary {
            met: self.met,
            misses: self.misses,
            max_streak: self.max_streak,
            overruns,
            late_discarded,
            by_cause: self.by_cause,
            explained_by_stall: self.stall_kinds.values().sum(),
            stall_kinds: self.stall_kinds,
            unexplained: self.misses - self.stall_kinds.values().sum::<u64>(),
            unexplained_by_cause: self.unexplained_by_cause,
            worst,
            weakly_hard: WeaklyHard {
                misses: self.miss_windows.profile(),
                lost_states: Some(self.lost_windows.profile()),
            },
        }
    }
}

#[cfg(test)]
mod tests;
