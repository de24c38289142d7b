//! Tick accounting on the controller's side: every tick ends met or missed,
//! including those the controller never saw, from what each state message
//! reports about the previous tick.

use super::clock_offset::{Exchange, OffsetEstimator};
use super::monitor::{DeadlineMonitor, DeadlineSummary, MissCause, TickTimes};
use super::receiver::Received;
use crate::transport::SeqClass;
use crate::transport::wire::PREV_MISSED;
use mannhil_sdk::usage::Pause;

/// A tick's round trip as the plant's next state tells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RoundTrip {
    /// Plant publishes `x_k` → the plant has received `u_k` (plant clock).
    pub total_ns: u64,
    /// The same less the controller's turnaround (controller clock): both
    /// one-way legs, which no clock offset touches.
    pub legs_ns: u64,
}

/// The deadline accounting of one run.
pub struct TickAccounts {
    monitor: DeadlineMonitor,
    pending: Option<TickTimes>,
    plant_misses: u64,
    late_discarded: u64,
    networked: bool,
    /// The controller's clock against the plant's, from every complete exchange.
    pub offset: OffsetEstimator,
}

impl TickAccounts {
    /// Accounts against `monitor`'s deadline.
    pub fn new(monitor: DeadlineMonitor) -> TickAccounts {
        TickAccounts {
            monitor,
            pending: None,
            plant_misses: 0,
            late_discarded: 0,
            networked: false,
            offset: OffsetEstimator::new(0),
        }
    }

    /// The messages cross a network (two clocks; late and lost deliveries
    /// are [`MissCause::Network`]).
    pub fn over_network(mut self, networked: bool) -> TickAccounts {
        self.networked = networked;
        self.monitor = self.monitor.over_network(networked);
        self
    }

    /// With the clock-offset windows of a run of `steps` reserved.
    pub fn with_steps(mut self, steps: u64) -> TickAccounts {
        self.offset = OffsetEstimator::new(steps);
        self
    }

