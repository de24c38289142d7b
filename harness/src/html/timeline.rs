//! The per-tick timeline of a run: round trip, compute and the MANN parts
//! over the whole run with every miss marked by cause and host stalls
//! shaded, then pre-zoomed panels around the worst misses.

use std::collections::BTreeMap;

use super::data::{Csv, Miss, RunDir};
use super::page::{escape, note};
use super::svg::{Axis, Chart, Mark, PALETTE, Scale, Series, envelope};
use crate::run::MissCause;

/// Colour of each miss cause.
fn colour(cause: MissCause) -> &'static str {
    match cause {
        MissCause::PlantWokeLate => "#e8a21a",
        MissCause::PlantStepOverrun => "#a0522d",
        MissCause::StateLate => "#1f5fbf",
        MissCause::ComputeOverrun => "#d0462c",
        MissCause::ControlLate => "#8444b0",
        MissCause::NoControl => "#3b3b3b",
        MissCause::Network => "#2a9d8f",
    }
}

/// Colour of the miss cause named `cause` (grey for a name no cause has).
pub fn cause_colour(cause: &str) -> &'static str {
    MissCause::ALL
        .iter()
        .find(|c| c.name() == cause)
        .map_or("#3b3b3b", |&c| colour(c))
}

/// The style sheet's rule for each cause's marks (`.cause-<name>`).
pub fn cause_style() -> String {
    MissCause::ALL
        .iter()
        .map(|&c| format!(".cause-{}{{fill:{}}}", c.name(), colour(c)))
        .collect()
}

/// Ticks of context on either side of a zoomed event.
const ZOOM_TICKS: u64 = 40;
/// How many zoomed panels at most.
const ZOOM_PANELS: usize = 3;
/// Buckets of the whole-run plots (each keeps its min and max).
const BUCKETS: usize = 1200;
/// Marks later than the this-many-th latest miss carry no hover text (page size).
const TITLED: usize = 300;

fn series_of(ticks: &Csv, col: &str, period: f64, range: Option<(u64, u64)>) -> Vec<(f64, f64)> {
    let (Some(t), Some(v)) = (ticks.col("tick"), ticks.col(col)) else {
        return Vec::new();
    };
    t.iter()
        .zip(v)
        .filter(|(k, _)| range.is_none_or(|(a, b)| **k >= a as f64 && **k <= b as f64))
        .map(|(k, v)| (k * period, v / 1e3))
        .collect()
}

/// Stall intervals, s: ticks whose wait gap reached the stall threshold
/// and misses a stall explains, merged when adjacent.
fn stall_bands(run: &RunDir, misses: &[Miss], period: f64) -> Vec<(f64, f64)> {
    let stall_ns = run.config.as_ref().map_or(50e3, |c| c.run.stall_us * 1e3);
    let mut ticks: Vec<u64> = misses
        .iter()
        .filter(|m| m.stall.is_some())
        .map(|m| m.tick)
        .collect();
    if let Some(t) = &run.ticks
        && let (Some(k), Some(g)) = (t.col("tick"), t.col("wait_gap_ns"))
    {
        ticks.extend(
            k.iter()
                .zip(g)
                .filter(|(_, g)| **g >= stall_ns)
                .map(|(k, _)| *k as u64),
        );
    }
    ticks.sort_unstable();
    ticks.dedup();
    let mut bands: Vec<(u64, u64)> = Vec::new();
    for k in ticks {
        match bands.last_mut() {
            Some((_, end)) if k <= *end + 2 => *end = k,
            _ => bands.push((k, k)),
        }
    }
    bands
        .into_iter()
        .map(|(a, b)| (a as f64 * period, (b + 1) as f64 * period))
        .collect()
}

fn marks(misses: &[Miss], period: f64, class: &str, range: Option<(u64, u64)>) -> Vec<Mark> {
    let mut late: Vec<f64> = misses.iter().map(|m| m.late_ns).collect();
    late.sort_by(|a, b| b.total_cmp(a));
    let titled_from = late.get(TITLED).copied().unwrap_or(f64::NEG_INFINITY);
    misses
        .iter()
        .filter(|m| range.is_none_or(|(a, b)| m.tick >= a && m.tick <= b))
        .map(|m| Mark {
            x: m.tick as f64 * period,
            class: format!("{class} cause-{}", m.cause),
            colour: String::new(),
            title: if m.late_ns > titled_from || range.is_some() {
                format!(
                    "tick {}: {}, {:.0} µs late{}",
                    m.tick,
                    m.cause,
                    m.late_ns / 1e3,
                    m.stall
                        .as_ref()
                        .map(|k| format!(", a stall ({k})"))
                        .unwrap_or_default()
                )
            } else {
                String::new()
            },
        })
        .collect()
}

fn chart(title: &str, lines: Vec<Series>, x: Axis) -> Chart {
    let y = Axis::fit(
        lines.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        Scale::Log,
        "µs (log)",
    );
    let mut c = Chart::new(title, x, y);
    c.size = (1240, 260);
    c.series = lines;
    c
}

