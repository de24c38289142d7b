//! The run page's weakly-hard table: the most misses and lost states in
//! any window of K ticks, beside the run's totals and longest streaks.

use serde_json::Value;

use super::page::{note, table};
use crate::run::{WINDOWS, WeaklyHard, WindowProfile};

/// The table of `deadline.weakly_hard`; empty for a report without one.
pub fn weakly_hard_html(deadline: &Value) -> String {
    let Some(wh) = deadline
        .get("weakly_hard")
        .and_then(|v| serde_json::from_value::<WeaklyHard>(v.clone()).ok())
    else {
        return String::new();
    };
    let windows: Vec<String> = WINDOWS.iter().map(|k| format!("in any {k}")).collect();
    let mut head = vec!["most … ticks"];
    head.extend(windows.iter().map(String::as_str));
    head.extend(["in the run", "longest streak"]);
    let mut rows = vec![row("misses", &wh.misses)];
    match &wh.lost_states {
        Some(lost) => rows.push(row("lost states", lost)),
        None => rows.push(vec!["lost states".into(), "not known".into()]),
    }
    let what = "Weakly-hard profile: at most m of any K consecutive ticks (docs/timing.md).";
    note(what) + &table(&head, &rows)
}

/// One table row: `name`, the most in each window, the total and the streak.
fn row(name: &str, p: &WindowProfile) -> Vec<String> {
    let mut cells = vec![name.to_string()];
    cells.extend(WINDOWS.iter().map(|&k| {
        p.most_in(k)
            .map_or_else(|| "–".to_string(), |m| m.to_string())
    }));
    cells.extend([p.in_run.to_string(), p.longest_streak.to_string()]);
    cells
}
