//! What the parent saw go wrong in a run, typed: each issue is a value while
//! the run is collected, and becomes a line of `report.json` `errors` only at
//! the edge.

use std::path::PathBuf;
use std::time::Duration;

/// One thing the parent saw go wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunIssue {
    /// `resources.csv` could not be written; the log stopped there.
    #[error("resources.csv: {0}")]
    ResourceLog(String),
    /// A child of ours ended by a signal rather than an exit code.
    #[error("{process} process ended by {status}")]
    EndedBySignal {
        /// `plant` or `controller`.
        process: &'static str,
        /// The wait status, as the OS says it.
        status: String,
    },
    /// The user's plant command failed.
    #[error("the plant process (`{cmd}`) {how}; the end of its output ({}): {tail}", log.display())]
    PlantCommandFailed {
        /// The command line.
        cmd: String,
        /// Its exit code, if it exited (2: it refused its input).
        code: Option<i32>,
        /// How it ended, in words.
        how: String,
        /// Its log file.
        log: PathBuf,
        /// The last lines of that log, joined.
        tail: String,
    },
    /// One process ended and its peer did not follow within the grace period.
    #[error("a process outlived its peer by {0:?} and was killed")]
    OutlivedPeer(Duration),
    /// The run passed its time limit.
    #[error("the run exceeded its time limit of {0:?} and was killed")]
    TimeLimit(Duration),
    /// A result file was not written.
    #[error("{} is missing ({why}): that process ended before writing it", path.display())]
    ResultMissing {
        /// The file.
        path: PathBuf,
        /// The error reading it.
        why: String,
    },
    /// A result file does not parse.
    #[error("{} is unreadable: {why}", path.display())]
    ResultUnreadable {
        /// The file.
        path: PathBuf,
        /// The parse error.
        why: String,
    },
    /// A signal stopped the run.
    #[error("{}", crate::signals::interrupted())]
    Interrupted,
    /// The report was rebuilt after the parent died (`mannhil report`).
    #[error("{}", super::recover::RECOVERED_NOTE)]
    Recovered,
    /// A process reported a failure in its result file.
    #[error("{side}: {error}")]
    Side {
        /// `plant` or `controller`.
        side: &'static str,
        /// Its error, as it wrote it.
        error: String,
    },
}

impl RunIssue {
    /// Whether it says the plant refused its input (its command exited with 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, RunIssue::PlantCommandFailed { code: Some(2), .. })
    }
}

/// The issues as `report.json` keeps them: one line each, in order.
pub fn issue_lines(issues: &[RunIssue]) -> Vec<String> {
    issues.iter().map(RunIssue::to_string).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_issue_reads_as_the_line_report_json_keeps() {
        let issues = [
            RunIssue::TimeLimit(Duration::from_secs(3)),
            RunIssue::Side {
                side: "plant",
                error: "gone".into(),
            },
            RunIssue::ResultMissing {
                path: "/r/plant.json".into(),
                why: "No such file".into(),
            },
        ];
        assert_eq!(
            issue_lines(&issues),
            [
                "the run exceeded its time limit of 3s and was killed",
                "plant: gone",
                "/r/plant.json is missing (No such file): that process ended before writing it",
            ]
        );
    }
}
