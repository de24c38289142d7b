//! What the run's timing cost the control, as gates: `check` replays the run
//! it just measured with every control on time (`mannhil replay`) and holds
//! the increase of the peak deviation and of the settling time, in the
//! worst change window, to `[budget] max_peak_increase_pct` and
//! `max_settling_increase_s`.

use std::path::Path;

use super::Gate;
use super::budget::Unit;
use crate::config::BudgetSection;
use crate::replay::{Counterfactual, RecordedRun, ReplayReport, TimelineCost, replay_run};

/// The run in `dir` replayed as it ran and ideally, costed per window.
fn replayed(dir: &Path) -> Result<ReplayReport, String> {
    let run = RecordedRun::load(dir).map_err(|e| e.to_string())?;
    let mut timelines = Vec::new();
    for which in [Counterfactual::AsRun, Counterfactual::Ideal] {
        let replayed = replay_run(&run, which, |_| Ok(())).map_err(|e| format!("{e:#}"))?;
        timelines.push(TimelineCost::of(
            which.label(),
            &which.timeline(&run.timeline),
            &replayed,
        ));
    }
    Ok(ReplayReport::new(dir, 0, None, &run.timeline, timelines))
}

/// The worst window's settling-time increase, s: infinite where the run as
/// it ran never settles and the ideal one does; `None` when no window of
/// the ideal run settles.
fn settling_increase(report: &ReplayReport) -> Option<f64> {
    let (as_run, ideal) = (report.timelines.first()?, report.timelines.get(1)?);
    as_run
        .windows
        .iter()
        .zip(&ideal.windows)
        .filter_map(|(a, i)| match (a.settling_s, i.settling_s) {
            (Some(a), Some(i)) => Some(a - i),
            (None, Some(_)) => Some(f64::INFINITY),
            (_, None) => None,
        })
        .reduce(f64::max)
}

/// The two consequence gates of the run in `dir`, gated where `budget` sets
/// a limit; a run that cannot be replayed measures neither, and says why.
pub fn consequence_gates(budget: &BudgetSection, dir: &Path) -> Vec<Gate> {
    let (peak, settling, why) = match replayed(dir) {
        Ok(r) => {
            let why = format!(
                "replayed with every control on time: the run held an older control over {} ticks; {}",
                r.timelines[0].held_ticks,
                windows_text(&r)
            );
            (r.peak_increase_pct(), settling_increase(&r), why)
        }
        Err(e) => (None, None, format!("not replayed: {e}")),
    };
    vec![
        Gate {
            key: "max_peak_increase_pct".into(),
            actual: peak.unwrap_or(f64::NAN),
            limit: budget.max_peak_increase_pct,
            unit: Unit::Percent,
            why: why.clone(),
        },
        Gate {
            key: "max_settling_increase_s".into(),
            actual: settling.unwrap_or(f64::NAN),
            limit: budget.max_settling_increase_s,
            unit: Unit::Seconds,
            why,
        },
    ]
}

/// Each window's peak as run against ideal, e.g. `5–20 s: 0.0802° vs 0.0799°`.
fn windows_text(r: &ReplayReport) -> String {
    let (as_run, ideal) = (&r.timelines[0], &r.timelines[1]);
    let peak = |p: Option<f64>| p.map_or("none".into(), |p| format!("{p:.4}°"));
    let parts: Vec<String> = as_run
        .windows
        .iter()
        .zip(&ideal.windows)
        .map(|(a, i)| {
            format!(
                "{:.0}–{:.0} s: peak {} vs {}",
                a.from_s,
                a.to_s,
                peak(a.peak_deg),
                peak(i.peak_deg)
            )
        })
        .collect();
    parts.join(", ")
}
