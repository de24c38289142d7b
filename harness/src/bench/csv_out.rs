//! `bench.csv`: the table as one typed record per line, floors included
//! (`kind` tells them apart); a field a line does not have is empty.

use std::path::Path;

use serde::Serialize;

use super::floor::choice::{FloorSpread, FloorWhen, RepeatedFloor};
use super::floor::rows::FloorRow;
use super::sweep::{FloorGroup, PARTS};
use super::sweep_row::SweepRow;
use super::table::floor_label;
use crate::run::{LatencySummary, Row};

/// One line of `bench.csv`.
#[derive(Debug, Default, Serialize)]
struct Record {
    /// `harness`, or `floor_<path>` (`_paced` for a run-path floor, `_after` right after a run).
    kind: String,
    /// The run's label, or the floor's.
    scenario: String,
    /// The run's plant.
    plant: Option<String>,
    /// The group's rate, Hz.
    rate_hz: f64,
    /// Hidden neurons.
    #[serde(rename = "N")]
    n_hidden: Option<usize>,
    /// Memory locations.
    n_s: Option<usize>,
    /// `poll` or `event`.
    wait: Option<String>,
    /// Round trip (a floor's: its quietest repeat's), ns.
    rt_p50: u64,
    rt_p99: u64,
    rt_p999: u64,
    rt_max: u64,
    /// Compute, ns.
    compute_p50: Option<u64>,
    compute_p99: Option<u64>,
    compute_p999: Option<u64>,
    compute_max: Option<u64>,
    /// Medians of the MANN parts, ns.
    mem_read_p50: Option<u64>,
    forward_p50: Option<u64>,
    mem_write_p50: Option<u64>,
    nn_grad_p50: Option<u64>,
    /// Medians of `compute`'s other parts, ns.
    receipt_checks_p50: Option<u64>,
    hedge_observe_p50: Option<u64>,
    publish_p50: Option<u64>,
    /// The same controller's step timed in process, median ns, and
    /// `compute_p50` over it.
    isolated_step_ns: Option<f64>,
    compute_over_isolated: Option<f64>,
    /// The plant's step, ns.
    plant_step_p50: Option<u64>,
    plant_step_p99: Option<u64>,
    /// Misses in all, unexplained, explained by a stall.
    misses: Option<u64>,
    unexplained: Option<u64>,
    stall: Option<u64>,
    /// Steps per second of loop time.
    steps_per_s: Option<f64>,
    /// The ratios over the chosen floor.
    overhead_p50: Option<f64>,
    overhead_p99: Option<f64>,
    /// A run's chosen floor: before or after it; a floor line: its own place.
    floor_when: Option<FloorWhen>,
    /// The chosen (a floor line: its quietest) repeat, from 0.
    floor_repeat: Option<usize>,
    /// The repeats it was chosen from.
    floor_repeats: Option<usize>,
    /// A floor line's round trips back after the next tick was due (left out of `rt_*`).
    floor_late: Option<u64>,
    /// The spread of p50 and p99 over those repeats, ns.
    floor_p50_min: Option<u64>,
    floor_p50_max: Option<u64>,
    floor_p99_min: Option<u64>,
    floor_p99_max: Option<u64>,
    /// A run's flags, `;`-separated.
    flags: Option<String>,
}

impl Record {
    fn with_round_trip(mut self, r: &LatencySummary) -> Record {
        (self.rt_p50, self.rt_p99, self.rt_p999, self.rt_max) = (r.p50, r.p99, r.p999, r.max);
        self
    }

    fn with_spread(mut self, s: FloorSpread) -> Record {
        self.floor_p50_min = Some(s.p50_min);
        self.floor_p50_max = Some(s.p50_max);
        self.floor_p99_min = Some(s.p99_min);
        self.floor_p99_max = Some(s.p99_max);
        self
    }
}

/// A floor measured once, back to back.
fn single_floor(f: &FloorRow, rate_hz: f64) -> Record {
    Record {
        kind: format!("floor_{}", f.transport),
        scenario: floor_label(f, FloorWhen::Before),
        rate_hz,
        floor_when: Some(FloorWhen::Before),
        ..Record::default()
    }
    .with_round_trip(&f.round_trip)
}

/// A run-path floor in repeats: its quietest repeat and their spread.
fn repeated_floor(f: &RepeatedFloor, rate_hz: f64, when: FloorWhen) -> Record {
    let (i, quietest) = f.quietest();
    let after = if when == FloorWhen::After {
        "_after"
    } else {
        ""
    };
    Record {
        kind: format!("floor_{}_paced{after}", quietest.transport),
        scenario: floor_label(quietest, when),
        rate_hz,
        floor_when: Some(when),
        floor_repeat: Some(i),
        floor_repeats: Some(f.repeats.len()),
        floor_late: Some(quietest.late),
        ..Record::default()
    }
    .with_round_trip(&quietest.round_trip)
    .with_spread(f.spread())
}

fn run_record(r: &SweepRow) -> Record {
    let part = |i: usize| r.parts_p50.get(PARTS[i].name()).copied();
    let named = |row: Row| r.parts_p50.get(row.name()).copied();
    let measured = r.isolated_step_ns > 0.0;
    let flags: Vec<String> = r.flags.iter().map(ToString::to_string).collect();
    Record {
        kind: "harness".into(),
        scenario: r.scenario.clone(),
        plant: Some(r.plant.clone()),
        rate_hz: r.rate_hz,
        n_hidden: Some(r.n_hidden),
        n_s: Some(r.n_s),
        wait: Some(r.wait.clone()),
        compute_p50: Some(r.compute.p50),
        compute_p99: Some(r.compute.p99),
        compute_p999: Some(r.compute.p999),
        compute_max: Some(r.compute.max),
        mem_read_p50: part(0),
        forward_p50: part(1),
        mem_write_p50: part(2),
        nn_grad_p50: part(3),
        receipt_checks_p50: named(Row::ReceiptChecks),
        hedge_observe_p50: named(Row::HedgeObserve),
        publish_p50: named(Row::Publish),
        isolated_step_ns: measured.then_some(r.isolated_step_ns),
        compute_over_isolated: measured.then_some(r.compute_over_isolated),
        plant_step_p50: Some(r.plant_step.p50),
        plant_step_p99: Some(r.plant_step.p99),
        misses: Some(r.misses),
        unexplained: Some(r.unexplained),
        stall: Some(r.stall),
        steps_per_s: Some(r.steps_per_s),
        overhead_p50: Some(r.overhead_p50),
        overhead_p99: Some(r.overhead_p99),
        floor_when: Some(r.floor.when),
        floor_repeat: Some(r.floor.repeat),
        floor_repeats: Some(r.floor.repeats),
        flags: Some(flags.join(";")),
        ..Record::default()
    }
    .with_round_trip(&r.round_trip)
    .with_spread(r.floor.spread)
}

/// Writes the table to `path` as CSV.
pub fn write_csv(groups: &[FloorGroup], path: &Path) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_path(path)?;
    for g in groups {
        for f in g.floor.back_to_back() {
            w.serialize(single_floor(f, g.rate_hz))?;
        }
        for f in g.floor.paths() {
            w.serialize(repeated_floor(f, g.rate_hz, FloorWhen::Before))?;
        }
        for r in &g.rows {
            w.serialize(run_record(r))?;
            w.serialize(repeated_floor(&r.floor_after, g.rate_hz, FloorWhen::After))?;
        }
    }
    w.flush()?;
    Ok(())
}
