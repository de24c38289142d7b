//! `replay.json` and the terminal's table: each timeline's cost per change
//! window, and its difference from the ideal run.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::cost::WindowCost;
use super::replay_loop::Replayed;
use super::timeline::Timeline;

/// One window's cost less the ideal run's (positive: the timing cost that much).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WindowDelta {
    /// Δ peak deviation, degrees; `null` when either has none.
    pub peak_deg: Option<f64>,
    /// Δ peak deviation, % of the ideal run's.
    pub peak_pct: Option<f64>,
    /// Δ settling time, s; `null` when either run does not settle.
    pub settling_s: Option<f64>,
    /// Δ `∫|y − s| dt`, degree-seconds.
    pub iae_deg_s: f64,
}

impl WindowDelta {
    /// `cost` less `ideal`.
    pub fn between(cost: &WindowCost, ideal: &WindowCost) -> WindowDelta {
        let peaks = cost.peak_deg.zip(ideal.peak_deg);
        WindowDelta {
            peak_deg: peaks.map(|(a, b)| a - b),
            peak_pct: peaks.map(|(a, b)| 100.0 * (a - b) / b.max(f64::MIN_POSITIVE)),
            settling_s: cost.settling_s.zip(ideal.settling_s).map(|(a, b)| a - b),
            iae_deg_s: cost.iae_deg_s - ideal.iae_deg_s,
        }
    }
}

/// One timeline's replay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimelineCost {
    /// "as run", "ideal" or "misses ×k".
    pub timeline: String,
    /// Ticks the plant ran in it.
    pub ticks: u64,
    /// Ticks over which the plant held an older control.
    pub held_ticks: u64,
    /// Whether the loop left the docs/model.md §3 bounds (the replay stopped there).
    pub diverged: bool,
    /// When, s, and why.
    pub diverged_at_s: Option<f64>,
    /// Why it diverged.
    pub diverged_reason: Option<String>,
    /// The cost of each change window.
    pub windows: Vec<WindowCost>,
    /// Each window's cost less the ideal run's.
    pub delta: Vec<WindowDelta>,
}

impl TimelineCost {
    /// The cost of `replayed`, a replay along `timeline` named `label`; its
    /// deltas are filled in by [`ReplayReport::new`].
    pub fn of(label: String, timeline: &Timeline, replayed: &Replayed) -> TimelineCost {
        TimelineCost {
            timeline: label,
            ticks: replayed.ticks,
            held_ticks: timeline.held(),
            diverged: replayed.metrics.diverged,
            diverged_at_s: replayed.metrics.diverged_at_s,
            diverged_reason: replayed.metrics.diverged_reason.clone(),
            windows: replayed.costs.clone(),
            delta: Vec::new(),
        }
    }
}

/// `replay.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayReport {
    /// The run directory replayed.
    pub run: String,
    /// Whether the replayed trajectory equals the run's `trajectory.csv` byte for byte.
    pub identical: bool,
    /// Rows of the replayed trajectory.
    pub rows: u64,
    /// The first line where they differ, with both lines.
    pub first_difference: Option<String>,
    /// Ticks the controller never stepped.
    pub unseen_ticks: u64,
    /// One entry per timeline: as run, ideal, then each stretch.
    pub timelines: Vec<TimelineCost>,
}

impl ReplayReport {
    /// The report of the replays of the run in `run` (`timeline` as it ran)
    /// whose as-run trajectory had `rows` rows and differed at `difference`;
    /// each timeline's deltas against the one named "ideal".
    pub fn new(
        run: &Path,
        rows: u64,
        difference: Option<String>,
        timeline: &Timeline,
        mut timelines: Vec<TimelineCost>,
    ) -> ReplayReport {
        let ideal = timelines
            .iter()
            .find(|t| t.timeline == "ideal")
            .map(|t| t.windows.clone());
        for t in &mut timelines {
            t.delta = match &ideal {
                Some(ideal) => t
                    .windows
                    .iter()
                    .zip(ideal)
                    .map(|(c, i)| WindowDelta::between(c, i))
                    .collect(),
                None => Vec::new(),
            };
        }
        ReplayReport {
            run: run.display().to_string(),
            identical: difference.is_none(),
            rows,
            first_difference: difference,
            unseen_ticks: timeline.unseen(),
            timelines,
        }
    }

    /// The largest increase of the peak deviation over the ideal run in any
    /// window of the run as it ran, %.
    pub fn peak_increase_pct(&self) -> Option<f64> {
        let as_run = self.timelines.first()?;
        as_run
            .delta
            .iter()
            .filter_map(|d| d.peak_pct)
            .reduce(f64::max)
    }
}

