//! `mannhil report A B …`: runs side by side — overlaid distributions, the
//! outputs overlaid, and a differences table (B against A).

use serde_json::Value;

use super::data::{RunDir, row_names};
use super::page::{Page, escape, figure, note, table, verdict};
use super::percentile::{hist_table, percentile_chart, us};
use super::run_page::misses_text;
use super::svg::{Axis, Chart, PALETTE, Scale, Series, envelope, number};

fn label(i: usize, run: &RunDir) -> String {
    format!("{} {}", (b'A' + i as u8) as char, run.name())
}

fn distributions(runs: &[RunDir]) -> String {
    let mut o = String::from(r#"<div class="figs">"#);
    for row in row_names() {
        let dists: Vec<(String, _)> = runs
            .iter()
            .enumerate()
            .filter_map(|(i, r)| Some((label(i, r), r.hist(row)?)))
            .collect();
        if dists.len() < 2 {
            continue;
        }
        let chart = percentile_chart(row, &dists, &[]);
        o += &figure(&chart.render(), &hist_table(&dists));
    }
    o + "</div>"
}

fn outputs(runs: &[RunDir]) -> String {
    let mut c = Chart::new(
        "output α(t), overlaid",
        Axis::new(0.0, 1.0, Scale::Linear, "t (s)"),
        Axis::new(0.0, 1.0, Scale::Linear, "deg"),
    );
    for (i, r) in runs.iter().enumerate() {
        let Some(csv) = &r.trajectory else { continue };
        let oi = r.config.as_ref().map_or(1, |c| c.plant.output_index);
        let (Some(t), Some(x)) = (csv.col("t"), csv.col(&format!("x_{oi}"))) else {
            continue;
        };
        let pts: Vec<(f64, f64)> = t.iter().zip(x).map(|(t, x)| (*t, x.to_degrees())).collect();
        c.series.push(Series::new(
            &label(i, r),
            PALETTE[i % PALETTE.len()],
            envelope(&pts, 900),
        ));
    }
    let pts = || c.series.iter().flat_map(|s| s.points.iter());
    c.x = Axis::fit(pts().map(|p| p.0), Scale::Linear, "t (s)");
    c.y = Axis::fit(pts().map(|p| p.1), Scale::Linear, "deg");
    c.size = (1240, 260);
    c.vlines = runs
        .first()
        .map(|r| {
            r.change_times
                .iter()
                .map(|t| (*t, format!("change {}", number(*t))))
                .collect()
        })
        .unwrap_or_default();
    if c.series.is_empty() {
        return note("No trajectory to overlay.");
    }
    c.render()
}

fn diff_row(name: &str, values: &[f64], fmt: fn(f64) -> String) -> Vec<String> {
    let mut r = vec![escape(name)];
    r.extend(
        values
            .iter()
            .map(|v| if v.is_finite() { fmt(*v) } else { "–".into() }),
    );
    let (a, b) = (values[0], values[values.len() - 1]);
    r.push(if a.is_finite() && b.is_finite() && a != 0.0 {
        format!("{:.2}×", b / a)
    } else {
        "–".into()
    });
    r
}

fn differences(runs: &[RunDir]) -> String {
    let mut rows = Vec::new();
    for row in row_names() {
        for (q, qname) in [(0.5, "p50"), (0.99, "p99"), (0.999, "p99.9"), (1.0, "max")] {
            let v: Vec<f64> = runs
                .iter()
                .map(|r| {
                    r.hist(row)
                        .map_or(f64::NAN, |h| h.value_at_quantile(q) as f64)
                })
                .collect();
            if v.iter().any(|x| x.is_finite()) {
                rows.push(diff_row(&format!("{row} {qname} (µs)"), &v, us));
            }
        }
    }
    let deadline_keys = ["misses", "unexplained", "explained_by_stall", "max_streak"];
    for key in deadline_keys {
        let v: Vec<f64> = runs
            .iter()
            .map(|r| {
                r.at(&format!("/deadline/{key}"))
                    .and_then(Value::as_f64)
                    .unwrap_or(f64::NAN)
            })
            .collect();
        rows.push(diff_row(&format!("deadline {key}"), &v, number));
    }
    for key in [
        "max_tracking_error",
        "peak_deviation_deg",
        "settling_time_s",
    ] {
        let v: Vec<f64> = runs
            .iter()
            .map(|r| {
                r.metrics
                    .as_ref()
                    .and_then(|m| m.get(key)?.as_f64())
                    .unwrap_or(f64::NAN)
            })
            .collect();
        rows.push(diff_row(key, &v, number));
    }
    let head: Vec<String> = std::iter::once(String::new())
        .chain(runs.iter().enumerate().map(|(i, r)| label(i, r)))
        .chain(std::iter::once(format!(
            "{} / A",
            (b'A' + runs.len() as u8 - 1) as char
        )))
        .collect();
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    table(&head, &rows)
}

/// The comparison page of `runs` (two or more).
pub fn compare_page(runs: &[RunDir]) -> String {
    let names: Vec<String> = runs.iter().enumerate().map(|(i, r)| label(i, r)).collect();
    let mut page = Page::new("mannhil report · comparison", &names.join("  vs  "));
    let mut v = String::new();
    for (i, r) in runs.iter().enumerate() {
        let line = match r.report.as_ref().and_then(|rep| rep.get("deadline")) {
            Some(d) => misses_text(d),
            None => "offline simulate: no timing".into(),
        };
        let unexplained = r.at("/deadline/unexplained").and_then(Value::as_u64);
        let class = if r.at("/complete").and_then(Value::as_bool) == Some(false) {
            "bad"
        } else if unexplained.is_some_and(|n| n > 0) {
            "warn"
        } else {
            "ok"
        };
        v += &verdict(class, &format!("{}: {line}", label(i, r)));
        v += &note(&r.path.display().to_string());
    }
    page.section("verdict", "Runs", &v);
    page.section("differences", "Differences", &differences(runs));
    page.section("latency", "Distributions, overlaid", &distributions(runs));
    page.section("trajectory", "Outputs, overlaid", &outputs(runs));
    page.finish()
}
