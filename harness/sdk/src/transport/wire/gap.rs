//! A pause in a state's two gap fields: `wake_gap_us` and `max_gap_ns`
//! carry the kind of the pause (docs/protocol.md §4) in their two top bits.

use super::StateMsg;
use crate::usage::{Pause, PauseKind};

/// The kind of a pause as the two top bits of a gap field: 0 untold, 1 the
/// hypervisor, 2 another task (preempted), 3 blocked (stopped in a wait).
pub fn kind_code(kind: PauseKind) -> u64 {
    match kind {
        PauseKind::Untold => 0,
        PauseKind::Hypervisor => 1,
        PauseKind::Preempted => 2,
        PauseKind::Blocked => 3,
    }
}

/// The kind a gap field's two top bits name.
fn kind_of_code(code: u64) -> PauseKind {
    match code & 3 {
        1 => PauseKind::Hypervisor,
        2 => PauseKind::Preempted,
        3 => PauseKind::Blocked,
        _ => PauseKind::Untold,
    }
}

/// Bits of `wake_gap_us` that hold the µs.
pub const WAKE_GAP_US_MAX: u64 = (1 << 30) - 1;
/// Where the kind starts in `wake_gap_us`.
pub const WAKE_GAP_KIND_SHIFT: u32 = 30;
/// Bits of `max_gap_ns` that hold the ns.
pub const WAIT_GAP_NS_MAX: u64 = (1 << 62) - 1;
/// Where the kind starts in `max_gap_ns`.
pub const WAIT_GAP_KIND_SHIFT: u32 = 62;

impl StateMsg {
    /// Sets `wake_gap_us` to `pause` (µs, saturating, and its kind).
    #[inline]
    pub fn set_wake_gap(&mut self, pause: Pause) {
        let us = (pause.ns / 1_000).min(WAKE_GAP_US_MAX);
        self.wake_gap_us = (us | kind_code(pause.kind) << WAKE_GAP_KIND_SHIFT) as u32;
    }

    /// The pause `wake_gap_us` carries (ns at µs resolution).
    #[inline]
    pub fn wake_gap(&self) -> Pause {
        let field = u64::from(self.wake_gap_us);
        Pause {
            ns: (field & WAKE_GAP_US_MAX) * 1_000,
            kind: kind_of_code(field >> WAKE_GAP_KIND_SHIFT),
        }
    }

    /// Sets `max_gap_ns` to `pause` (ns, saturating, and its kind).
    #[inline]
    pub fn set_wait_gap(&mut self, pause: Pause) {
        self.max_gap_ns =
            pause.ns.min(WAIT_GAP_NS_MAX) | kind_code(pause.kind) << WAIT_GAP_KIND_SHIFT;
    }

    /// The pause `max_gap_ns` carries: the plant's longest in its waits.
    #[inline]
    pub fn wait_gap(&self) -> Pause {
        Pause {
            ns: self.max_gap_ns & WAIT_GAP_NS_MAX,
            kind: kind_of_code(self.max_gap_ns >> WAIT_GAP_KIND_SHIFT),
        }
    }
}
