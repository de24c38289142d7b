//! `mannhil conform`: what a simulator author runs before trusting their
//! plant. Each clause of docs/protocol.md is tried on a fresh run of the
//! plant command against a controller that refuses, delays, ends or vanishes
//! on purpose; one line per clause, pass or fail.

mod clauses;
mod session;

pub use clauses::{Clause, Finding, Target};

/// One clause's verdict.
#[derive(Debug, Clone)]
pub struct ConformVerdict {
    /// The clause.
    pub clause: Clause,
    /// What it found.
    pub finding: Finding,
}

impl ConformVerdict {
    /// `PASS name  detail` or `FAIL name  why`.
    pub fn line(&self) -> String {
        match &self.finding {
            Ok(detail) => format!("PASS  {:<28} {detail}", self.clause.name()),
            Err(why) => format!("FAIL  {:<28} {why}", self.clause.name()),
        }
    }
}

/// Runs every clause in order, calling `each` with each verdict as it comes.
pub fn conform(target: &Target<'_>, mut each: impl FnMut(&ConformVerdict)) -> Vec<ConformVerdict> {
    Clause::ALL
        .into_iter()
        .map(|clause| {
            let verdict = ConformVerdict {
                clause,
                finding: clause.check(target),
            };
            each(&verdict);
            verdict
        })
        .collect()
}
