//! What each child process leaves in the run directory for the parent to
//! merge: `plant.json` and `controller.json`.

use serde::{Deserialize, Serialize};

use super::DeadlineSummary;
use crate::realtime::Granted;
use crate::transport::SeqCounts;

/// Where a process ran and what the OS granted it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcessInfo {
    /// Process id.
    pub pid: u32,
    /// The core it pinned itself to.
    pub core: usize,
    /// The CPU it was on when it finished (from the OS).
    pub cpu_at_end: Option<usize>,
    /// The scheduling policy in force, e.g. `SCHED_FIFO`.
    pub scheduler: String,
    /// Whether `mlockall` was granted.
    pub mlockall: bool,
    /// Requests the OS denied, one line each.
    pub warnings: Vec<String>,
}

impl ProcessInfo {
    /// The calling process after pinning to `core` and the grants `granted`.
    pub fn current(core: usize, granted: &Granted) -> ProcessInfo {
        ProcessInfo {
            pid: std::process::id(),
            core,
            cpu_at_end: None,
            scheduler: crate::realtime::current_policy(),
            mlockall: granted.mlockall,
            warnings: granted.warnings.clone(),
        }
    }
}

/// How a process's part of the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// Every tick ran.
    Complete,
    /// Ctrl-C (SIGINT/SIGTERM) stopped it.
    Interrupted,
    /// `run.abort_after_misses` consecutive misses.
    Aborted,
    /// The closed loop diverged (docs/model.md §3) and the controller ended the run.
    Diverged,
    /// The other process vanished.
    PeerLost,
    /// The plant model failed a step (an FMU's `Discard`, `Error` or `Fatal`).
    PlantFailed,
}

/// `plant.json`: the plant's own view of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantResult {
    /// Where it ran.
    pub process: ProcessInfo,
    /// How it ended.
    pub ending: Ending,
    /// Ticks run.
    pub ticks: u64,
    /// Ticks whose control was not there by the deadline.
    pub misses: u64,
    /// Late controls discarded.
    pub late_discarded: u64,
    /// Ticks skipped whole after a stall (`on_stall = "skip"`).
    pub skipped: u64,
    /// The longest scheduling gap the plant saw while waiting, ns.
    pub max_gap_ns: u64,
    /// Control sequence numbers as received.
    pub control_seq: SeqCounts,
    /// What went wrong, when the ending is not `complete`.
    pub error: Option<String>,
    /// The rows timed in the plant process (`plant_step`), by row name.
    #[serde(default)]
    pub latency_ns: serde_json::Map<String, serde_json::Value>,
    /// FMI calls that returned `Warning` (0 for the built-in plant).
    #[serde(default)]
    pub fmu_warnings: u64,
}

/// `controller.json`: the controller's view, which holds every docs/timing.md row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerResult {
    /// Where it ran.
    pub process: ProcessInfo,
    /// How it ended.
    pub ending: Ending,
    /// Steps computed.
    pub steps: u64,
    /// From the first state received to the last, ns: the loop's own wall time.
    pub loop_ns: u64,
    /// Deadline misses, attributed.
    pub deadline: DeadlineSummary,
    /// The docs/files.md latency summaries, by row name.
    pub latency_ns: serde_json::Map<String, serde_json::Value>,
    /// State sequence numbers as received.
    pub state_seq: SeqCounts,
    /// The longest scheduling gap the controller saw while waiting, ns.
    pub max_gap_ns: u64,
    /// Waits interrupted by a gap of at least the stall threshold.
    pub stalls: u64,
    /// The cost of one clock read, ns (p50, p99), included once in every part timing.
    pub clock_read_ns: (u64, u64),
    /// What went wrong, when the ending is not `complete`.
    pub error: Option<String>,
}
