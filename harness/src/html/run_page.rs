//! The page of one run or simulate directory: verdict, config and host,
//! latency distributions, the probe effect, then the timeline and the
//! adaptive law (in their own modules).

use std::path::Path;

use serde_json::Value;

use super::data::{DirKind, RunDir, json_in};
use super::law::{adaptive_section, trajectory_section};
use super::memory::memory_section;
use super::page::{Page, escape, figure, key_values, note, quantile_table, table, verdict};
use super::percentile::{hist_table, percentile_chart, summary_points, us};
use super::timeline::timeline_section;
use crate::bench::{ScalingGrid, run_scaling};

/// The whole page of `run`.
pub fn run_page(run: &RunDir) -> String {
    let kind = if run.kind == DirKind::Run {
        "run"
    } else {
        "simulate"
    };
    let mut page = Page::new(
        &format!("mannhil {kind} · {}", run.name()),
        &run.path.display().to_string(),
    );
    page.section("verdict", "Verdict", &verdict_html(run));
    page.section("config", "Config and host", &config_html(run));
    if run.kind == DirKind::Run {
        page.section("latency", "Latency distributions", &latency_html(run));
        page.section("timeline", "Per-tick timeline", &timeline_section(run));
        page.section("probe", "Probe effect", &probe_html(run));
        page.section("memory", "Memory over the run", &memory_section(run));
    }
    page.section("trajectory", "Trajectory", &trajectory_section(run));
    page.section("adaptive", "Adaptive law health", &adaptive_section(run));
    page.finish()
}

