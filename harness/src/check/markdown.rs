//! The verdicts of a check as Markdown, e.g. for `$GITHUB_STEP_SUMMARY`.

use std::fmt::Write as _;

use super::{BudgetVerdict, ScenarioOutcome};

fn metric(outcome: &ScenarioOutcome, key: &str) -> String {
    outcome
        .gates
        .iter()
        .find(|g| g.key == key)
        .filter(|g| g.measured())
        .map_or_else(|| "–".into(), |g| format!("{:.0}", g.actual))
}

/// A table with one row per scenario (verdict, steps, misses by kind, compute
/// p99.9, round-trip p99), then what each failing scenario exceeded.
pub fn markdown_summary(outcomes: &[ScenarioOutcome]) -> String {
    let mut s = String::from("## mannhil check\n\n");
    let passed = outcomes
        .iter()
        .filter(|o| matches!(o.verdict, BudgetVerdict::Passed))
        .count();
    let _ = writeln!(
        s,
        "{passed} of {} scenarios within budget.\n",
        outcomes.len()
    );
    s.push_str("| scenario | result | steps | misses | unexplained | stall | compute on CPU p99.9 (ns) | compute p99.9 (ns) | round trip p99 (ns) | run dir |\n");
    s.push_str("|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for o in outcomes {
        let steps = o
            .report
            .as_ref()
            .map_or_else(|| "–".into(), |r| r.steps.to_string());
        let _ = writeln!(
            s,
            "| {} | {} | {steps} | {} | {} | {} | {} | {} | {} | `{}` |",
            o.name,
            o.word(),
            metric(o, "misses"),
            metric(o, "unexplained_misses"),
            metric(o, "stall_misses"),
            metric(o, "compute_cpu_p999_ns"),
            metric(o, "compute_p999_ns"),
            metric(o, "round_trip_p99_ns"),
            o.out.display()
        );
    }
    for o in outcomes {
        let lines: Vec<String> = match &o.verdict {
            BudgetVerdict::Passed => continue,
            BudgetVerdict::OverBudget(why) => {
                why.iter().map(|w| format!("- over budget: {w}")).collect()
            }
            BudgetVerdict::RunFailed(why) => vec![format!("- run failed: {why}")],
            BudgetVerdict::HarnessFailed(why) => vec![format!("- harness failure: {why}")],
        };
        let _ = writeln!(s, "\n### {} ({})\n\n{}", o.name, o.word(), lines.join("\n"));
    }
    s.push_str("\nStall misses are counted when a process saw itself kept from its core (the hypervisor, another task, a stop) for at least as long as the control was late; they are gated only where a scenario's `[budget]` says so.\n");
    s
}
