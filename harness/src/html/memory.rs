//! The memory section of a run page: each process's resident set over the
//! run, from `resources.csv` (one row a second), so a soak shows at a glance
//! whether anything grows.

use super::data::RunDir;
use super::page::{figure, note, quantile_table};
use super::svg::{Axis, Chart, PALETTE, Scale, Series, number};

/// The processes' columns of `resources.csv`, with their legend names.
const PROCESSES: [(&str, &str); 3] = [
    ("parent", "parent_rss_kb"),
    ("controller", "controller_rss_kb"),
    ("plant", "plant_rss_kb"),
];

/// The resident set of every process over wall time, MB.
pub fn memory_section(run: &RunDir) -> String {
    let Some(csv) = run.resources.as_ref().filter(|c| !c.is_empty()) else {
        return note("No resources.csv in this directory (real-time runs write it).");
    };
    let Some(t) = csv.col("t_s") else {
        return note("resources.csv has no t_s column.");
    };
    let mut series = Vec::new();
    let mut values: Vec<(&str, Vec<f64>)> = Vec::new();
    for (i, (name, col)) in PROCESSES.iter().enumerate() {
        let Some(kb) = csv.col(col) else { continue };
        let pts: Vec<(f64, f64)> = t
            .iter()
            .zip(kb)
            .filter(|(_, v)| v.is_finite())
            .map(|(t, v)| (*t, v / 1024.0))
            .collect();
        if pts.is_empty() {
            continue;
        }
        values.push((name, pts.iter().map(|p| p.1).collect()));
        series.push(Series::new(name, PALETTE[i % PALETTE.len()], pts));
    }
    if series.is_empty() {
        return note("resources.csv holds no readings.");
    }
    let x = Axis::fit(
        t.iter().copied(),
        Scale::Linear,
        "wall time since start (s)",
    );
    let y = Axis::fit(
        series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        Scale::Linear,
        "resident set (MB)",
    );
    let mut chart = Chart::new("resident set of each process (VmRSS, once a second)", x, y);
    chart.series = series;
    let rows: Vec<(&str, &[f64])> = values.iter().map(|(n, v)| (*n, &v[..])).collect();
    format!(
        r#"<div class="figs">{}</div>"#,
        figure(&chart.render(), &quantile_table(&rows, number))
    )
}
