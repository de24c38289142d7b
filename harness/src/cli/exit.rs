//! Errors of a subcommand, each carrying the exit code it maps to.

use std::process::ExitCode;

/// A failed subcommand: what went wrong and which exit code says so.
#[derive(Debug)]
pub struct CliError {
    code: u8,
    error: anyhow::Error,
}

impl CliError {
    /// Bad input: a config key, a file, an argument (exit code 2).
    pub fn input(error: impl Into<anyhow::Error>) -> CliError {
        CliError {
            code: 2,
            error: error.into(),
        }
    }

    /// The run itself failed, e.g. it diverged or a budget was exceeded (exit code 1).
    pub fn failed(error: impl Into<anyhow::Error>) -> CliError {
        CliError {
            code: 1,
            error: error.into(),
        }
    }

    /// The harness could not do its job: I/O, processes, IPC (exit code 3).
    pub fn harness(error: impl Into<anyhow::Error>) -> CliError {
        CliError {
            code: 3,
            error: error.into(),
        }
    }

    /// An error with the exit code of a run's verdict (1 or 3).
    pub fn with_code(code: u8, error: impl Into<anyhow::Error>) -> CliError {
        CliError {
            code,
            error: error.into(),
        }
    }

    /// Prints the error chain to stderr and returns the exit code.
    pub fn report(&self) -> ExitCode {
        eprintln!("error: {:#}", self.error);
        ExitCode::from(self.code)
    }
}
