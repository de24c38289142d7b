//! What each child process leaves in the run directory for the parent to
//! merge: `plant.json` and `controller.json`.

use serde::{Deserialize, Serialize};

use super::DeadlineSummary;
use super::latency::{LatencySummary, PerRow};
use crate::realtime::Granted;
use crate::transport::SeqCounts;
use mannhil_sdk::plant::Hold;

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

/// How a process's part of the run ended; the one serde name of each
/// ending is used in `plant.json`, `controller.json` and `report.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Ending {
    /// Every tick ran.
    Complete,
    /// A signal (SIGINT, SIGTERM, SIGHUP) stopped it.
    Interrupted,
    /// `run.abort_after_misses` consecutive misses.
    Aborted,
    /// The loop could not keep `run.rate_hz`: the plant skipped every tick
    /// for a peer time-out.
    Overloaded,
    /// The closed loop diverged (docs/model.md §3) and the controller ended the run.
    Diverged,
    /// The plant sent a non-finite value.
    NonFinite,
    /// The other process vanished.
    PeerLost,
    /// The plant model failed a step (an FMU's `Discard`, `Error` or `Fatal`).
    PlantFailed,
    /// The other process lives but stopped answering.
    PeerHung,
    /// No external plant offered the run in time: the user's plant did not
    /// come (for the built-in plant that is the harness's [`Ending::SetupFailed`]).
    NoPlant,
    /// The other side broke the wire protocol (docs/protocol.md).
    ProtocolViolation,
    /// An iceoryx2 send or receive failed.
    TransportFailed,
    /// The process could not set itself up (pinning, services, handshake).
    SetupFailed,
}

/// What the exit code of a run says, the same for `run`, `check` and the
/// child processes (README, "Exit codes").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// 0: the run completed.
    Success,
    /// 1: the run ran but failed: it diverged, aborted, was interrupted, or a
    /// process of the loop died, hung or broke the protocol.
    RunFailed,
    /// 2: the plant refused its input: its command exited with 2, the plant
    /// SDKs' code for a bad option or value.
    BadInput,
    /// 3: the harness could not do its job: the transport or a process's
    /// setup (pinning, services, handshake time-out) failed.
    HarnessFailed,
}

impl Verdict {
    /// The process exit code.
    pub fn code(self) -> u8 {
        match self {
            Verdict::Success => 0,
            Verdict::RunFailed => 1,
            Verdict::BadInput => 2,
            Verdict::HarnessFailed => 3,
        }
    }
}

impl Ending {
    /// The snake_case name (the serde name).
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// The verdict this ending gives a run: the one place endings map to
    /// exit codes.
    pub fn verdict(self) -> Verdict {
        match self {
            Ending::Complete => Verdict::Success,
            Ending::Interrupted
            | Ending::Aborted
            | Ending::Overloaded
            | Ending::Diverged
            | Ending::NonFinite
            | Ending::PeerLost
            | Ending::PeerHung
            | Ending::NoPlant
            | Ending::ProtocolViolation
            | Ending::PlantFailed => Verdict::RunFailed,
            Ending::TransportFailed | Ending::SetupFailed => Verdict::HarnessFailed,
        }
    }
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
    /// The plant's own step (`plant_step`: the RK4 or the FMU's `doStep`).
    #[serde(default)]
    pub plant_step: Option<LatencySummary>,
    /// FMI calls that returned `Warning` (0 for the built-in plant).
    #[serde(default)]
    pub fmu_warnings: u64,
    /// The runs of ticks over which the plant held an older control than
    /// the tick's own (misses and skipped ticks), for `mannhil replay`;
    /// `null` when not logged (an external plant, or a run too long).
    #[serde(default)]
    pub holds: Option<Vec<Hold>>,
}

impl PlantResult {
    /// The result of a plant that could not start its loop.
    pub fn failed(error: super::error::LoopError) -> PlantResult {
        PlantResult {
            process: ProcessInfo::current(0, &Default::default()),
            ending: error.ending(),
            ticks: 0,
            misses: 0,
            late_discarded: 0,
            skipped: 0,
            max_gap_ns: 0,
            control_seq: SeqCounts::default(),
            error: Some(error.to_string()),
            plant_step: None,
            fmu_warnings: 0,
            holds: None,
        }
    }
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
    /// The docs/files.md latency summaries, one per row.
    pub latency_ns: PerRow<LatencySummary>,
    /// State sequence numbers as received.
    pub state_seq: SeqCounts,
    /// The longest scheduling gap the controller saw while waiting, ns.
    pub max_gap_ns: u64,
    /// Waits interrupted by a gap of at least the stall threshold.
    pub stalls: u64,
    /// The cost of one clock read, ns (p50, p99), included once in every part timing.
    pub clock_read_ns: (u64, u64),
    /// The controller's probes and their cost.
    #[serde(default)]
    pub probes: super::ProbeCost,
    /// Records the controller sent (or tried to) on the recording stream;
    /// absent with `run.record = false`.
    #[serde(default)]
    pub records_sent: Option<u64>,
    /// What the plant said about itself in the handshake.
    #[serde(default)]
    pub plant_offer: Option<super::offer::PlantOffer>,
    /// Controls the plant reported never seeing (ring overflows), as its
    /// last state said.
    #[serde(default)]
    pub controls_lost_at_plant: Option<u64>,
    /// The controller's clock against the plant's (docs/timing.md): on one
    /// host near zero; across hosts what the one-way rows are corrected by.
    #[serde(default)]
    pub clock_offset: Option<super::ClockOffsetSummary>,
    /// What carried the states and controls.
    #[serde(default)]
    pub transport: Option<crate::config::TransportKind>,
    /// What went wrong, when the ending is not `complete`.
    pub error: Option<String>,
}

impl ControllerResult {
    /// The result of a controller that could not start its loop.
    pub fn failed(error: super::error::LoopError) -> ControllerResult {
        ControllerResult {
            process: ProcessInfo::current(0, &Default::default()),
            ending: error.ending(),
            steps: 0,
            loop_ns: 0,
            deadline: super::DeadlineMonitor::new(0, 0).summary(0, 0),
            latency_ns: super::LatencySet::new().summaries(),
            state_seq: SeqCounts::default(),
            max_gap_ns: 0,
            stalls: 0,
            clock_read_ns: (0, 0),
            probes: super::ProbeCost::default(),
            records_sent: None,
            plant_offer: None,
            controls_lost_at_plant: None,
            clock_offset: None,
            transport: None,
            error: Some(error.to_string()),
        }
    }
}
