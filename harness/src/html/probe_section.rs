//! The run page's probe section: where the controller's receipt → publish
//! span goes part by part, what every probe costs, the instrumentation per
//! tick beside the MANN parts, and the in-loop step against the in-process one.

use serde_json::Value;

use super::data::RunDir;
use super::page::{note, quantile_table, table};
use super::percentile::us;
use crate::bench::{IsolatedStep, isolated_step};

/// The in-process step of the same controller size on this machine, ns.
fn in_process_step(run: &RunDir) -> Option<IsolatedStep> {
    let p = &run.config.as_ref()?.controller.params;
    isolated_step(p.kind, p.n_hidden, p.n_s)
}

/// The probe section of `run`'s page.
pub fn probe_html(run: &RunDir) -> String {
    let mut o = span_html(run);
    o += &probe_cost_html(run);
    o += &per_tick_html(run);
    o += &in_process_html(run);
    o
}

/// `compute` part by part, from report.json's `compute_span`.
fn span_html(run: &RunDir) -> String {
    let Some(span) = run.at("/compute_span") else {
        return note("This run's report has no compute_span (an older report).");
    };
    let f = |v: &Value, k: &str| v.get(k).and_then(Value::as_f64).unwrap_or(0.0);
    let mut rows: Vec<Vec<String>> = span["parts"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|p| {
            let name = p["row"].as_str().unwrap_or("?").to_string();
            vec![
                name,
                format!("{:.0}", f(p, "mean_ns")),
                format!("{:.0}", f(p, "p50_ns")),
            ]
        })
        .collect();
    rows.push(vec![
        "residual (histogram rounding)".into(),
        format!("{:.0}", f(span, "residual_mean_ns")),
        "–".into(),
    ]);
    rows.push(vec![
        "compute".into(),
        format!("{:.0}", f(span, "compute_mean_ns")),
        format!("{:.0}", f(span, "compute_p50_ns")),
    ]);
    let mut o = String::from("<h3>Receipt → publish, part by part, ns</h3>");
    o += &table(&["part", "mean", "p50"], &rows);
    o += &note(&format!(
        "Each tick's compute is exactly the sum of its parts (each part ends with one clock read), so the means add up; of the span, {:.0} ns are its clock reads. No system call runs inside it.",
        f(span, "clock_reads_ns")
    ));
    o
}

/// What each probe costs and how often it ran, from report.json's `probes`.
fn probe_cost_html(run: &RunDir) -> String {
    let (Some(p), Some(steps)) = (run.at("/probes"), run.at("/steps").and_then(Value::as_u64))
    else {
        return String::new();
    };
    let n = |k: &str| p.pointer(k).and_then(Value::as_u64).unwrap_or(0);
    let per_tick = |count: u64| format!("{:.3}", count as f64 / steps.max(1) as f64);
    let rows = vec![
        vec![
            "CLOCK_MONOTONIC read (vDSO)".into(),
            n("/clock_read/p50_ns").to_string(),
            n("/clock_read/p99_ns").to_string(),
            n("/span_clock_reads").to_string(),
            "in the span".into(),
        ],
        vec![
            "usage mark (getrusage)".into(),
            n("/usage_read/p50_ns").to_string(),
            n("/usage_read/p99_ns").to_string(),
            per_tick(n("/usage_marks")),
            "in the wait's slack, ≥ 20 µs before the tick".into(),
        ],
        vec![
            "usage read after a slow span".into(),
            n("/usage_read/p50_ns").to_string(),
            n("/usage_read/p99_ns").to_string(),
            per_tick(n("/usage_reads")),
            "after the publish, only when a span reached run.stall_us".into(),
        ],
    ];
    let mut o = String::from("<h3>What each probe costs, ns</h3>");
    o += &table(&["probe", "p50", "p99", "per tick", "where"], &rows);
    o
}

/// The instrumentation per tick beside the MANN parts, from ticks.csv.
fn per_tick_html(run: &RunDir) -> String {
    let mut rows: Vec<(String, Vec<f64>)> = Vec::new();
    if let Some(t) = &run.ticks {
        for (col, name) in [
            ("probe_ns", "instrumentation after the step (all of it)"),
            ("signals_ns", "of which adaptive-signal recording"),
            ("mem_read_ns", "MANN mem_read"),
            ("forward_ns", "MANN forward"),
            ("mem_write_ns", "MANN mem_write"),
            ("nn_grad_ns", "MANN nn_grad"),
        ] {
            if let Some(v) = t.col(col) {
                rows.push((name.to_string(), v.to_vec()));
            }
        }
    }
    let refs: Vec<(&str, &[f64])> = rows.iter().map(|(n, v)| (n.as_str(), &v[..])).collect();
    let mut o = String::from("<h3>Per tick, ns (instrumentation beside the MANN parts)</h3>");
    o += &quantile_table(&refs, |v| format!("{v:.0}"));
    o
}

/// The in-loop step's parts against the same step timed in process.
fn in_process_html(run: &RunDir) -> String {
    let parts: f64 = [
        "hedge_observe",
        "mem_read",
        "forward",
        "mem_write",
        "nn_grad",
    ]
    .iter()
    .filter_map(|r| run.hist(r).map(|h| h.value_at_quantile(0.5) as f64))
    .sum();
    let clock_p50 = run.at("/probes/clock_read/p50_ns").and_then(Value::as_f64);
    let clocks = clock_p50.unwrap_or(0.0) * 5.0;
    let Some(IsolatedStep {
        median_ns: median,
        p10_ns: p10,
        p90_ns: p90,
    }) = in_process_step(run)
    else {
        return String::new();
    };
    let body = vec![vec![
        us(parts),
        us(parts - clocks),
        format!("{} ({}–{})", us(median), us(p10), us(p90)),
        format!("{:.2}", (parts - clocks) / median),
    ]];
    let mut o = String::from(
        "<h3>In-loop step against the in-process step (same N, n_s, this machine)</h3>",
    );
    o += &table(
        &[
            "in-loop parts p50 sum, µs",
            "minus 5 clock reads, µs",
            "in-process median (p10–p90), µs",
            "ratio",
        ],
        &body,
    );
    o += &note(
        "The in-process figure is timed as `mannhil bench --scaling` and the criterion bench do (warm cache, no clock read between parts), when this page was written. A ratio well above 1 is a cold cache or the loop's own overhead, not the MANN.",
    );
    o
}
