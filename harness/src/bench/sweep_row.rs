//! One harness row of the bench: a run's latencies beside the floor its
//! ratios divide by ([`ChosenFloor`]) and what they must not be read without
//! ([`RowFlag`]).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::floor::choice::{ChosenFloor, RepeatedFloor, RowFlag};
use super::isolated::IsolatedStep;
use super::sweep::{PARTS, PlannedRun};
use crate::config::ClockMode;
use crate::run::{LatencySummary, PerCause, Row, RunReport, SPAN_PARTS};

/// One harness row of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The label, e.g. `mann N=4 n_s=1 @1k poll` (after the plant's name
    /// when it is not the built-in plant).
    pub scenario: String,
    /// The plant: `builtin`, or the external plant's config name.
    #[serde(default = "builtin_plant")]
    pub plant: String,
    /// `mann` or `nn`.
    pub controller: String,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Hidden neurons.
    #[serde(rename = "N")]
    pub n_hidden: usize,
    /// Memory locations.
    pub n_s: usize,
    /// `poll` or `event`.
    pub wait: String,
    /// The run directory.
    pub dir: PathBuf,
    /// Whether the run completed.
    pub complete: bool,
    /// Steps computed.
    pub steps: u64,
    /// Steps per second of loop time.
    pub steps_per_s: f64,
    /// Round trip, ns.
    pub round_trip: LatencySummary,
    /// Compute, ns.
    pub compute: LatencySummary,
    /// The plant's own step, ns (the built-in RK4, an FMU's, or what an
    /// external plant reports).
    #[serde(default = "no_plant_step")]
    pub plant_step: LatencySummary,
    /// Median of each MANN part and each part of `compute`, ns.
    pub parts_p50: BTreeMap<String, u64>,
    /// The same controller's whole step timed in process right after the
    /// run, median ns (0: not measured).
    #[serde(default)]
    pub isolated_step_ns: f64,
    /// `compute.p50 / isolated_step_ns`: the loop's receipt → publish span
    /// against the bare step it holds half of (0: not measured).
    #[serde(default)]
    pub compute_over_isolated: f64,
    /// Deadline misses in all.
    pub misses: u64,
    /// Misses by cause.
    pub by_cause: PerCause<u64>,
    /// Misses a stall explains.
    pub stall: u64,
    /// Misses nothing explains.
    pub unexplained: u64,
    /// Seconds between this run's start and its floor's measurement.
    pub floor_age_s: f64,
    /// The run's path floored again right after the run, in repeats.
    pub floor_after: RepeatedFloor,
    /// The floor the ratios divide by: the quietest repeat before or after.
    pub floor: ChosenFloor,
    /// `transport_legs.p50 / floor p50`: the run's two one-way legs (its
    /// round trip less its turnaround, tick by tick) over the same legs of
    /// its path with nothing computed, in the chosen floor.
    pub overhead_p50: f64,
    /// `transport_legs.p99 / floor p99`, over the same floor.
    pub overhead_p99: f64,
    /// What the row's figures must not be read without.
    pub flags: Vec<RowFlag>,
}

fn no_plant_step() -> LatencySummary {
    LatencySummary::EMPTY
}

fn builtin_plant() -> String {
    "builtin".into()
}

impl SweepRow {
    /// The row of `report`, with ratios over the quietest repeat of its
    /// path's floors `before` the run and `after` it.
    pub fn new(
        planned: &PlannedRun,
        dir: PathBuf,
        report: &RunReport,
        (before, after): (&RepeatedFloor, RepeatedFloor),
        floor_age_s: f64,
        isolated: Option<IsolatedStep>,
    ) -> SweepRow {
        let s = planned.scenario;
        // A run that left no controller result has no rows: it shows as empty.
        let row = |r: Row| report.latency_ns.map_or(LatencySummary::EMPTY, |l| l[r]);
        let (round_trip, compute) = (row(Row::RoundTrip), row(Row::Compute));
        let legs = row(Row::TransportLegs);
        let floor = ChosenFloor::choose(before, &after);
        // Tick by tick, not percentiles added: the p50 of a sum is not the
        // sum of the p50s.
        let ratio = |legs: u64, fl: u64| legs as f64 / fl.max(1) as f64;
        let overhead_p50 = ratio(legs.p50, floor.measured.round_trip.p50);
        let overhead_p99 = ratio(legs.p99, floor.measured.round_trip.p99);
        let d = report.deadline.as_ref();
        SweepRow {
            scenario: planned.label(),
            plant: planned.plant.clone(),
            plant_step: row(Row::PlantStep),
            controller: s.kind.to_string(),
            rate_hz: s.rate_hz,
            n_hidden: s.size.n_hidden,
            n_s: s.size.n_s,
            wait: s.wait.to_string(),
            dir,
            complete: report.complete,
            steps: report.steps,
            steps_per_s: report.steps_per_s,
            parts_p50: PARTS
                .iter()
                .chain(SPAN_PARTS.iter())
                .map(|&p| (p.name().to_string(), row(p).p50))
                .collect(),
            isolated_step_ns: isolated.map_or(0.0, |i| i.median_ns),
            compute_over_isolated: isolated
                .map_or(0.0, |i| compute.p50 as f64 / i.median_ns.max(1.0)),
            misses: d.map_or(0, |d| d.misses),
            by_cause: d.map(|d| d.by_cause).unwrap_or_default(),
            stall: d.map_or(0, |d| d.explained_by_stall),
            unexplained: d.map_or(0, |d| d.unexplained),
            floor_age_s,
            // A lockstep row's legs run back to back, not on the paced
            // path its floors measure: neither its ratios nor those floors
            // flag it.
            flags: match s.clock {
                ClockMode::Realtime => {
                    RowFlag::of(report.complete, &floor, [overhead_p50, overhead_p99])
                }
                ClockMode::Lockstep => (!report.complete)
                    .then_some(RowFlag::Incomplete)
                    .into_iter()
                    .collect(),
            },
            overhead_p50,
            overhead_p99,
            floor,
            floor_after: after,
            round_trip,
            compute,
        }
    }
}
