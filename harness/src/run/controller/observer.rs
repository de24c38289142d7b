//! What the controller loop keeps of each step: the latency rows and the
//! online metrics (the trajectory row goes to the recording stream), behind a small observer trait (in
//! the spirit of copper-rs's monitors) so that another recorder can watch the
//! same steps. Nothing here allocates per step.

use std::fmt::Write as _;
use std::io::Write as _;

use super::accounting::RoundTrip;
use super::latency_batch::BatchedLatency;
use super::receiver::Received;
use super::stepper::StepTimes;
use crate::record::MetricsAccumulator;
use crate::run::latency::{LatencySet, Row};

/// One completed step as the loop saw it.
pub struct StepRecord<'a> {
    /// The state it answered.
    pub received: &'a Received,
    /// Its timings.
    pub times: &'a StepTimes,
    /// The reference state at the start of the tick.
    pub x_ref: &'a [f64],
    /// The adaptive term computed for it.
    pub u_ad: &'a [f64],
    /// What the controller's clock is ahead of the plant's, ns: `Some(0)` on
    /// one host (one clock), the running estimate across hosts (`None`
    /// until the first is made: the one-way row is not recorded then).
    pub clock_offset_ns: Option<f64>,
}

/// Watches every step of the controller loop.
pub trait StepObserver {
    /// A step was completed and its control published.
    fn on_step(&mut self, step: &StepRecord<'_>);
    /// The previous tick's round trip became known.
    fn on_round_trip(&mut self, round_trip: RoundTrip);
}

/// The recorder every run has: histograms and metrics.
pub struct Recorder {
    /// One histogram per docs/timing.md row, fed in batches.
    pub latency: BatchedLatency,
    /// The docs/model.md §3 metrics.
    pub metrics: MetricsAccumulator,
    /// Whether the last step left the metrics' bounds (diverged).
    pub diverged: bool,
}

impl StepObserver for Recorder {
    fn on_step(&mut self, step: &StepRecord<'_>) {
        let (hdr, msg) = (&step.received.hdr, &step.received.msg);
        let n = step.x_ref.len();
        self.latency.record(
            Row::WakeJitter,
            msg.wake_ns.saturating_sub(hdr.tick_time_ns),
        );
        if let Some(offset) = step.clock_offset_ns {
            let raw = step.received.received_ns as f64 - hdr.publish_ns as f64;
            self.latency
                .record(Row::StateOneWay, (raw - offset).max(0.0) as u64);
        }
        for (row, ns) in step.times.rows() {
            self.latency.record(row, ns);
        }
        if step.received.warm_step_ns > 0 {
            self.latency
                .record(Row::WarmStep, step.received.warm_step_ns);
        }
        // The plant's own step of the previous tick, as it measured it (an
        // external plant's only `plant_step`; the built-in plant's own
        // histogram replaces it in the report).
        if msg.prev_step_ns > 0 {
            self.latency
                .record(Row::PlantStep, u64::from(msg.prev_step_ns));
        }
        self.diverged =
            !self
                .metrics
                .observe(msg.t, &msg.x[..n], step.x_ref, step.received.s, step.u_ad);
    }

    fn on_round_trip(&mut self, round_trip: RoundTrip) {
        self.latency.record(Row::RoundTrip, round_trip.total_ns);
        self.latency.record(Row::TransportLegs, round_trip.legs_ns);
    }
}

/// A live progress line on stderr, rewritten about once a second of ticks.
pub struct Progress {
    line: String,
    total: u64,
    every: u64,
    next: u64,
}

impl Progress {
    /// A line for a run of `total` steps, rewritten every `every` steps.
    pub fn new(total: u64, every: u64) -> Progress {
        Progress {
            line: String::with_capacity(256),
            total,
            every: every.max(1),
            next: 0,
        }
    }

    /// Rewrites the line when `steps` reached the next mark.
    pub fn update(&mut self, steps: u64, elapsed_ns: u64, misses: u64, latency: &LatencySet) {
        if steps < self.next {
            return;
        }
        self.next = steps + self.every;
        self.line.clear();
        let _ = write!(
            self.line,
            "\r  {steps} / {} steps  {:.0} steps/s  misses {misses}  compute p99 {} ns  round trip p99 {} ns   ",
            self.total,
            steps as f64 / (elapsed_ns.max(1) as f64 / 1e9),
            latency.get(Row::Compute).value_at_quantile(0.99),
            latency.get(Row::RoundTrip).value_at_quantile(0.99),
        );
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(self.line.as_bytes());
        let _ = err.flush();
    }
}
