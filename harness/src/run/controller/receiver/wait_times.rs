//! The times of one wait for a state, and what they say: a plant silent
//! for a peer time-out is gone if its process is, hung after ten of them;
//! a stop signal ends the wait after its grace period.

use std::sync::atomic::{AtomicBool, Ordering};

use super::STOP_GRACE_NS;
use crate::run::error::{LoopError, Peer};
use crate::transport::{ControllerEndpoint, PeerStatus};

/// A plant whose process lives but that sends no state for this many peer
/// time-outs hangs.
const HANG_PEER_TIMEOUTS: u64 = 10;

/// The times of one wait for a state: when it started and since when the
/// plant was silent (both moved past the controller's own pauses), and when
/// it first saw a stop signal.
pub(super) struct WaitTimes {
    pub(super) started: u64,
    silent_since: u64,
    stop_seen: Option<u64>,
}

impl WaitTimes {
    /// A wait that started at `started`.
    #[inline]
    pub(super) fn new(started: u64) -> WaitTimes {
        WaitTimes {
            started,
            silent_since: started,
            stop_seen: None,
        }
    }

    /// Moves the wait's start and the plant's silence past a pause `gap` of
    /// the controller's own that ended at `now`.
    #[inline]
    pub(super) fn skip_pause(&mut self, now: u64, gap: u64) {
        self.started = (self.started + gap).min(now);
        self.silent_since = (self.silent_since + gap).min(now);
    }

    /// After a peer time-out of silence as of `now`, the plant is gone if its
    /// process is, hung after [`HANG_PEER_TIMEOUTS`] of them, else the next
    /// time-out starts; `ticks_done` is the tick the error names.
    #[inline]
    pub(super) fn check_silence(
        &mut self,
        endpoint: &mut ControllerEndpoint,
        now: u64,
        peer_timeout: u64,
        ticks_done: u64,
    ) -> Result<(), LoopError> {
        if now - self.silent_since >= peer_timeout {
            let silent_ms = (now - self.started) as f64 / 1e6;
            let gone = match endpoint.peer_status() {
                PeerStatus::Gone => true,
                // A plant heard from whose publisher is no longer listed
                // closed its ports: a clean exit removes its node.
                PeerStatus::NotSeen => ticks_done > 0,
                PeerStatus::Alive => false,
            };
            if gone {
                return Err(LoopError::PeerGone {
                    peer: Peer::Plant,
                    ticks: ticks_done,
                    silent_ms,
                });
            }
            if now - self.started >= HANG_PEER_TIMEOUTS * peer_timeout {
                return Err(LoopError::PeerHung {
                    peer: Peer::Plant,
                    ticks: ticks_done,
                    silent_ms,
                });
            }
            self.silent_since = now;
        }
        Ok(())
    }

    /// Whether a stop signal has been seen for the grace period as of `now`.
    #[inline]
    pub(super) fn stop_over(&mut self, stop: &AtomicBool, now: u64) -> bool {
        if stop.load(Ordering::Relaxed) {
            let seen = *self.stop_seen.get_or_insert(now);
            if now - seen >= STOP_GRACE_NS {
                return true;
            }
        }
        false
    }
}