fn lines(ticks: &Csv, period: f64, range: Option<(u64, u64)>, thin: bool) -> [Vec<Series>; 2] {
    let get = |col: &str| {
        let pts = series_of(ticks, col, period, range);
        if thin { envelope(&pts, BUCKETS) } else { pts }
    };
    let top = ["round_trip_ns", "compute_ns", "step_total_ns"]
        .iter()
        .enumerate()
        .map(|(i, c)| Series::new(c.trim_end_matches("_ns"), PALETTE[i], get(c)))
        .collect();
    let parts = ["mem_read_ns", "forward_ns", "mem_write_ns", "nn_grad_ns"]
        .iter()
        .enumerate()
        .map(|(i, c)| Series::new(c.trim_end_matches("_ns"), PALETTE[i + 3], get(c)))
        .collect();
    [top, parts]
}

fn legend(misses: &[Miss]) -> String {
    let mut by: BTreeMap<&str, usize> = BTreeMap::new();
    for m in misses {
        *by.entry(m.cause.as_str()).or_default() += 1;
    }
    let mut o = String::from(r#"<p class="note">miss marks (top rug):"#);
    for (cause, n) in &by {
        o += &format!(
            r#"<span class="swatch" style="background:{}"></span>{} {n}"#,
            cause_colour(cause),
            escape(cause)
        );
    }
    o += r#"<span class="swatch" style="background:#98a2b3"></span>host stall (shaded)</p>"#;
    o
}

/// The worst misses, at least `2 · ZOOM_TICKS` ticks apart.
fn worst_events(misses: &[Miss]) -> Vec<&Miss> {
    let mut sorted: Vec<&Miss> = misses.iter().collect();
    sorted.sort_by(|a, b| b.late_ns.total_cmp(&a.late_ns).then(a.tick.cmp(&b.tick)));
    let mut picked: Vec<&Miss> = Vec::new();
    for m in sorted {
        if picked
            .iter()
            .all(|p| p.tick.abs_diff(m.tick) > 2 * ZOOM_TICKS)
        {
            picked.push(m);
        }
        if picked.len() == ZOOM_PANELS {
            break;
        }
    }
    picked
}

/// The pre-zoomed panel of `ZOOM_TICKS` ticks on either side of the miss `m`,
/// with its marks (all titled) and the stall bands it overlaps.
fn zoom_panel(ticks: &Csv, misses: &[Miss], bands: &[(f64, f64)], period: f64, m: &Miss) -> String {
    let range = (m.tick.saturating_sub(ZOOM_TICKS), m.tick + ZOOM_TICKS);
    let x = Axis::new(
        range.0 as f64 * period,
        (range.1 + 1) as f64 * period,
        Scale::Linear,
        "t (s)",
    );
    let [top, _] = lines(ticks, period, Some(range), false);
    let title = format!(
        "zoom: tick {} ({}, {:.0} µs late), ±{ZOOM_TICKS} ticks",
        m.tick,
        m.cause,
        m.late_ns / 1e3
    );
    let mut z = chart(&title, top, x);
    z.size = (1240, 200);
    z.marks = marks(misses, period, "zmiss", Some(range));
    z.bands = bands
        .iter()
        .copied()
        .filter(|(a, b)| *b >= range.0 as f64 * period && *a <= range.1 as f64 * period)
        .collect();
    z.render()
}

/// The timeline section of `run`.
pub fn timeline_section(run: &RunDir) -> String {
    let Some(ticks) = run.ticks.as_ref().filter(|t| !t.is_empty()) else {
        return note(
            "This run directory has no ticks.csv (recorded by runs since the HTML report); the distributions above still hold every tick.",
        );
    };
    let period = run.period_s();
    let misses = run.misses.clone().unwrap_or_default();
    let bands = stall_bands(run, &misses, period);
    let end = ticks
        .col("tick")
        .and_then(|t| t.last())
        .copied()
        .unwrap_or(0.0);
    let last_miss = misses.iter().map(|m| m.tick).max().unwrap_or(0) as f64;
    let x = Axis::new(
        0.0,
        (end.max(last_miss) + 1.0) * period,
        Scale::Linear,
        "t (s)",
    );
    let [top, parts] = lines(ticks, period, None, true);
    let mut overview = chart("round trip, compute, step total per tick", top, x.clone());
    overview.marks = marks(&misses, period, "miss", None);
    overview.bands = bands.clone();
    let mut mann = chart("MANN parts per tick", parts, x);
    mann.bands = bands.clone();
    let mut o = overview.render();
    o += &legend(&misses);
    o += &mann.render();
    o += &note(&format!(
        "{} ticks handled, {} misses marked; whole-run lines keep each bucket's min and max so no spike is thinned away. Hover a mark (the {TITLED} latest, and all in the zooms) for its tick, cause and lateness; misses.csv lists them all.",
        ticks.len(),
        misses.len()
    ));
    for m in worst_events(&misses) {
        o += &zoom_panel(ticks, &misses, &bands, period, m);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn miss(tick: u64, late: f64) -> Miss {
        Miss {
            tick,
            cause: "state_late".into(),
            stall: None,
            late_ns: late,
        }
    }

    #[test]
    fn the_worst_events_are_apart_and_worst_first() {
        let m = [miss(10, 5.0), miss(12, 9.0), miss(500, 7.0), miss(900, 1.0)];
        let w: Vec<u64> = worst_events(&m).iter().map(|m| m.tick).collect();
        assert_eq!(w, [12, 500, 900]);
    }
}
