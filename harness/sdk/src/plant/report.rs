//! How a plant's run ended, and what it counted.

use crate::transport::SeqCounts;
use crate::transport::wire::EndCode;

use super::holds::Hold;
use super::info::RunParams;

/// How the plant's side of a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantEnding {
    /// Every tick ran.
    Complete,
    /// The stop flag was set (a signal).
    Interrupted,
    /// `abort_after_misses` consecutive misses.
    Aborted,
    /// The plant skipped every tick for a peer time-out: the loop cannot
    /// keep the rate.
    Overloaded,
    /// The controller ended the run with this code (e.g. diverged).
    ControllerEnded(EndCode),
    /// The simulator's `reset` or `advance` failed.
    SimulatorFailed,
    /// The controller vanished.
    PeerGone,
    /// The controller broke the protocol.
    ProtocolViolation,
    /// An iceoryx2 send or receive failed.
    TransportFailed,
    /// The controller refused the plant's offer.
    Refused,
    /// No controller answered the offer in time, or the services could not be opened.
    SetupFailed,
}

impl PlantEnding {
    /// The code the plant's END state carries.
    pub fn end_code(self) -> EndCode {
        match self {
            PlantEnding::Complete => EndCode::Complete,
            PlantEnding::Interrupted => EndCode::Interrupted,
            PlantEnding::Aborted | PlantEnding::Overloaded | PlantEnding::SimulatorFailed => {
                EndCode::Failed
            }
            PlantEnding::ControllerEnded(code) => code,
            PlantEnding::PeerGone => EndCode::PeerGone,
            PlantEnding::ProtocolViolation => EndCode::ProtocolViolation,
            PlantEnding::TransportFailed | PlantEnding::Refused | PlantEnding::SetupFailed => {
                EndCode::Failed
            }
        }
    }

    /// Whether the END state can (and should) still be sent.
    pub fn sends_end(self) -> bool {
        !matches!(
            self,
            PlantEnding::PeerGone
                | PlantEnding::TransportFailed
                | PlantEnding::Refused
                | PlantEnding::SetupFailed
        )
    }
}

/// What a [`PlantRunner`](super::PlantRunner) did.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantReport {
    /// How it ended.
    pub ending: PlantEnding,
    /// The run's parameters, once the controller accepted.
    pub params: Option<RunParams>,
    /// Ticks run.
    pub ticks: u64,
    /// Ticks whose control was not there by the deadline.
    pub misses: u64,
    /// Late controls discarded.
    pub late_discarded: u64,
    /// Ticks skipped whole after a stall.
    pub skipped: u64,
    /// The longest gap the plant saw while waiting, ns.
    pub max_gap_ns: u64,
    /// Control sequence numbers as received (lost = ring overflows).
    pub control_seq: SeqCounts,
    /// The runs of ticks that held an older control than their own, in
    /// order (`None`: the run was too long to log, [`MAX_LOGGED_TICKS`]).
    ///
    /// [`MAX_LOGGED_TICKS`]: super::holds::MAX_LOGGED_TICKS
    pub holds: Option<Vec<Hold>>,
    /// What went wrong, in words, when the run did not complete.
    pub error: Option<String>,
}

impl PlantReport {
    /// A report of a plant that never got to its loop.
    pub fn failed(ending: PlantEnding, error: String) -> PlantReport {
        PlantReport {
            ending,
            params: None,
            ticks: 0,
            misses: 0,
            late_discarded: 0,
            skipped: 0,
            max_gap_ns: 0,
            control_seq: SeqCounts::default(),
            holds: None,
            error: Some(error),
        }
    }

    /// The exit code a plant process should end with: 0 for a complete run
    /// (or one the controller ended as diverged, which is a result, not a
    /// failure of the plant), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self.ending {
            PlantEnding::Complete | PlantEnding::ControllerEnded(EndCode::Diverged) => 0,
            _ => 1,
        }
    }

    /// One line for the terminal.
    pub fn summary(&self) -> String {
        let mut line = format!(
            "plant: {:?} after {} ticks; misses {}, late discarded {}, skipped {}, controls lost {}, longest wait gap {} µs",
            self.ending,
            self.ticks,
            self.misses,
            self.late_discarded,
            self.skipped,
            self.control_seq.lost,
            self.max_gap_ns / 1000
        );
        if let Some(e) = &self.error {
            line.push_str(": ");
            line.push_str(e);
        }
        line
    }
}
