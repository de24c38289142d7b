//! The sweep as one table: floor rows before each group of runs, then a row
//! per run with its ratios over that floor; as text and as CSV.

use std::fmt::Write as _;
use std::path::Path;

use super::floor_rows::FloorRow;
use super::sweep::{FloorGroup, PARTS, SweepRow};
use crate::run::{MissCause, Row};

/// The CSV header: one line per table row, floors included (`kind` tells them apart).
const CSV_HEADER: [&str; 27] = [
    "kind",
    "scenario",
    "plant",
    "rate_hz",
    "N",
    "n_s",
    "wait",
    "rt_p50",
    "rt_p99",
    "rt_p999",
    "rt_max",
    "compute_p50",
    "compute_p99",
    "compute_p999",
    "compute_max",
    "mem_read_p50",
    "forward_p50",
    "mem_write_p50",
    "nn_grad_p50",
    "plant_step_p50",
    "plant_step_p99",
    "misses",
    "unexplained",
    "host_stall",
    "steps_per_s",
    "overhead_p50",
    "overhead_p99",
];

/// Where a floor row stands: before its group's runs, or right after one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FloorWhen {
    Before,
    After,
}

fn floor_label(f: &FloorRow, when: FloorWhen) -> String {
    let after = if when == FloorWhen::After {
        " after"
    } else {
        ""
    };
    if f.period_ns == 0 {
        format!("floor {} {} B{after}", f.transport, f.payload_bytes)
    } else {
        format!(
            "floor {} paced {:.0} Hz{after}",
            f.transport,
            1e9 / f.period_ns as f64
        )
    }
}

fn floor_line(s: &mut String, f: &FloorRow, when: FloorWhen) {
    let r = &f.round_trip;
    let _ = writeln!(
        s,
        "{:<44} {:>8} {:>8} {:>8} {:>8} | {:^35} | {:^35} | {:^17} | {:^w$} | {:>8} | {:^13}",
        floor_label(f, when),
        r.p50,
        r.p99,
        r.p999,
        r.max,
        format!("{} round trips", f.iterations),
        "",
        "",
        "",
        "",
        "",
        w = causes_width()
    );
}

/// The column label of each miss cause.
fn short(cause: MissCause) -> &'static str {
    match cause {
        MissCause::PlantWokeLate => "wake",
        MissCause::StateLate => "state",
        MissCause::ComputeOverrun => "comp",
        MissCause::ControlLate => "ctrl",
        MissCause::NoControl => "none",
        MissCause::Network => "net",
    }
}

/// One 6-wide column per cause of [`MissCause::ALL`], from `cell`.
fn cause_columns(cell: impl Fn(MissCause) -> String) -> String {
    let cells: Vec<String> = MissCause::ALL
        .iter()
        .map(|&c| format!("{:>6}", cell(c)))
        .collect();
    cells.join(" ")
}

/// The width of the cause columns.
fn causes_width() -> usize {
    7 * MissCause::ALL.len() - 1
}

fn run_line(s: &mut String, r: &SweepRow) {
    let causes = cause_columns(|c| r.by_cause[c].to_string());
    let part = |p: Row| r.parts_p50.get(p.name()).copied().unwrap_or(0);
    let _ = writeln!(
        s,
        "{:<44} {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {} | {:>8.0} | {:>6.2} {:>6.2}{}",
        r.scenario,
        r.round_trip.p50,
        r.round_trip.p99,
        r.round_trip.p999,
        r.round_trip.max,
        r.compute.p50,
        r.compute.p99,
        r.compute.p999,
        r.compute.max,
        part(PARTS[0]),
        part(PARTS[1]),
        part(PARTS[2]),
        part(PARTS[3]),
        r.plant_step.p50,
        r.plant_step.p99,
        causes,
        r.steps_per_s,
        r.overhead_p50,
        r.overhead_p99,
        match (r.complete, r.overhead_p50 < FLOOR_RATIO_FLAG) {
            (false, _) => "  INCOMPLETE",
            (true, true) => "  BELOW THE FLOOR",
            (true, false) => "",
        }
    );
}

