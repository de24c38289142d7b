//! The run page's "Timing's cost" section: the run replayed in the page's
//! own process as it ran and with every control on time (`mannhil replay`,
//! docs/replay.md). It shows whether the replay came back byte for byte,
//! the cost per change window, and where the two trajectories part.

use std::path::Path;

use super::data::RunDir;
use super::page::{figure, note, table};
use super::svg::{Axis, Chart, PALETTE, Scale, Series, envelope, number};
use crate::record::{TickRow, TrajectoryWriter};
use crate::replay::{
    Counterfactual, RecordedRun, ReplayReport, TimelineCost, first_difference_in, replay_run,
};
use crate::scenario::nominal_model;

const BUCKETS: usize = 900;

/// One replay's rows: `(t, α)` per stepped tick, in degrees.
type Alpha = Vec<(f64, f64)>;

/// Replays `run` along `which`: its cost, its α(t) and its rows as
/// `trajectory.csv` holds them.
fn replayed(
    run: &RecordedRun,
    which: Counterfactual,
) -> anyhow::Result<(TimelineCost, Alpha, Vec<u8>)> {
    let model = nominal_model(&run.config)?;
    let mut rows = TrajectoryWriter::new(Vec::new(), model.n(), model.m())?;
    let (oi, mut alpha) = (run.config.plant.output_index, Vec::new());
    let replayed = replay_run(run, which, |row: &TickRow<'_>| {
        alpha.push((row.t, row.x[oi].to_degrees()));
        Ok(rows.write(row)?)
    })?;
    let cost = TimelineCost::of(which.label(), &which.timeline(&run.timeline), &replayed);
    Ok((cost, alpha, rows.into_inner()?))
}

/// The section for the run in `run`; a note saying why for one that cannot
/// be replayed.
pub fn timing_cost_section(run: &RunDir) -> String {
    let recorded = match RecordedRun::load(&run.path) {
        Ok(r) => r,
        Err(e) => return note(&format!("Not replayed: {e}.")),
    };
    match section(&recorded, run) {
        Ok(html) => html,
        Err(e) => note(&format!("The replay failed: {e:#}.")),
    }
}

fn section(recorded: &RecordedRun, run: &RunDir) -> anyhow::Result<String> {
    let (as_run, alpha_run, bytes) = replayed(recorded, Counterfactual::AsRun)?;
    let (ideal, alpha_ideal, _) = replayed(recorded, Counterfactual::Ideal)?;
    let theirs = std::fs::read(run.path.join("trajectory.csv"))?;
    let difference = first_difference_in(&bytes, &theirs);
    let rows = alpha_run.len() as u64;
    let report = ReplayReport::new(
        Path::new(""),
        rows,
        difference.clone(),
        &recorded.timeline,
        vec![as_run, ideal],
    );
    let verdict = match &difference {
        None => format!(
            "Replayed in this page's process as it ran: its {rows} rows equal trajectory.csv byte for byte. The plant held an older control over {} ticks. Below, the cost per change window against the same run with every control on time (docs/replay.md).",
            recorded.timeline.held()
        ),
        Some(d) => format!("The replay DIFFERS from trajectory.csv at {d}: report it."),
    };
    let mut o = note(&verdict) + &cost_rows(&report);
    o += &parting_chart(recorded, run, &alpha_run, &alpha_ideal);
    Ok(o)
}

/// The table: per window, as run, ideal and Δ.
fn cost_rows(report: &ReplayReport) -> String {
    let opt = |v: Option<f64>, d: usize| v.map_or("–".into(), |v| format!("{v:.d$}"));
    let (run, ideal) = (&report.timelines[0], &report.timelines[1]);
    let rows: Vec<Vec<String>> = run
        .windows
        .iter()
        .zip(&ideal.windows)
        .zip(&run.delta)
        .map(|((r, i), d)| {
            vec![
                format!("{}–{} s", number(r.from_s), number(r.to_s)),
                format!("{} / {}", opt(r.peak_deg, 4), opt(i.peak_deg, 4)),
                d.peak_pct.map_or("–".into(), |p| format!("{p:+.2} %")),
                format!("{} / {}", opt(r.settling_s, 3), opt(i.settling_s, 3)),
                format!("{:.4} / {:.4}", r.iae_deg_s, i.iae_deg_s),
            ]
        })
        .collect();
    let head = [
        "window",
        "peak ° (run / ideal)",
        "Δ peak",
        "settling s (run / ideal)",
        "∫|e| °·s (run / ideal)",
    ];
    table(&head, &rows)
}

/// α as run less α ideal over the run, the held runs shaded.
fn parting_chart(recorded: &RecordedRun, run: &RunDir, alpha: &Alpha, ideal: &Alpha) -> String {
    let h = recorded.config.period();
    let by_tick = |t: f64| (t / h).round() as usize;
    let diff: Vec<(f64, f64)> = alpha
        .iter()
        .filter_map(|&(t, a)| ideal.get(by_tick(t)).map(|&(_, i)| (t, a - i)))
        .collect();
    let x = Axis::fit(diff.iter().map(|p| p.0), Scale::Linear, "t (s)");
    let y = Axis::fit(diff.iter().map(|p| p.1), Scale::Linear, "Δα (deg)");
    let mut c = Chart::new("α as run less α with every control on time", x, y);
    c.series = vec![Series::new("Δα", PALETTE[1], envelope(&diff, BUCKETS))];
    c.bands = recorded
        .timeline
        .held_runs()
        .iter()
        .map(|&(first, len)| (first as f64 * h, (first + len) as f64 * h))
        .collect();
    c.vlines = run
        .change_times
        .iter()
        .map(|t| (*t, format!("change {}", number(*t))))
        .collect();
    let largest = diff.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let numbers = format!(
        "largest |Δα| {} deg; shaded: ticks the plant held an older control",
        number(largest)
    );
    figure(&c.render(), &note(&numbers))
}
