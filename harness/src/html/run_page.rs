//! The page of one run or simulate directory: verdict, config and host,
//! latency distributions, the probe effect, then the timeline and the
//! adaptive law (in their own modules).

use std::path::Path;

use serde_json::Value;

use super::data::{DirKind, RunDir, json_in};
use super::law::{adaptive_section, trajectory_section};
use super::memory::memory_section;
use super::page::{Page, escape, figure, key_values, note, verdict};
use super::percentile::{hist_table, percentile_chart, summary_points};
use super::probe_section::probe_html;
use super::timeline::timeline_section;
use super::timing_cost::timing_cost_section;
use super::weakly_hard::weakly_hard_html;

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
    if run.kind == DirKind::Run {
        page.section("cost", "Timing's cost", &timing_cost_section(run));
    }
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
        num(deadline.get("explained_by_stall")),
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
        o += &weakly_hard_html(&deadline);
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
    let groups: [(&str, &[&str], bool); 5] = [
        ("round trip", &["round_trip"], true),
        (
            "controller compute and step",
            &["compute", "compute_cpu", "step_total"],
            false,
        ),
        (
            "receipt → publish, part by part",
            &[
                "receipt_checks",
                "hedge_observe",
                "mem_read",
                "forward",
                "publish",
            ],
            false,
        ),
        (
            "MANN updates after the publish",
            &["mem_write", "nn_grad"],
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
