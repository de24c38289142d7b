//! The pages of a `bench` sweep (every row beside its group's floor, linked
//! to the row's own page) and of a `check` (each scenario's budget lines,
//! linked to the scenario's page), and the `check.json` the latter reads.

use std::path::Path;

use serde_json::{Value, json};

use super::data::{RunDir, json_in};
use super::page::{Page, escape, figure, key_values, note, table, verdict};
use super::percentile::{hist_table, percentile_chart, summary_points, us};
use crate::check::{BudgetVerdict, ScenarioOutcome};

fn f(v: Option<&Value>) -> f64 {
    v.and_then(Value::as_f64).unwrap_or(f64::NAN)
}

fn link(dir: &Path, base: &Path) -> String {
    let rel = dir.strip_prefix(base).unwrap_or(dir);
    let href = rel.join("report.html");
    format!(
        r#"<a href="{}">{}</a>"#,
        escape(&href.display().to_string()),
        escape(&rel.display().to_string())
    )
}

/// A row's flags (`bench.json` `rows[].flags`), comma-separated.
fn flags(r: &Value) -> String {
    let names = r.get("flags").and_then(Value::as_array);
    let names: Vec<&str> = names
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .collect();
    names.join(", ")
}

fn row_cells(r: &Value, base: &Path) -> Vec<String> {
    let dir = r.get("dir").and_then(Value::as_str).unwrap_or("");
    let name = Path::new(dir)
        .file_name()
        .map(Path::new)
        .unwrap_or(Path::new(dir));
    vec![
        escape(r.get("scenario").and_then(Value::as_str).unwrap_or("?")),
        us(f(r.pointer("/round_trip/p50"))),
        us(f(r.pointer("/round_trip/p99"))),
        us(f(r.pointer("/round_trip/p999"))),
        us(f(r.pointer("/round_trip/max"))),
        us(f(r.pointer("/compute/p50"))),
        us(f(r.pointer("/compute/p99"))),
        format!("{}", f(r.get("misses"))),
        format!("{}", f(r.get("unexplained"))),
        format!("{:.0}", f(r.get("steps_per_s"))),
        format!("{:.2}", f(r.get("overhead_p50"))),
        format!("{:.2}", f(r.get("overhead_p99"))),
        escape(&flags(r)),
        link(&base.join(name), base),
    ]
}

fn group_html(g: &Value, base: &Path) -> String {
    let rate = f(g.get("rate_hz"));
    let rows = g
        .get("rows")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let runs: Vec<RunDir> = rows
        .iter()
        .filter_map(|r| {
            let dir = Path::new(r.get("dir")?.as_str()?).file_name()?;
            RunDir::load(&base.join(dir)).ok()
        })
        .collect();
    let dists: Vec<(String, _)> = runs
        .iter()
        .filter_map(|r| Some((r.name(), r.hist("round_trip")?)))
        .collect();
    let mut refs = Vec::new();
    for r in &rows {
        if let Some(s) = r.pointer("/floor/measured/round_trip") {
            let scenario = r.get("scenario").and_then(Value::as_str).unwrap_or("?");
            refs.push((format!("floor of {scenario}"), summary_points(s)));
        }
    }
    for (key, name) in [("iceoryx2", "floor iceoryx2"), ("udp", "floor udp")] {
        if let Some(s) = g.pointer(&format!("/floor/{key}/round_trip")) {
            refs.push((name.to_string(), summary_points(s)));
        }
    }
    let chart = percentile_chart(
        &format!("round trip at {rate} Hz, floor dashed"),
        &dists,
        &refs,
    );
    let mut o = figure(&chart.render(), &hist_table(&dists));
    let body: Vec<Vec<String>> = rows.iter().map(|r| row_cells(r, base)).collect();
    o += &table(
        &[
            "scenario",
            "rt p50",
            "rt p99",
            "rt p99.9",
            "rt max",
            "compute p50",
            "compute p99",
            "misses",
            "unexplained",
            "steps/s",
            "legs/floor p50",
            "legs/floor p99",
            "flags",
            "page",
        ],
        &body,
    );
    o
}