/// Where the files `ours` and `theirs` first differ: `None` when byte for
/// byte equal, else the line number and both lines.
pub fn first_difference(ours: &Path, theirs: &Path) -> std::io::Result<Option<String>> {
    Ok(first_difference_in(
        &std::fs::read(ours)?,
        &std::fs::read(theirs)?,
    ))
}

/// [`first_difference`] of two texts in memory.
pub fn first_difference_in(ours: &[u8], theirs: &[u8]) -> Option<String> {
    if ours == theirs {
        return None;
    }
    let (a, b) = (
        String::from_utf8_lossy(ours),
        String::from_utf8_lossy(theirs),
    );
    let mut lines = a.lines().zip(b.lines()).enumerate();
    let found = lines
        .find(|(_, (x, y))| x != y)
        .map(|(i, (x, y))| format!("line {}: replay {x:?}, run {y:?}", i + 1));
    Some(found.unwrap_or_else(|| {
        format!(
            "one is a prefix of the other: {} lines against {}",
            a.lines().count(),
            b.lines().count()
        )
    }))
}

/// An optional number with `digits` decimals, or "—".
fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |v| format!("{v:.digits$}"))
}

/// The terminal's table: per window, per timeline, the cost and its Δ.
pub fn cost_table(report: &ReplayReport) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "  {:<11} {:<12} {:>9} {:>9} {:>10} {:>9} {:>10} {:>10}",
        "window", "timeline", "peak °", "Δ peak", "settling s", "Δ settle", "∫|e| °·s", "Δ ∫|e|"
    );
    let windows = report.timelines.first().map_or(0, |t| t.windows.len());
    for w in 0..windows {
        for (i, t) in report.timelines.iter().enumerate() {
            let (c, d) = (&t.windows[w], &t.delta[w]);
            let window = match i {
                0 => format!("{:.0}–{:.0} s", c.from_s, c.to_s),
                _ => String::new(),
            };
            if c.ticks == 0 {
                let _ = writeln!(
                    out,
                    "  {window:<11} {:<12} not reached: it diverged before",
                    t.timeline
                );
                continue;
            }
            let _ = writeln!(
                out,
                "  {window:<11} {:<12} {:>9} {:>9} {:>10} {:>9} {:>10.4} {:>+10.4}",
                t.timeline,
                opt(c.peak_deg, 4),
                d.peak_pct.map_or("—".into(), |p| format!("{p:+.1}%")),
                opt(c.settling_s, 3),
                opt(d.settling_s, 3),
                c.iae_deg_s,
                d.iae_deg_s,
            );
        }
    }
    for t in report.timelines.iter().filter(|t| t.diverged) {
        let _ = writeln!(
            out,
            "  {} diverged at t = {} s: {}",
            t.timeline,
            opt(t.diverged_at_s, 3),
            t.diverged_reason.as_deref().unwrap_or("")
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(peak_deg: f64, settling_s: Option<f64>) -> WindowCost {
        WindowCost {
            from_s: 0.0,
            to_s: 10.0,
            peak_deg: Some(peak_deg),
            settling_s,
            iae_deg_s: peak_deg,
            ticks: 100,
        }
    }

    #[test]
    fn a_delta_is_the_cost_less_the_ideal_runs() {
        let d = WindowDelta::between(&window(1.2, Some(3.0)), &window(1.0, Some(2.5)));
        assert!(
            (d.peak_pct.expect("both peak") - 20.0).abs() < 1e-9
                && (d.settling_s.expect("both settle") - 0.5).abs() < 1e-12
        );
        assert_eq!(
            WindowDelta::between(&window(1.0, None), &window(1.0, Some(1.0))).settling_s,
            None
        );
    }

    #[test]
    fn files_that_differ_name_their_first_differing_line() {
        let dir = std::env::temp_dir().join(format!("mannhil-diff-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let (a, b) = (dir.join("a"), dir.join("b"));
        std::fs::write(&a, "t\n1\n2\n").expect("write");
        std::fs::write(&b, "t\n1\n2\n").expect("write");
        assert_eq!(first_difference(&a, &b).expect("read"), None);
        std::fs::write(&b, "t\n1\n3\n").expect("write");
        let diff = first_difference(&a, &b).expect("read").expect("differs");
        assert!(diff.starts_with("line 3:"), "{diff}");
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