/// A run whose p50 transport legs are below this fraction of the floor's is
/// flagged: the floor should bound every run from below.
pub const FLOOR_RATIO_FLAG: f64 = 0.9;

/// The table as text: values in ns, misses by cause (one column per
/// [`MissCause`], labelled by [`short`]), and the overhead
/// `transport_legs / paced run-path floor` at p50 and p99 (the lower of the
/// floors before the group and right after the run, the latter on the line
/// below the run), flagged when the p50 falls below [`FLOOR_RATIO_FLAG`].
pub fn format_table(groups: &[FloorGroup]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<44} {:^35} | {:^35} | {:^35} | {:^17} | {:^w$} | {:>8} | {:^13}",
        "",
        "round trip (ns)",
        "compute (ns)",
        "MANN parts p50 (ns)",
        "plant step (ns)",
        "misses by cause",
        "",
        "legs/floor",
        w = causes_width()
    );
    let _ = writeln!(
        s,
        "{:<44} {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {} | {:>8} | {:>6} {:>6}",
        "scenario",
        "p50",
        "p99",
        "p99.9",
        "max",
        "p50",
        "p99",
        "p99.9",
        "max",
        "read",
        "forward",
        "write",
        "nn_grad",
        "p50",
        "p99",
        cause_columns(|c| short(c).to_string()),
        "steps/s",
        "p50",
        "p99"
    );
    for g in groups {
        for f in g.floor.rows() {
            floor_line(&mut s, f, FloorWhen::Before);
        }
        for r in &g.rows {
            run_line(&mut s, r);
            if let Some(f) = &r.floor_after {
                floor_line(&mut s, f, FloorWhen::After);
            }
        }
    }
    s
}

fn floor_record(f: &FloorRow, rate_hz: f64, when: FloorWhen) -> Vec<String> {
    let r = &f.round_trip;
    let after = if when == FloorWhen::After {
        "_after"
    } else {
        ""
    };
    let mut v = vec![
        if f.period_ns == 0 {
            format!("floor_{}{after}", f.transport)
        } else {
            format!("floor_{}_paced{after}", f.transport)
        },
        floor_label(f, when),
        String::new(),
        rate_hz.to_string(),
        String::new(),
        String::new(),
        String::new(),
        r.p50.to_string(),
        r.p99.to_string(),
        r.p999.to_string(),
        r.max.to_string(),
    ];
    v.resize(CSV_HEADER.len(), String::new());
    v
}

fn run_record(r: &SweepRow) -> Vec<String> {
    let mut v = vec![
        "harness".to_string(),
        r.scenario.clone(),
        r.plant.clone(),
        r.rate_hz.to_string(),
        r.n_hidden.to_string(),
        r.n_s.to_string(),
        r.wait.clone(),
    ];
    for q in [&r.round_trip, &r.compute] {
        v.extend([q.p50, q.p99, q.p999, q.max].map(|x| x.to_string()));
    }
    v.extend(PARTS.map(|p| r.parts_p50.get(p.name()).copied().unwrap_or(0).to_string()));
    v.extend([r.plant_step.p50, r.plant_step.p99].map(|x| x.to_string()));
    v.extend([r.misses, r.unexplained, r.host_stall].map(|x| x.to_string()));
    v.extend([r.steps_per_s, r.overhead_p50, r.overhead_p99].map(|x| x.to_string()));
    v
}

/// Writes the table to `path` as CSV.
pub fn write_csv(groups: &[FloorGroup], path: &Path) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(CSV_HEADER)?;
    for g in groups {
        for f in g.floor.rows() {
            w.write_record(floor_record(f, g.rate_hz, FloorWhen::Before))?;
        }
        for r in &g.rows {
            w.write_record(run_record(r))?;
            if let Some(f) = &r.floor_after {
                w.write_record(floor_record(f, g.rate_hz, FloorWhen::After))?;
            }
        }
    }
    w.flush()?;
    Ok(())
}