fn num(v: Option<&Value>) -> f64 {
    v.and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// The deadline line: misses by cause, explained or not.
pub fn misses_text(deadline: &Value) -> String {
    let causes: Vec<String> = deadline
        .get("by_cause")
        .and_then(Value::as_object)
        .map(|m| {
            m.iter()
                .filter(|(_, n)| n.as_u64().unwrap_or(0) > 0)
                .map(|(c, n)| format!("{c} {n}"))
                .collect()
        })
        .unwrap_or_default();
    format!(
        "{} misses ({}); host stalls explain {}, unexplained {}; longest streak {}",
        num(deadline.get("misses")),
        if causes.is_empty() {
            "none".into()
        } else {
            causes.join(", ")
        },
        num(deadline.get("explained_by_host_stall")),
        num(deadline.get("unexplained")),
        num(deadline.get("max_streak")),
    )
}

/// The check verdict of this directory, when a `check.json` above lists it.
fn budget_line(dir: &Path) -> Option<(bool, String)> {
    let check = json_in(dir.parent()?, "check.json").ok()??;
    let name = dir.file_name()?.to_string_lossy().into_owned();
    let s = check
        .get("scenarios")?
        .as_array()?
        .iter()
        .find(|s| s.get("name").and_then(Value::as_str) == Some(name.as_str()))?;
    let passed = s.get("passed")?.as_bool()?;
    let text = s.get("verdict")?.as_str()?.to_string();
    Some((passed, format!("budget: {text}")))
}

fn verdict_html(run: &RunDir) -> String {
    let mut o = String::new();
    if let Some(report) = &run.report {
        let complete = report.get("complete").and_then(Value::as_bool) == Some(true);
        let deadline = report.get("deadline").cloned().unwrap_or(Value::Null);
        let unexplained = num(deadline.get("unexplained"));
        let class = match (complete, unexplained > 0.0) {
            (false, _) => "bad",
            (true, true) => "warn",
            (true, false) => "ok",
        };
        let head = if complete { "complete" } else { "INCOMPLETE" };
        o += &verdict(
            class,
            &format!(
                "{head} · {} steps at {} Hz · {}",
                num(report.get("steps")),
                num(report.get("rate_hz")),
                misses_text(&deadline)
            ),
        );
        if let Some(errors) = report.get("errors").and_then(Value::as_array) {
            for e in errors {
                o += &note(&format!("error: {}", e.as_str().unwrap_or_default()));
            }
        }
    }
    if let Some((passed, line)) = budget_line(&run.path) {
        o += &verdict(if passed { "ok" } else { "bad" }, &line);
    }
    if let Some(m) = &run.metrics {
        let diverged = m.get("diverged").and_then(Value::as_bool) == Some(true);
        if run.report.is_none() {
            o += &verdict(
                if diverged { "bad" } else { "ok" },
                &format!(
                    "offline simulate · {} steps · {}",
                    num(m.get("steps")),
                    if diverged { "DIVERGED" } else { "bounded" }
                ),
            );
        }
        let pairs: Vec<(&str, String)> = m
            .as_object()
            .map(|o| {
                o.iter()
                    .map(|(k, v)| (k.as_str(), v.to_string().replace("null", "–")))
                    .collect()
            })
            .unwrap_or_default();
        o += &key_values(&pairs);
    }
    o
}

fn config_html(run: &RunDir) -> String {
    let mut pairs: Vec<(&str, String)> = Vec::new();
    if let Some(c) = &run.config {
        pairs.push((
            "controller",
            format!(
                "{} N={} n_s={} seed {}",
                c.controller.params.kind,
                c.controller.params.n_hidden,
                c.controller.params.n_s,
                c.controller.options.seed
            ),
        ));
        pairs.push((
            "run",
            format!(
                "{} Hz × {} s, {} clock, {} wait",
                c.run.rate_hz, c.run.duration_s, c.run.clock, c.run.wait
            ),
        ));
    }
    if let Some(host) = run.at("/host").and_then(Value::as_object) {
        for (k, v) in host {
            let text = v.as_str().map_or_else(|| v.to_string(), str::to_string);
            pairs.push((k.as_str(), text));
        }
    }
    if let Some(p) = run.at("/processes").and_then(Value::as_object) {
        for (k, v) in p {
            pairs.push((
                k.as_str(),
                format!(
                    "pid {} on core {}, {}, mlockall {}",
                    v["pid"], v["core"], v["scheduler"], v["mlockall"]
                ),
            ));
        }
    }
    let mut o = format!(r#"<div class="cols"><div>{}</div>"#, key_values(&pairs));
    if let Some(text) = &run.config_text {
        o += &format!("<div><pre>{}</pre></div>", escape(text));
    }
    o + "</div>"
}

/// The run-path floor a bench row's ratios divided by (its quietest repeat), if any.
pub fn bench_floor(dir: &Path) -> Option<Value> {
    let bench = json_in(dir.parent()?, "bench.json").ok()??;
    let name = dir.file_name()?.to_string_lossy().into_owned();
    let groups = bench.get("groups")?.as_array()?;
    let mut rows = groups
        .iter()
        .filter_map(|g| g.get("rows")?.as_array())
        .flatten();
    let mine = rows.find(|r| {
        r.get("dir")
            .and_then(Value::as_str)
            .is_some_and(|d| d.ends_with(&name))
    })?;
    mine.pointer("/floor/measured/round_trip").cloned()
}

fn latency_html(run: &RunDir) -> String {
    let mut o = String::from("<div class=\"figs\">");
    let floor = bench_floor(&run.path)
        .map(|f| {
            vec![(
                "run-path floor (the ratios' quietest repeat)".to_string(),
                summary_points(&f),
            )]
        })
        .unwrap_or_default();
    let groups: [(&str, &[&str], bool); 4] = [
        ("round trip", &["round_trip"], true),
        (
            "controller compute and step",
            &["compute", "compute_cpu", "step_total"],
            false,
        ),
        (
            "MANN parts",
            &["mem_read", "forward", "mem_write", "nn_grad"],
            false,
        ),
        (
            "transport and wake-up",
            &["state_one_way", "wake_jitter"],
            false,
        ),
    ];
    for (title, rows, with_floor) in groups {
        let dists: Vec<(String, _)> = rows
            .iter()
            .filter_map(|r| Some((r.to_string(), run.hist(r)?)))
            .collect();
        if dists.is_empty() {
            continue;
        }
        let refs = if with_floor { &floor[..] } else { &[] };
        let chart = percentile_chart(title, &dists, refs);
        o += &figure(&chart.render(), &hist_table(&dists));
    }
    o += "</div>";
    if floor.is_empty() {
        o += &note(
            "No bench floor for this run (a `mannhil bench` row directory shows the run-path floor its ratios divide by dashed).",
        );
    }
    o
}

/// About how long the in-process measurement of a run page may take, ns.
const IN_PROCESS_BUDGET_NS: f64 = 1e9;

/// The in-process step of the same controller size on this machine, ns
/// (median, p10, p90): 201 batches of 32 steps, fewer and smaller for a
/// controller so slow that those would take more than about a second.
fn in_process_step_ns(run: &RunDir) -> Option<(f64, f64, f64)> {
    let c = run.config.as_ref()?;
    let kind = c.controller.params.kind.to_string();
    let grid = |repetitions, batch| ScalingGrid {
        hidden: vec![c.controller.params.n_hidden],
        slots: vec![c.controller.params.n_s.max(1)],
        repetitions,
        batch,
    };
    let measure = |g: &ScalingGrid| {
        let points = run_scaling(g, || ()).ok()?;
        let p = points.iter().find(|p| p.controller == kind)?;
        Some((p.median_ns, p.p10_ns, p.p90_ns))
    };
    let (estimate, _, _) = measure(&grid(1, 1))?;
    // Warm-up is 10 batches, then `repetitions` batches.
    let steps = (IN_PROCESS_BUDGET_NS / estimate.max(1.0)) as usize;
    let batch = (steps / 211).clamp(1, 32);
    let repetitions = (steps / batch).saturating_sub(10).clamp(3, 201);
    measure(&grid(repetitions, batch))
}

fn probe_html(run: &RunDir) -> String {
    let mut o = String::new();
    let clock = run.at("/clock_read_ns").and_then(Value::as_array);
    let clock_p50 = clock.and_then(|c| c.first()).and_then(Value::as_f64);
    if let Some(c) = clock {
        o += &note(&format!(
            "One CLOCK_MONOTONIC read costs {} ns (p50) / {} ns (p99), measured at start-up; every part timing includes one.",
            c.first().map_or("–".into(), Value::to_string),
            c.get(1).map_or("–".into(), Value::to_string)
        ));
    }
    let mut rows: Vec<(String, Vec<f64>)> = Vec::new();
    if let Some(t) = &run.ticks {
        for (col, name) in [
            ("probe_ns", "probe: histograms and metrics"),
            ("signals_ns", "adaptive-signal recording"),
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
    o += "<h3>Per tick, ns (instrumentation beside the MANN parts)</h3>";
    o += &quantile_table(&refs, |v| format!("{v:.0}"));
    let parts: f64 = ["mem_read", "forward", "mem_write", "nn_grad"]
        .iter()
        .filter_map(|r| run.hist(r).map(|h| h.value_at_quantile(0.5) as f64))
        .sum();
    let clocks = clock_p50.unwrap_or(0.0) * 5.0;
    if let Some((median, p10, p90)) = in_process_step_ns(run) {
        let body = vec![vec![
            us(parts),
            us(parts - clocks),
            format!("{} ({}–{})", us(median), us(p10), us(p90)),
            format!("{:.2}", (parts - clocks) / median),
        ]];
        o += "<h3>In-loop step against the in-process step (same N, n_s, this machine)</h3>";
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
    }
    o
}
