//! What the deadline monitor keeps: each miss as an event, and the report's
//! deadline section with its counts by cause and by stall kind.

use mannhil_sdk::usage::{PauseKind, PerPause};
use serde::{Deserialize, Serialize};

use super::{MissCause, PerCause, WeaklyHard};

/// One missed deadline, as kept among the worst events.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MissEvent {
    /// Tick number.
    pub tick: u64,
    /// The attributed cause.
    pub cause: MissCause,
    /// The pause that explains it, by kind; `None`: no pause does.
    pub stall: Option<PauseKind>,
    /// How late the control was past the deadline, ns: from its arrival when
    /// known, else from its publication (0 when it was published in time but
    /// arrived late), or the whole deadline window when no control came.
    pub late_ns: u64,
    /// Plant wake-up lateness, ns.
    pub wake_late_ns: u64,
    /// State delivery, ns.
    pub state_ns: u64,
    /// Controller compute, ns.
    pub compute_ns: u64,
    /// The largest scheduling gap seen during the tick, ns.
    pub max_gap_ns: u64,
}

impl MissEvent {
    /// `, a stall (kind)` when a pause explains it, else empty.
    pub fn stall_note(&self) -> String {
        self.stall
            .map(|k| format!(", a stall ({})", k.name()))
            .unwrap_or_default()
    }
}

/// How many of the worst misses a report keeps.
pub const WORST_KEPT: usize = 10;

/// The deadline section of a report (docs/files.md `deadline` plus attribution).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeadlineSummary {
    /// Ticks whose control reached the plant by the deadline.
    pub met: u64,
    /// Ticks whose control was not at the plant by the deadline.
    pub misses: u64,
    /// The longest run of consecutive misses.
    pub max_streak: u64,
    /// Steps whose step total exceeded the controller's budget.
    pub overruns: u64,
    /// Late controls the plant discarded.
    pub late_discarded: u64,
    /// Misses by cause.
    pub by_cause: PerCause<u64>,
    /// Misses a pause of a process (a stall) explains.
    pub explained_by_stall: u64,
    /// The explained misses by what the pause was: the hypervisor, another
    /// task, a stop, or untold.
    pub stall_kinds: PerPause<u64>,
    /// Misses no stall explains: the harness's, the controller's or the
    /// plant's own.
    pub unexplained: u64,
    /// The unexplained misses by cause.
    pub unexplained_by_cause: PerCause<u64>,
    /// The worst misses, latest-first by lateness.
    pub worst: Vec<MissEvent>,
    /// The most misses and lost states in any window of K ticks.
    #[serde(default)]
    pub weakly_hard: WeaklyHard,
}

impl DeadlineSummary {
    /// The explained misses by pause kind, as `hypervisor n, preempted n`
    /// (the non-zero ones), or `none`.
    pub fn stall_text(&self) -> String {
        nonzero_text(self.stall_kinds.iter().map(|(k, n)| (k.name(), *n)))
    }

    /// The non-zero causes as `cause n, cause n`, or `none`.
    pub fn causes_text(&self) -> String {
        nonzero_text(self.by_cause.iter().map(|(c, n)| (c.name(), *n)))
    }
}

/// The non-zero `(name, count)`s as `name n, name n`, or `none`.
fn nonzero_text<'a>(counts: impl Iterator<Item = (&'a str, u64)>) -> String {
    let parts: Vec<String> = counts
        .filter(|(_, n)| *n > 0)
        .map(|(name, n)| format!("{name} {n}"))
        .collect();
    if parts.is_empty() {
        "none".to_string()
    } else {
        parts.join(", ")
    }
}