    /// At most `max` of the misses settled and not yet taken, in settling
    /// order (as far as the log reserved).
    pub fn drain_miss_log(
        &mut self,
        max: usize,
    ) -> std::collections::vec_deque::Drain<'_, super::monitor::MissEvent> {
        self.monitor.drain_miss_log(max)
    }

    /// Misses so far.
    pub fn misses(&self) -> u64 {
        self.monitor.misses()
    }

    /// The tick handled last, waiting for the plant's verdict.
    pub fn hold(&mut self, tick: TickTimes) {
        self.pending = Some(tick);
    }

    /// `tick` with the controller's two timestamps moved onto the plant's
    /// clock by the offset estimate (the latest window, else the best
    /// exchange so far; none yet: taken as 0), so that a tick is judged on one
    /// clock; unchanged on one host.
    fn on_plant_clock(&self, mut tick: TickTimes) -> TickTimes {
        if !self.networked {
            return tick;
        }
        let offset = self.offset.provisional_ns().unwrap_or(0.0).round() as i64;
        let shift = |ns: u64| (ns as i64).saturating_sub(offset).max(0) as u64;
        tick.state_received_ns = shift(tick.state_received_ns);
        if tick.control_published_ns != 0 {
            tick.control_published_ns = shift(tick.control_published_ns);
        }
        tick
    }

    /// The report section.
    pub fn summary(&self, overruns: u64) -> DeadlineSummary {
        self.monitor.summary(overruns, self.late_discarded)
    }

    /// Settles the previous tick with what the plant reports in `r` (its
    /// cumulative miss count and the outcome of tick `r.hdr.tick − 1`), and
    /// counts the misses of ticks the controller never saw. `own_gap` is the
    /// longest time the controller itself did not run since: its wait's pause
    /// or its previous step's wall time off the CPU. Returns the previous
    /// tick's round trip when it is known.
    pub fn settle(&mut self, r: &Received, own_gap: Pause) -> Option<RoundTrip> {
        let msg = &r.msg;
        self.late_discarded = msg.late_discarded;
        let mut delta = msg.misses.saturating_sub(self.plant_misses);
        self.plant_misses = msg.misses;
        let mut first_unseen = 0;
        let mut round_trip = None;
        if let Some(mut prev) = self.pending.take() {
            prev.max_gap = prev.max_gap.longer(msg.wait_gap());
            let between = r.hdr.tick.saturating_sub(prev.tick + 1);
            let prev_missed = if between == 0 {
                msg.prev_status == PREV_MISSED
            } else {
                delta > between
            };
            if prev_missed {
                let judged = self.on_plant_clock(prev);
                self.monitor.missed(&judged, None);
                delta -= 1;
            } else {
                self.monitor.on_time();
                if between == 0 {
                    let exchange = Exchange {
                        t0: prev.state_published_ns,
                        t1: prev.state_received_ns,
                        t2: prev.control_published_ns,
                        t3: msg.prev_control_receive_ns,
                    };
                    // The legs are the exchange's own NTP delay.
                    round_trip = Some(RoundTrip {
                        total_ns: exchange.t3.saturating_sub(exchange.t0),
                        legs_ns: exchange.delay_ns().max(0.0) as u64,
                    });
                    self.offset.add(exchange);
                }
            }
            first_unseen = prev.tick + 1;
        }
        self.unseen(r, delta, first_unseen, own_gap);
        round_trip
    }

    /// The ticks due during `silent_ns` of silence after the last state
    /// seen, up to the run's `steps`, missed on the network (see
    /// [`MissCause::Network`]); the pending tick stays unsettled, since its
    /// fate never came back.
    pub fn silent(&mut self, silent_ns: u64, period_ns: u64, steps: u64) {
        let first = self.pending.map_or(0, |p| p.tick + 1);
        let due = (silent_ns / period_ns.max(1)).min(steps.saturating_sub(first));
        self.monitor
            .unseen(first, due, MissCause::Network, Pause::default());
    }

    /// The unseen ticks are states lost in the ring (the seq jumped) and
    /// ticks the plant skipped (the tick jumped further). Lost states: the
    /// controller was away, its pauses tell. Skipped ticks:
    /// the plant woke at least a deadline late; its own pauses tell whether
    /// it was kept from its CPU, and its step whether it was busy with it.
    fn unseen(&mut self, r: &Received, delta: u64, first_unseen: u64, own_gap: Pause) {
        let lost = match r.class {
            SeqClass::Lost(k) => k.min(delta),
            _ => 0,
        };
        let skipped = delta - lost;
        let plant_gap = r.msg.wait_gap().longer(r.msg.wake_gap());
        if lost > 0 {
            // A state is lost when the controller did not read it in time (or,
            // across hosts, the network dropped it); a pause of the plant only
            // ever means fewer states, never lost ones.
            let cause = self.monitor.delivery_cause(MissCause::NoControl);
            self.monitor.states_lost(first_unseen, lost, cause, own_gap);
        }
        if skipped > 0 {
            let step = u64::from(r.msg.prev_step_ns);
            let cause = self.monitor.plant_cause(step, plant_gap);
            self.monitor
                .unseen(first_unseen + lost, skipped, cause, plant_gap);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transport::wire::{PREV_ON_TIME, StateMsg};
    use crate::transport::{SeqTracker, StepHeader};

    const MS: u64 = 1_000_000;

    fn seen(a: &mut TickAccounts, tick: u64, gap: u64) {
        a.hold(TickTimes {
            tick,
            tick_ns: tick * MS,
            wake_ns: tick * MS + 1_000,
            state_published_ns: tick * MS + 2_000,
            state_received_ns: tick * MS + 3_000,
            control_published_ns: tick * MS + 4_000,
            compute_cpu_ns: 1_000,
            max_gap: Pause::untold(gap),
            plant_step_ns: 0,
        });
    }

    /// Feeds the state message of (`tick`, `seq`) as the loop does.
    fn settle(
        a: &mut TickAccounts,
        seq_tracker: &mut SeqTracker,
        (tick, seq): (u64, u64),
        (misses, prev_status, plant_gap): (u64, u32, u64),
        own_gap: u64,
    ) -> Option<RoundTrip> {
        let own_gap = Pause::untold(own_gap);
        let r = Received {
            hdr: StepHeader {
                tick,
                seq,
                tick_time_ns: tick * MS,
                ..StepHeader::default()
            },
            msg: StateMsg {
                misses,
                prev_status,
                prev_control_receive_ns: (tick - 1) * MS + 5_000,
                max_gap_ns: plant_gap,
                ..StateMsg::default()
            },
            received_ns: tick * MS + 3_000,
            wait_gap: Default::default(),
            class: seq_tracker.observe(seq),
            s: 0.0,
            states_lost: 0,
            n_extra: 0,
            warm_step_ns: 0,
        };
        a.settle(&r, own_gap)
    }

    #[test]
    fn every_tick_is_met_or_missed_and_unseen_ticks_are_split_by_why() {
        let mut a = TickAccounts::new(DeadlineMonitor::new(MS, 50_000));
        let mut seq = SeqTracker::new();
        seq.observe(0);
        seen(&mut a, 0, 0);
        let rt = settle(&mut a, &mut seq, (1, 1), (0, PREV_ON_TIME, 0), 0);
        assert_eq!(
            rt,
            Some(RoundTrip {
                total_ns: 3_000,
                legs_ns: 2_000
            }),
            "tick 0's control arrived 3 µs after its state was published, 2 µs of it in transit \
             (the controller took 1 µs from receiving the state to publishing the control)"
        );
        seen(&mut a, 1, 0);
        // Tick 1 missed; tick 2 next.
        settle(&mut a, &mut seq, (2, 2), (1, PREV_MISSED, 0), 0);
        seen(&mut a, 2, 0);
        // States of ticks 3..=5 lost in the ring while the controller was off its CPU 5 ms.
        settle(&mut a, &mut seq, (6, 6), (5, PREV_MISSED, 0), 5 * MS);
        seen(&mut a, 6, 0);
        // The plant skipped ticks 7 and 8 after a 3 ms pause of its own.
        settle(&mut a, &mut seq, (9, 7), (7, PREV_MISSED, 3 * MS), 0);
        seen(&mut a, 9, 0);
        // The plant skipped tick 10 with no pause: it was busy, not stalled.
        settle(&mut a, &mut seq, (11, 8), (8, PREV_MISSED, 0), 0);
        let s = a.summary(0);
        assert_eq!(s.met, 3, "ticks 0, 6 and 9 met their deadlines: {s:?}");
        assert_eq!(s.misses, 8, "ticks 1–5, 7, 8 and 10: {s:?}");
        assert_eq!(s.by_cause[MissCause::NoControl], 3, "the three lost states");
        assert_eq!(
            s.by_cause[MissCause::PlantWokeLate],
            3,
            "the three skipped ticks"
        );
        assert_eq!(
            s.unexplained, 3,
            "ticks 1 and 2 missed and tick 10 skipped with no pause in sight: {s:?}"
        );
    }

    #[test]
    fn a_silent_plant_across_a_network_misses_every_tick_due_until_the_run_gave_up() {
        let mut a = TickAccounts::new(DeadlineMonitor::new(MS, 50_000)).over_network(true);
        seen(&mut a, 7, 0);
        // 1.2 s of silence at 1 kHz after tick 7, in a run of 100 ticks.
        a.silent(1_200 * MS, MS, 100);
        let s = a.summary(0);
        assert_eq!(s.misses, 92, "ticks 8..=99, the rest of the run: {s:?}");
        assert_eq!(s.by_cause[MissCause::Network], 92);
        assert_eq!(s.explained_by_stall, 0, "silence is no stall: {s:?}");
        let mut b = TickAccounts::new(DeadlineMonitor::new(MS, 50_000)).over_network(true);
        seen(&mut b, 7, 0);
        b.silent(2_500_000, MS, 10_000);
        assert_eq!(
            b.summary(0).misses,
            2,
            "2.5 periods of silence: ticks 8 and 9"
        );
    }
}
