//! The verdicts of a check as JUnit XML: one test case per scenario.

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};

use super::{BudgetVerdict, ScenarioOutcome};

/// Why the JUnit XML could not be written.
#[derive(Debug, thiserror::Error)]
pub enum JunitError {
    /// quick-junit could not serialise the report.
    #[error("serialising JUnit XML: {0}")]
    Serialize(#[from] quick_junit::SerializeError),
    /// The file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// One `<testsuite name="mannhil check">` with a `<testcase>` per scenario:
/// a `<failure>` when over budget (its message names every exceeded gate, by
/// how much and why), an `<error>` when the harness failed, and the run's
/// summary in `<system-out>`.
pub fn junit_report(outcomes: &[ScenarioOutcome]) -> Report {
    let mut suite = TestSuite::new("mannhil check");
    for outcome in outcomes {
        let status = match &outcome.verdict {
            BudgetVerdict::Passed => TestCaseStatus::success(),
            BudgetVerdict::OverBudget(why) => {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Failure);
                status
                    .set_type("budget exceeded")
                    .set_message(why.join("; "))
                    .set_description(why.join("\n"));
                status
            }
            BudgetVerdict::RunFailed(why) => {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Failure);
                status.set_type("run failed").set_message(why.clone());
                status
            }
            BudgetVerdict::HarnessFailed(why) => {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Error);
                status.set_type("harness failure").set_message(why.clone());
                status
            }
        };
        let mut case = TestCase::new(outcome.name.clone(), status);
        case.set_classname("mannhil.check")
            .set_time(outcome.time)
            .set_system_out(outcome.summary());
        suite.add_test_case(case);
    }
    let mut report = Report::new("mannhil check");
    report.add_test_suite(suite);
    report
}

/// Writes [`junit_report`] of `outcomes` to `path`.
pub fn write_junit(outcomes: &[ScenarioOutcome], path: &std::path::Path) -> Result<(), JunitError> {
    let xml = junit_report(outcomes).to_string()?;
    std::fs::write(path, xml).map_err(|source| JunitError::Write {
        path: path.to_path_buf(),
        source,
    })
}
