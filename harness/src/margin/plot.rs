//! The cost curves as SVG, in the manner of Jitterbug: for each fault and
//! strategy, the peak deviation against the fault's size, one line per
//! controller, unstable trials marked with a cross at the top.

use std::path::Path;

use plotters::prelude::*;

use super::{FaultKind, MarginRow, OnMiss};

/// Line colours per controller, cycled.
const COLOURS: [RGBColor; 4] = [
    RGBColor(30, 90, 200),
    RGBColor(200, 60, 40),
    RGBColor(40, 150, 70),
    RGBColor(130, 60, 170),
];

/// One panel per `(kind, strategy)` line of `rows`, in a grid of two
/// columns, written to `path`.
pub fn plot_margins(path: &Path, rows: &[MarginRow]) -> anyhow::Result<()> {
    let (controllers, lines) = super::table::layout(rows);
    let panel_rows = lines.len().div_ceil(2).max(1);
    let root = SVGBackend::new(path, (1100, 300 * panel_rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((panel_rows, 2));
    for (area, &(kind, on_miss)) in areas.iter().zip(&lines) {
        let panel: Vec<&MarginRow> = rows
            .iter()
            .filter(|r| r.kind == kind && r.on_miss == on_miss)
            .collect();
        draw_panel(area, kind, on_miss, &panel, &controllers)?;
    }
    root.present()?;
    Ok(())
}

/// One panel: each controller's stable trials as a line, its unstable ones
/// as crosses along the top.
fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    kind: FaultKind,
    on_miss: Option<OnMiss>,
    rows: &[&MarginRow],
    controllers: &[&str],
) -> anyhow::Result<()> {
    let stable_peaks = rows
        .iter()
        .flat_map(|r| &r.points)
        .filter(|p| p.stable)
        .filter_map(|p| p.peak_deviation_deg);
    let y_hi = stable_peaks.fold(0.0, f64::max).max(1e-3) * 1.15;
    let x_hi = rows
        .iter()
        .flat_map(|r| &r.points)
        .map(|p| p.size)
        .fold(0.0, f64::max)
        .max(1e-3);
    let kind_name: &str = kind.into();
    let title = match on_miss {
        Some(s) => format!("{kind_name}, on a miss: {}", <&str>::from(s)),
        None => kind_name.to_string(),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..x_hi * 1.02, 0.0..y_hi)?;
    chart
        .configure_mesh()
        .x_desc(kind.unit())
        .y_desc("peak deviation (°)")
        .draw()?;
    for r in rows {
        let i = controllers
            .iter()
            .position(|c| *c == r.controller)
            .unwrap_or(0);
        let colour = COLOURS[i % COLOURS.len()];
        let line = r
            .points
            .iter()
            .filter(|p| p.stable)
            .filter_map(|p| p.peak_deviation_deg.map(|y| (p.size, y.min(y_hi))));
        chart
            .draw_series(LineSeries::new(line, colour.stroke_width(2)))?
            .label(r.controller.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
        let unstable = r.points.iter().filter(|p| !p.stable);
        chart.draw_series(unstable.map(|p| Cross::new((p.size, y_hi * 0.97), 4, colour)))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
