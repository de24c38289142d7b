//! The one error type of both loops: what went wrong, with its kind kept, and
//! the single place it maps to an [`Ending`] (and through it to the exit code).

use std::fmt;

use super::results::Ending;
use crate::transport::wire::EndCode;
use crate::transport::{ReceiveError, SendError};

/// The other process of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Peer {
    /// The plant process (built-in or external).
    Plant,
    /// The controller process.
    Controller,
}

impl fmt::Display for Peer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Peer::Plant => "plant",
            Peer::Controller => "controller",
        })
    }
}

/// Why a loop stopped before its last tick.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// The peer's process is gone (it exited or was killed).
    #[error(
        "the {peer} process is gone: nothing from it for {silent_ms:.0} ms {}",
        after(*ticks)
    )]
    PeerGone {
        /// Who.
        peer: Peer,
        /// The ticks handled before it went.
        ticks: u64,
        /// How long it had been silent, ms.
        silent_ms: f64,
    },
    /// The peer's process lives but sends nothing.
    #[error(
        "the {peer} hangs: its process lives but sent nothing for {silent_ms:.0} ms {}",
        after(*ticks)
    )]
    PeerHung {
        /// Who.
        peer: Peer,
        /// The ticks handled before it fell silent.
        ticks: u64,
        /// How long it had been silent, ms.
        silent_ms: f64,
    },
    /// A message broke the protocol; `field` names the offending field.
    #[error("protocol violation by the {peer} in {field}: {detail}")]
    Protocol {
        /// Who.
        peer: Peer,
        /// The message field, e.g. `header.seq`.
        field: &'static str,
        /// What was wrong, with the values.
        detail: String,
    },
    /// The plant sent a NaN or an infinity.
    #[error(
        "the plant sent a non-finite value ({value}) in the state of tick {tick} (field {field})"
    )]
    NonFinite {
        /// The tick.
        tick: u64,
        /// The field, e.g. `x[1]`.
        field: String,
        /// The value.
        value: f64,
    },
    /// The plant ended the run before its last tick with a failure code.
    #[error("the plant ended the run at tick {tick}: {}: {text}", code.name())]
    PlantEnded {
        /// Its END code.
        code: EndCode,
        /// The tick of its END.
        tick: u64,
        /// Its reason in words.
        text: String,
    },
    /// Sending failed.
    #[error("sending failed: {0}")]
    Send(#[from] SendError),
    /// Receiving failed.
    #[error("receiving failed: {0}")]
    Receive(#[from] ReceiveError),
    /// No external plant offered the run within the start-up time-out.
    #[error(
        "no plant offered run {run_id} within {ms} ms (run.startup_timeout_s); a plant built \
         for an older protocol cannot open these services (docs/protocol.md)"
    )]
    NoPlant {
        /// The run it was waited for on.
        run_id: crate::transport::RunId,
        /// How long, ms.
        ms: u64,
    },
    /// Setting the process up failed (pinning, services, handshake).
    #[error("{0:#}")]
    Setup(anyhow::Error),
}

impl LoopError {
    /// The ending this error gives the process's part of the run.
    pub fn ending(&self) -> Ending {
        match self {
            LoopError::PeerGone { .. } => Ending::PeerLost,
            LoopError::PeerHung { .. } => Ending::PeerHung,
            LoopError::Protocol { .. } => Ending::ProtocolViolation,
            LoopError::NonFinite { .. } => Ending::NonFinite,
            LoopError::PlantEnded { code, .. } => match code {
                EndCode::ProtocolViolation => Ending::ProtocolViolation,
                EndCode::PeerGone => Ending::PeerLost,
                EndCode::Diverged => Ending::Diverged,
                _ => Ending::PlantFailed,
            },
            LoopError::Receive(ReceiveError::ProtocolVersion { .. }) => Ending::ProtocolViolation,
            LoopError::Send(_) | LoopError::Receive(_) => Ending::TransportFailed,
            LoopError::NoPlant { .. } => Ending::NoPlant,
            LoopError::Setup(_) => Ending::SetupFailed,
        }
    }

    /// A setup failure from any error.
    pub fn setup(e: impl Into<anyhow::Error>) -> LoopError {
        LoopError::Setup(e.into())
    }
}

/// `after tick N` (the last of `ticks` handled), or `before its first tick`.
fn after(ticks: u64) -> String {
    match ticks.checked_sub(1) {
        Some(last) => format!("after tick {last}"),
        None => "before its first tick".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::results::Verdict;

    #[test]
    fn each_kind_keeps_its_ending_and_exit_code() {
        let gone = LoopError::PeerGone {
            peer: Peer::Plant,
            ticks: 8,
            silent_ms: 200.0,
        };
        assert!(
            gone.to_string().ends_with("for 200 ms after tick 7"),
            "{gone}"
        );
        assert_eq!(gone.ending(), Ending::PeerLost);
        assert!(gone.to_string().contains("plant process is gone"), "{gone}");
        let nan = LoopError::NonFinite {
            tick: 3,
            field: "x[1]".into(),
            value: f64::NAN,
        };
        assert_eq!(nan.ending(), Ending::NonFinite);
        assert_eq!(nan.ending().verdict(), Verdict::RunFailed);
        let protocol = LoopError::Protocol {
            peer: Peer::Plant,
            field: "header.seq",
            detail: "seq 5 where 3 was next".into(),
        };
        assert_eq!(protocol.ending().verdict().code(), 1);
        let setup = LoopError::setup(anyhow::anyhow!("pinning to core 7"));
        assert_eq!(setup.ending().verdict().code(), 3);
        assert!(protocol.to_string().contains("header.seq"));
    }
}
