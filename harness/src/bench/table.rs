//! The sweep as one text table: floor rows before each group of runs, then
//! a row per run with its ratios over its chosen floor, its run-path floor
//! after it, and a footnote under the table for every flag shown.

use std::fmt::Write as _;

use strum::VariantArray;

use super::floor::choice::{FloorWhen, RepeatedFloor, RowFlag};
use super::floor::rows::FloorRow;
use super::sweep::{FloorGroup, PARTS};
use super::sweep_row::SweepRow;
use crate::run::{MissCause, Row};

/// A floor row's label: its path, payload or rate, and `after` for the floor after a run.
pub(super) fn floor_label(f: &FloorRow, when: FloorWhen) -> String {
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

/// A floor line: `f`'s percentiles, what it was measured over, and `note`.
fn floor_line(s: &mut String, f: &FloorRow, when: FloorWhen, over: String, note: String) {
    let r = &f.round_trip;
    let _ = writeln!(
        s,
        "{:<44} {:>8} {:>8} {:>8} {:>8} | {:^42} | {:^35} | {:^17} | {:^w$} | {:>8} | {:^13}",
        floor_label(f, when),
        r.p50,
        r.p99,
        r.p999,
        r.max,
        over,
        note,
        "",
        "",
        "",
        "",
        w = causes_width()
    );
}

/// A repeated floor's line: its quietest repeat, and the spread of all.
fn repeated_floor_line(s: &mut String, f: &RepeatedFloor, when: FloorWhen) {
    let (i, quietest) = f.quietest();
    let spread = f.spread();
    let over = format!(
        "quietest of {}×{}: #{i}, {} late",
        f.repeats.len(),
        quietest.iterations,
        quietest.late
    );
    let note = format!(
        "p50 {}–{} p99 {}–{}",
        spread.p50_min, spread.p50_max, spread.p99_min, spread.p99_max
    );
    floor_line(s, quietest, when, over, note);
}

/// The column label of each miss cause.
fn short(cause: MissCause) -> &'static str {
    match cause {
        MissCause::PlantWokeLate => "wake",
        MissCause::PlantStepOverrun => "pstep",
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
        "{:<44} {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} {:>6.2} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {} | {:>8.0} | {:>6.2} {:>6.2}{}",
        r.scenario,
        r.round_trip.p50,
        r.round_trip.p99,
        r.round_trip.p999,
        r.round_trip.max,
        r.compute.p50,
        r.compute.p99,
        r.compute.p999,
        r.compute.max,
        r.compute_over_isolated,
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
        row_note(r)
    );
}

/// What follows a run's ratios: the floor they divide by, then its flags' markers.
fn row_note(r: &SweepRow) -> String {
    let mut note = format!("  ÷ {} #{}", r.floor.when, r.floor.repeat);
    for flag in &r.flags {
        note.push_str("  ");
        note.push_str(flag.marker());
    }
    note
}

/// The footnotes of every flag the rows show, once each, in flag order.
fn footnotes(s: &mut String, groups: &[FloorGroup]) {
    let shown = |flag: &RowFlag| {
        groups
            .iter()
            .flat_map(|g| &g.rows)
            .any(|r| r.flags.contains(flag))
    };
    for flag in RowFlag::VARIANTS.iter().filter(|f| shown(f)) {
        if let Some(note) = flag.footnote() {
            let _ = writeln!(s, "{note}");
        }
    }
}

