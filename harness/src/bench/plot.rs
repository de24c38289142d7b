//! SVG plots of the bench: step time against `N` (one line per `n_s`), and
//! the round-trip distribution of each sweep row as latency against
//! percentile on HdrHistogram's `1/(1−q)` axis.

use std::path::Path;

use hdrhistogram::Histogram;
use plotters::prelude::*;

use super::scaling::ScalingPoint;

/// Line colours, cycled.
const COLOURS: [RGBColor; 6] = [
    RGBColor(30, 90, 200),
    RGBColor(200, 60, 40),
    RGBColor(230, 150, 30),
    RGBColor(40, 150, 70),
    RGBColor(130, 60, 170),
    RGBColor(90, 90, 90),
];

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo.is_finite() && hi.is_finite() && lo > 0.0 {
        (lo / 1.3, hi * 1.3)
    } else {
        (0.01, 1.0)
    }
}

/// Median step time (µs, log) against `N` (log): a line per MANN `n_s`, and the NN.
pub fn plot_scaling(path: &Path, points: &[ScalingPoint]) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let (n_lo, n_hi) = bounds(points.iter().map(|p| p.n_hidden as f64));
    let (t_lo, t_hi) = bounds(points.iter().map(|p| p.median_ns / 1000.0));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "controller step time (in process, median)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((n_lo..n_hi).log_scale(), (t_lo..t_hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("N (hidden neurons)")
        .y_desc("step time (µs)")
        .draw()?;
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for p in points {
        let label = match p.controller.as_str() {
            "mann" => format!("MANN n_s={}", p.n_s),
            _ => "NN".to_string(),
        };
        let xy = (p.n_hidden as f64, p.median_ns / 1000.0);
        match lines.iter_mut().find(|(l, _)| *l == label) {
            Some((_, v)) => v.push(xy),
            None => lines.push((label, vec![xy])),
        }
    }
    for (k, (label, xy)) in lines.into_iter().enumerate() {
        let style = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(xy.clone(), style.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], style.stroke_width(2))
            });
        chart.draw_series(xy.into_iter().map(|p| Circle::new(p, 3, style.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// `100 (1 − 1/x) %`, the percentile at `x = 1/(1−q)`, e.g. `99.9%`.
fn percentile_label(x: &f64) -> String {
    let p = 100.0 * (1.0 - 1.0 / x);
    let text = format!("{p:.4}");
    format!("{}%", text.trim_end_matches('0').trim_end_matches('.'))
}

/// The points of one distribution: 100 steps from the median to its largest value.
fn percentile_points(h: &Histogram<u64>) -> Vec<(f64, f64)> {
    let top = (h.len().max(2)) as f64;
    (0..=100)
        .map(|i| {
            let x = 2f64.powf(i as f64 / 100.0 * top.log2().max(1.0));
            let q = 1.0 - 1.0 / x;
            (x, h.value_at_quantile(q) as f64 / 1000.0)
        })
        .collect()
}

/// Round-trip latency (µs, log) against percentile (`1/(1−q)`, log), one
/// line per series; `what` names them in the caption (e.g. the rate).
pub fn plot_percentiles(
    path: &Path,
    what: &str,
    series: &[(String, Histogram<u64>)],
) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let lines: Vec<(&String, Vec<(f64, f64)>)> = series
        .iter()
        .filter(|(_, h)| !h.is_empty())
        .map(|(label, h)| (label, percentile_points(h)))
        .collect();
    let x_hi = lines
        .iter()
        .flat_map(|(_, pts)| pts.iter().map(|p| p.0))
        .fold(10.0f64, f64::max);
    let (y_lo, y_hi) = bounds(lines.iter().flat_map(|(_, pts)| pts.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("round trip by percentile (HdrHistogram), {what}"),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((1.0..x_hi).log_scale(), (y_lo..y_hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("percentile (axis 1/(1−q))")
        .y_desc("round trip (µs)")
        .x_label_formatter(&percentile_label)
        .draw()?;
    for (k, (label, pts)) in lines.into_iter().enumerate() {
        let style = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(pts, style.stroke_width(2)))?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], style.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
