//! SVG plots of α(t) − s around each abrupt change, MANN against both NNs
//! (the paper's Figs. 2–3).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{AlphaSeries, Role};

/// The colour of each controller's line.
fn colour(role: Role) -> RGBColor {
    match role {
        Role::NnI => RGBColor(200, 60, 40),
        Role::NnII => RGBColor(230, 150, 30),
        _ => RGBColor(30, 90, 200),
    }
}

/// Each of `example`'s series cut to the window `[t0, t1]`.
fn windows(
    series: &[AlphaSeries],
    example: u32,
    (t0, t1): (f64, f64),
) -> Vec<(&AlphaSeries, Vec<(f64, f64)>)> {
    series
        .iter()
        .filter(|s| s.example == example)
        .map(|s| {
            let window = s
                .points
                .iter()
                .filter(|p| p.0 >= t0 && p.0 <= t1)
                .copied()
                .collect();
            (s, window)
        })
        .collect()
}

/// Draws the panel of the abrupt change at `change` s, from 0.5 s before to
/// `span` s after, one line per controller.
fn draw_panel(
    panel: &DrawingArea<SVGBackend<'_>, Shift>,
    example: u32,
    series: &[AlphaSeries],
    change: f64,
    span: f64,
) -> anyhow::Result<()> {
    let (t0, t1) = (change - 0.5, change + span);
    let lines = windows(series, example, (t0, t1));
    let (lo, hi) = lines
        .iter()
        .flat_map(|(_, pts)| pts.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let pad = 0.05 * (hi - lo).max(1e-3);
    let mut chart = ChartBuilder::on(panel)
        .caption(
            format!("example {example}: α − s after the change at {change} s (seed 0)"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("α − s (°)")
        .draw()?;
    for (s, pts) in lines {
        let style = colour(s.role);
        chart
            .draw_series(LineSeries::new(pts, style.stroke_width(2)))?
            .label(s.role.label())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], style.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Draws one SVG for `example`: two panels, the first and second abrupt change
/// (`changes`), each from 0.5 s before to `span` s after.
pub fn plot_alpha(
    path: &Path,
    example: u32,
    series: &[AlphaSeries],
    changes: &[f64],
    span: f64,
) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (1200, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, changes.len().max(1)));
    for (panel, &change) in panels.iter().zip(changes) {
        draw_panel(panel, example, series, change, span)?;
    }
    root.present()?;
    Ok(())
}
