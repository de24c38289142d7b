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

    /// The exit code this error maps to.
    pub fn code(&self) -> u8 {
        self.code
    }

    /// Prints the error chain to stderr and returns the exit code.
    pub fn report(&self) -> ExitCode {
        eprintln!("error: {self}");
        ExitCode::from(self.code)
    }
}

/// The error and its causes, `: `-separated, each cause left out when the
/// text before it already says it (a message that embeds its source).
impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&chain_text(&self.error))
    }
}

fn chain_text(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("cannot read x.toml: {source}")]
    struct Embeds {
        source: std::io::Error,
    }

    #[test]
    fn a_cause_is_said_once() {
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let said = io.to_string();
        let err = CliError::input(Embeds { source: io });
        let text = err.to_string();
        assert_eq!(text.matches(&said).count(), 1, "{text}");
        let err = CliError::input(anyhow::anyhow!("inner").context("outer"));
        assert_eq!(err.to_string(), "outer: inner");
    }
}