/// The table as text: values in ns, misses by cause (one column per
/// [`MissCause`], labelled by [`short`]), and the overhead
/// `transport_legs / paced run-path floor` at p50 and p99 over the row's
/// chosen floor (`÷ before #1`: the quietest repeat, of those before the
/// group and right after the run, the latter on the line below the run),
/// then a footnote for every flag shown.
pub fn format_table(groups: &[FloorGroup]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<44} {:^35} | {:^42} | {:^35} | {:^17} | {:^w$} | {:>8} | {:^13}",
        "",
        "round trip (ns)",
        "compute (ns; ÷ isolated step)",
        "MANN parts p50 (ns)",
        "plant step (ns)",
        "misses by cause",
        "",
        "legs/floor",
        w = causes_width()
    );
    let _ = writeln!(
        s,
        "{:<44} {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} {:>6} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {} | {:>8} | {:>6} {:>6}",
        "scenario",
        "p50",
        "p99",
        "p99.9",
        "max",
        "p50",
        "p99",
        "p99.9",
        "max",
        "÷iso",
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
        for f in g.floor.back_to_back() {
            let over = format!("{} round trips", f.iterations);
            floor_line(&mut s, f, FloorWhen::Before, over, String::new());
        }
        for f in g.floor.paths() {
            repeated_floor_line(&mut s, f, FloorWhen::Before);
        }
        for r in &g.rows {
            run_line(&mut s, r);
            repeated_floor_line(&mut s, &r.floor_after, FloorWhen::After);
        }
    }
    footnotes(&mut s, groups);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::floor::choice::ChosenFloor;
    use crate::bench::floor::rows::FloorPair;
    use crate::run::LatencySummary;

    fn floor(transport: &str, period_ns: u64, (p50, p99): (u64, u64)) -> FloorRow {
        FloorRow {
            transport: transport.into(),
            payload_bytes: 432,
            period_ns,
            iterations: 1000,
            round_trip: LatencySummary {
                p50,
                p99,
                ..LatencySummary::EMPTY
            },
            late: 2,
        }
    }

    fn repeated(p: &[(u64, u64)]) -> RepeatedFloor {
        let repeats = p.iter().map(|&q| floor("run_path", 1_000_000, q)).collect();
        RepeatedFloor { repeats }
    }

    /// A row whose legs are `legs` (p50, p99) over the floors `before` and `after`.
    fn row(before: &RepeatedFloor, after: RepeatedFloor, legs: (u64, u64)) -> SweepRow {
        let floor = ChosenFloor::choose(before, &after);
        let r = &floor.measured.round_trip;
        let ratios = [legs.0 as f64 / r.p50 as f64, legs.1 as f64 / r.p99 as f64];
        SweepRow {
            scenario: "mann N=4 n_s=1 @1k poll".into(),
            plant: "builtin".into(),
            controller: "mann".into(),
            rate_hz: 1000.0,
            n_hidden: 4,
            n_s: 1,
            wait: "poll".into(),
            dir: "1k_mann_N4_ns1_poll".into(),
            complete: true,
            steps: 10_000,
            steps_per_s: 1000.0,
            round_trip: LatencySummary::EMPTY,
            compute: LatencySummary::EMPTY,
            plant_step: LatencySummary::EMPTY,
            parts_p50: Default::default(),
            isolated_step_ns: 0.0,
            compute_over_isolated: 0.0,
            misses: 0,
            by_cause: Default::default(),
            stall: 0,
            unexplained: 0,
            floor_age_s: 0.0,
            floor_after: after,
            flags: RowFlag::of(true, &floor, ratios),
            floor,
            overhead_p50: ratios[0],
            overhead_p99: ratios[1],
        }
    }

    #[test]
    fn the_table_names_each_row_s_floor_marks_its_flags_and_explains_them_once() {
        let before = repeated(&[(2500, 8_000_000), (2400, 6000)]);
        let quiet = row(
            &before,
            repeated(&[(2300, 5000), (2200, 5600)]),
            (2640, 6000),
        );
        let bad = row(&before, repeated(&[(2000, 9000)]), (1000, 600_000));
        let pair = FloorPair {
            measured_at_s: 0.0,
            iceoryx2: floor("iceoryx2", 0, (1300, 1700)),
            udp: floor("udp", 0, (7000, 11_000)),
            paced: before,
            spin_ns: 1_000_000,
            zenoh: None,
            zenoh_peer: None,
        };
        let group = FloorGroup {
            rate_hz: 1000.0,
            floor: pair,
            rows: vec![quiet, bad.clone(), bad],
        };
        let table = format_table(&[group]);
        let line = |label: &str| table.lines().find(|l| l.starts_with(label)).unwrap();
        let quiet_line = table.lines().nth(5).unwrap();
        assert!(quiet_line.contains("÷ after #0"), "{table}");
        assert!(!quiet_line.contains('*'), "1.20 and 1.20: no flag\n{table}");
        assert!(line("floor run_path paced 1000 Hz ").contains("p50 2400–2500 p99 6000–8000000"));
        assert!(table.contains("quietest of 2×1000: #1, 2 late"), "{table}");
        let bad_line = table.lines().nth(7).unwrap();
        for marker in ["÷ before #1", "BELOW FLOOR*", "OVER 10x FLOOR*"] {
            assert!(bad_line.contains(marker), "{marker}: {bad_line}");
        }
        let notes: Vec<&str> = table.lines().filter(|l| l.contains("*: a ratio")).collect();
        assert_eq!(notes.len(), 2, "one footnote per flag shown\n{table}");
        assert!(!table.contains("STALLED FLOOR*"), "{table}");
    }
}