/// The page of a bench directory (`bench.json`).
pub fn bench_page(dir: &Path) -> anyhow::Result<String> {
    let bench = json_in(dir, "bench.json")?.ok_or_else(|| anyhow::anyhow!("no bench.json"))?;
    let mut page = Page::new("mannhil bench", &dir.display().to_string());
    let groups = bench
        .get("groups")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let runs: usize = groups
        .iter()
        .map(|g| g.get("rows").and_then(Value::as_array).map_or(0, Vec::len))
        .sum();
    let mut head = verdict(
        "ok",
        &format!(
            "{runs} runs in {} rate groups, {} s each",
            groups.len(),
            f(bench.get("duration_s"))
        ),
    );
    head += &note(bench.get("overhead").and_then(Value::as_str).unwrap_or(""));
    if let Some(host) = bench.get("host").and_then(Value::as_object) {
        let pairs: Vec<(&str, String)> = host
            .iter()
            .map(|(k, v)| {
                (
                    k.as_str(),
                    v.as_str().map_or_else(|| v.to_string(), str::to_string),
                )
            })
            .collect();
        head += &key_values(&pairs);
    }
    page.section("verdict", "Sweep", &head);
    let mut o = String::new();
    for g in &groups {
        o += &format!("<h3>{} Hz</h3>", f(g.get("rate_hz")));
        o += &group_html(g, dir);
    }
    page.section("latency", "Round trips beside the floor", &o);
    Ok(page.finish())
}

/// Writes `check.json` into `out`: each scenario's verdict and budget lines.
pub fn write_check_json(out: &Path, outcomes: &[ScenarioOutcome]) -> anyhow::Result<()> {
    let scenarios: Vec<Value> = outcomes
        .iter()
        .map(|o| {
            let (passed, text) = match &o.verdict {
                BudgetVerdict::Passed => (true, "within budget".to_string()),
                BudgetVerdict::OverBudget(m) => (false, format!("over budget: {}", m.join("; "))),
                BudgetVerdict::RunFailed(e) => (false, format!("run failed: {e}")),
                BudgetVerdict::HarnessFailed(e) => (false, format!("harness failed: {e}")),
            };
            let gates: Vec<Value> = o
                .gates
                .iter()
                .map(|g| json!({"key": g.key, "actual": g.actual, "limit": g.limit, "exceeded": g.exceeded(), "why": g.why}))
                .collect();
            let name = o.out.file_name().map(|n| n.to_string_lossy().into_owned());
            json!({"name": name, "config": o.config, "passed": passed, "verdict": text, "time_s": o.time.as_secs_f64(), "gates": gates})
        })
        .collect();
    crate::output::write_json(
        &out.join("check.json"),
        &json!({"kind": "check", "scenarios": scenarios}),
    )
}

/// One budget line of a check scenario as table cells: key, value, limit,
/// whether it was exceeded, and why it is gated.
fn gate_cells(g: &Value) -> Vec<String> {
    vec![
        escape(g["key"].as_str().unwrap_or("")),
        format!("{}", f(g.get("actual"))),
        g.get("limit")
            .and_then(Value::as_f64)
            .map_or("not gated".into(), |l| l.to_string()),
        if g["exceeded"] == json!(true) {
            "OVER".into()
        } else {
            "ok".into()
        },
        escape(g["why"].as_str().unwrap_or("")),
    ]
}

/// One scenario of a check page: its heading linked to its own page, its
/// verdict and its budget lines.
fn scenario_html(s: &Value, dir: &Path) -> String {
    let name = s.get("name").and_then(Value::as_str).unwrap_or("?");
    let ok = s["passed"] == json!(true);
    let mut o = format!("<h3>{} · {}</h3>", escape(name), link(&dir.join(name), dir));
    o += &verdict(
        if ok { "ok" } else { "bad" },
        s["verdict"].as_str().unwrap_or(""),
    );
    let gates = s
        .get("gates")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let body: Vec<Vec<String>> = gates.iter().map(gate_cells).collect();
    o += &table(&["budget key", "value", "limit", "", "why"], &body);
    o
}

/// The page of a check directory (`check.json`).
pub fn check_page(dir: &Path) -> anyhow::Result<String> {
    let check = json_in(dir, "check.json")?.ok_or_else(|| anyhow::anyhow!("no check.json"))?;
    let scenarios = check
        .get("scenarios")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let passed = scenarios
        .iter()
        .filter(|s| s["passed"] == json!(true))
        .count();
    let mut page = Page::new("mannhil check", &dir.display().to_string());
    let class = if passed == scenarios.len() {
        "ok"
    } else {
        "bad"
    };
    page.section(
        "verdict",
        "BudgetVerdict",
        &verdict(
            class,
            &format!("{passed} of {} scenarios within budget", scenarios.len()),
        ),
    );
    let mut o = String::new();
    for s in &scenarios {
        o += &scenario_html(s, dir);
    }
    page.section("budget", "Scenarios and their budget lines", &o);
    Ok(page.finish())
}
