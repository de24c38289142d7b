//! HdrHistogram's "percentile distribution" plot: latency against
//! percentile on a `1/(1−q)` axis, so the tail gets the room.

use hdrhistogram::Histogram;
use serde_json::Value;

use super::page::{escape, table};
use super::svg::{Axis, Chart, PALETTE, Scale, Series};

/// Colours of the dashed reference lines, apart from [`PALETTE`]'s first ones.
const REF_COLOURS: [&str; 4] = ["#5a5a5a", "#b5477d", "#17a2b8", "#8444b0"];

/// The points of `h` (ns → µs) at 20 quantiles per decade of `1/(1−q)`, and its max.
pub fn percentile_points(h: &Histogram<u64>) -> Vec<(f64, f64)> {
    let count = h.len().max(1) as f64;
    let decades = count.log10();
    let steps = (decades * 20.0).floor() as usize;
    let mut pts: Vec<(f64, f64)> = (0..=steps)
        .map(|k| {
            let x = 10f64.powf(k as f64 / 20.0);
            let q = 1.0 - 1.0 / x;
            (x, h.value_at_quantile(q) as f64 / 1e3)
        })
        .collect();
    pts.push((
        count.max(pts.last().map_or(1.0, |p| p.0)),
        h.max() as f64 / 1e3,
    ));
    pts
}

/// The points of a docs/files.md latency summary (`p50`…`p9999`, `max`), µs.
pub fn summary_points(summary: &Value) -> Vec<(f64, f64)> {
    let keys = [
        ("p50", 2.0),
        ("p90", 10.0),
        ("p99", 100.0),
        ("p999", 1e3),
        ("p9999", 1e4),
    ];
    let mut pts: Vec<(f64, f64)> = keys
        .iter()
        .filter_map(|(k, x)| Some((*x, summary.get(*k)?.as_f64()? / 1e3)))
        .collect();
    if let (Some(max), Some(count)) = (
        summary.get("max").and_then(Value::as_f64),
        summary.get("count").and_then(Value::as_f64),
    ) {
        pts.push((count.max(1e4), max / 1e3));
    }
    pts
}

/// The percentile axis, ticked in percent.
pub fn percentile_axis(max_x: f64) -> Axis {
    let mut a = Axis::new(1.0, max_x.max(100.0) * 1.2, Scale::Log, "percentile");
    a.ticks = [
        (1.0, "0%"),
        (2.0, "50%"),
        (10.0, "90%"),
        (100.0, "99%"),
        (1e3, "99.9%"),
        (1e4, "99.99%"),
        (1e5, "99.999%"),
        (1e6, "99.9999%"),
    ]
    .iter()
    .filter(|(x, _)| *x <= a.hi)
    .map(|(x, t)| (*x, t.to_string()))
    .collect();
    a
}

/// One plot of several distributions (solid) and reference lines (dashed, e.g. the floor).
pub fn percentile_chart(
    title: &str,
    dists: &[(String, &Histogram<u64>)],
    refs: &[(String, Vec<(f64, f64)>)],
) -> Chart {
    let mut series: Vec<Series> = dists
        .iter()
        .enumerate()
        .map(|(i, (name, h))| Series::new(name, PALETTE[i % PALETTE.len()], percentile_points(h)))
        .collect();
    for (i, (name, pts)) in refs.iter().enumerate() {
        let colour = REF_COLOURS[i % REF_COLOURS.len()];
        series.push(Series::new(name, colour, pts.clone()).dashed());
    }
    let all = || series.iter().flat_map(|s| s.points.iter());
    let max_x = all().map(|p| p.0).fold(1.0, f64::max);
    let y = Axis::fit(all().map(|p| p.1), Scale::Log, "µs (log)");
    let mut chart = Chart::new(title, percentile_axis(max_x), y);
    chart.series = series;
    chart
}

/// µs with a sensible number of digits.
pub fn us(ns: f64) -> String {
    if !ns.is_finite() {
        "–".into()
    } else if ns >= 1e5 {
        format!("{:.0}", ns / 1e3)
    } else if ns >= 1e4 {
        format!("{:.1}", ns / 1e3)
    } else {
        format!("{:.2}", ns / 1e3)
    }
}

/// The numbers beside a distribution plot: count, p50, p99, p99.9, max (µs).
pub fn hist_table(rows: &[(String, &Histogram<u64>)]) -> String {
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|(name, h)| {
            vec![
                escape(name),
                h.len().to_string(),
                us(h.value_at_quantile(0.5) as f64),
                us(h.value_at_quantile(0.99) as f64),
                us(h.value_at_quantile(0.999) as f64),
                us(h.max() as f64),
            ]
        })
        .collect();
    table(&["µs", "count", "p50", "p99", "p99.9", "max"], &body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_points_climb_to_the_max_at_the_count() {
        let mut h = Histogram::<u64>::new(3).unwrap();
        for v in 1..=10_000u64 {
            h.record(v * 10).unwrap();
        }
        let pts = percentile_points(&h);
        assert!(pts.windows(2).all(|w| w[0].1 <= w[1].1 && w[0].0 <= w[1].0));
        let last = pts.last().unwrap();
        assert_eq!(last.0, 10_000.0);
        assert!((last.1 - 100.0).abs() < 0.1, "{last:?}");
        assert!(
            (pts[20].1 - 90.0).abs() < 0.5,
            "p90 at x = 10: {:?}",
            pts[20]
        );
    }
}
