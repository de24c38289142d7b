//! `mannhil check`: real-time runs held to the `[budget]` of their scenario
//! config, with the verdicts as JUnit XML and a Markdown summary for CI.
//!
//! A scenario ends in one of three ways ([`BudgetVerdict`]): within budget, over
//! budget (a gate in [`Gate`] exceeded, or the run ended early because the
//! loop diverged or aborted), or a harness failure (the processes could not
//! start, a peer vanished, a result file is missing, the run timed out).

mod budget;
mod consequence;
mod junit;
mod margins;
mod markdown;

use std::path::PathBuf;
use std::time::Duration;

pub use budget::{Gate, evaluate};
pub use consequence::consequence_gates;
pub use junit::write_junit;
pub use margins::Margins;
pub use markdown::markdown_summary;

use crate::run::{RunReport, Verdict as RunVerdict};

/// How one scenario of a check ended.
#[derive(Debug, Clone)]
pub enum BudgetVerdict {
    /// Every gated metric was within its budget.
    Passed,
    /// At least one gate was exceeded; the messages say which, by how much and why.
    OverBudget(Vec<String>),
    /// The run failed or was stopped before its end, so no budget was
    /// judged; the message says how it ended.
    RunFailed(String),
    /// The harness could not run the scenario to the end.
    HarnessFailed(String),
}

/// One checked scenario: what ran, where it wrote, and the verdict.
#[derive(Debug, Clone)]
pub struct ScenarioOutcome {
    /// The scenario's name (the config file's stem).
    pub name: String,
    /// The config file.
    pub config: PathBuf,
    /// Its run directory.
    pub out: PathBuf,
    /// Wall time of the run.
    pub time: Duration,
    /// The run's report, when the harness produced one.
    pub report: Option<RunReport>,
    /// Every metric with its budget (gated or only reported).
    pub gates: Vec<Gate>,
    /// The verdict.
    pub verdict: BudgetVerdict,
}

impl ScenarioOutcome {
    /// Judges a finished run: harness failures first, then an early end of
    /// the loop (diverged, aborted), then the gates.
    pub fn judge(
        name: String,
        config: PathBuf,
        out: PathBuf,
        time: Duration,
        report: RunReport,
        gates: Vec<Gate>,
    ) -> ScenarioOutcome {
        let verdict = match report.verdict() {
            RunVerdict::RunFailed => BudgetVerdict::RunFailed(format!(
                "the run ended early ({}), so no budget was judged: {}",
                ending_text(&report),
                report.errors.join("; ")
            )),
            RunVerdict::BadInput => BudgetVerdict::RunFailed(format!(
                "the plant refused its input, so no budget was judged: {}",
                report.errors.join("; ")
            )),
            RunVerdict::HarnessFailed => BudgetVerdict::HarnessFailed(format!(
                "the run is incomplete ({}): {}",
                ending_text(&report),
                report.errors.join("; ")
            )),
            RunVerdict::Success => {
                let exceeded: Vec<String> = gates
                    .iter()
                    .filter(|g| g.exceeded())
                    .map(Gate::describe)
                    .collect();
                if exceeded.is_empty() {
                    BudgetVerdict::Passed
                } else {
                    BudgetVerdict::OverBudget(exceeded)
                }
            }
        };
        ScenarioOutcome {
            name,
            config,
            out,
            time,
            report: Some(report),
            gates,
            verdict,
        }
    }

    /// The short word for the verdict: `pass`, `FAIL`, `ENDED` or `ERROR`.
    pub fn word(&self) -> &'static str {
        match self.verdict {
            BudgetVerdict::Passed => "pass",
            BudgetVerdict::OverBudget(_) => "FAIL",
            BudgetVerdict::RunFailed(_) => "ENDED",
            BudgetVerdict::HarnessFailed(_) => "ERROR",
        }
    }

    /// The report's summary and every gate, as printed and kept in JUnit's system-out.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{}: {} ({}, {:.1} s)\n",
            self.name,
            self.word(),
            self.out.display(),
            self.time.as_secs_f64()
        );
        if let Some(report) = &self.report {
            s.push_str(&report.summary());
        }
        for gate in &self.gates {
            s.push_str(&format!("  {}\n", gate.describe()));
        }
        match &self.verdict {
            BudgetVerdict::Passed => {}
            BudgetVerdict::OverBudget(why) => why
                .iter()
                .for_each(|w| s.push_str(&format!("  over budget: {w}\n"))),
            BudgetVerdict::RunFailed(why) => s.push_str(&format!("  run failed: {why}\n")),
            BudgetVerdict::HarnessFailed(why) => s.push_str(&format!("  harness failure: {why}\n")),
        }
        s
    }
}

/// How each side ended, e.g. `plant complete, controller diverged`.
fn ending_text(report: &RunReport) -> String {
    use crate::run::PlantSideEnding;
    let plant = match report.ending.plant {
        Some(PlantSideEnding::External) => "external",
        Some(PlantSideEnding::Ended(e)) => e.name(),
        None => "no result",
    };
    let controller = report.ending.controller.map_or("no result", |e| e.name());
    format!("plant {plant}, controller {controller}")
}
