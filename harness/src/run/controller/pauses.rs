//! The controller's recent pauses: stretches of wall time in which it did
//! not run (a gap between two polls, an oversleep, wall time of a step its
//! thread was off the CPU), kept with when they ended. A state that waited in
//! the ring through a pause is excused by it even when the pause happened in
//! an earlier wait or step: after a 5 ms stall the states queued behind it
//! are late because of the stall, not because of the harness.

/// How many recent pauses are kept; only pauses of at least the stall
/// threshold are, so at kHz rates this spans many periods.
pub const PAUSES_KEPT: usize = 16;

use mannhil_sdk::usage::{Pause, PauseKind};

/// One pause: `[end_ns - len_ns, end_ns]`, and why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Kept {
    end_ns: u64,
    len_ns: u64,
    kind: PauseKind,
}

/// A fixed ring of the latest pauses of at least the stall threshold.
#[derive(Debug, Clone)]
pub struct Pauses {
    stall_ns: u64,
    ring: [Kept; PAUSES_KEPT],
    next: usize,
}

impl Pauses {
    /// Keeps pauses of at least `stall_ns`.
    pub fn new(stall_ns: u64) -> Pauses {
        Pauses {
            stall_ns,
            ring: [Kept::default(); PAUSES_KEPT],
            next: 0,
        }
    }

    /// Notes `pause`, which ended at `end_ns` (shorter than the threshold:
    /// ignored).
    pub fn note(&mut self, end_ns: u64, pause: Pause) {
        if pause.ns < self.stall_ns || pause.ns == 0 {
            return;
        }
        self.ring[self.next] = Kept {
            end_ns,
            len_ns: pause.ns,
            kind: pause.kind,
        };
        self.next = (self.next + 1) % PAUSES_KEPT;
    }

    /// Gives the latest pause `kind`, when it was noted untold.
    pub fn tell_last(&mut self, kind: PauseKind) {
        let last = (self.next + PAUSES_KEPT - 1) % PAUSES_KEPT;
        if self.ring[last].kind == PauseKind::Untold {
            self.ring[last].kind = kind;
        }
    }

    /// How much of `[from_ns, to_ns]` the kept pauses cover, ns (0: none),
    /// with the kind of the one that covers most. Pauses never overlap each
    /// other: each is a stretch between two readings of the clock by the one
    /// thread.
    pub fn within(&self, from_ns: u64, to_ns: u64) -> Pause {
        let mut total = 0;
        let mut longest = Pause::default();
        for p in self.ring.iter().filter(|p| p.len_ns > 0) {
            let start = (p.end_ns - p.len_ns).max(from_ns);
            let ns = p.end_ns.min(to_ns).saturating_sub(start);
            total += ns;
            longest = longest.longer(Pause { ns, kind: p.kind });
        }
        Pause {
            ns: total,
            kind: longest.kind,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn untold(ns: u64) -> Pause {
        Pause::untold(ns)
    }

    impl Pauses {
        fn within_ns(&self, from_ns: u64, to_ns: u64) -> u64 {
            self.within(from_ns, to_ns).ns
        }
    }

    const US: u64 = 1_000;

    #[test]
    fn only_the_part_of_a_pause_inside_the_window_counts() {
        let mut p = Pauses::new(50 * US);
        p.note(1_000 * US, untold(40 * US));
        assert_eq!(p.within_ns(0, 10_000 * US), 0, "below the threshold");
        p.note(2_000 * US, untold(500 * US)); // [1500, 2000] µs
        p.note(5_000 * US, untold(60 * US)); // [4940, 5000] µs
        assert_eq!(
            p.within_ns(1_900 * US, 3_000 * US),
            100 * US,
            "the pause's last 100 µs"
        );
        assert_eq!(p.within_ns(2_000 * US, 4_900 * US), 0, "between the two");
        assert_eq!(p.within_ns(1_000 * US, 6_000 * US), 560 * US, "both, whole");
        assert_eq!(p.within_ns(4_990 * US, 6_000 * US), 10 * US);
    }

    #[test]
    fn the_kind_is_that_of_the_pause_covering_most() {
        let mut p = Pauses::new(50 * US);
        let kind = |kind, ns| Pause { ns, kind };
        p.note(1_000 * US, kind(PauseKind::Preempted, 60 * US));
        p.note(2_000 * US, kind(PauseKind::Hypervisor, 500 * US));
        let both = p.within(0, 3_000 * US);
        assert_eq!(both, kind(PauseKind::Hypervisor, 560 * US));
        let first = p.within(0, 1_500 * US);
        assert_eq!(first, kind(PauseKind::Preempted, 60 * US));
    }

    #[test]
    fn a_kind_told_later_fills_only_an_untold_last_pause() {
        let mut p = Pauses::new(50 * US);
        p.note(1_000 * US, untold(100 * US));
        p.tell_last(PauseKind::Preempted);
        assert_eq!(p.within(0, 2_000 * US).kind, PauseKind::Preempted);
        p.tell_last(PauseKind::Hypervisor);
        assert_eq!(
            p.within(0, 2_000 * US).kind,
            PauseKind::Preempted,
            "told once"
        );
    }

    #[test]
    fn the_ring_forgets_the_oldest() {
        let mut p = Pauses::new(1);
        for k in 1..=(PAUSES_KEPT as u64 + 1) {
            p.note(k * 1_000, untold(if k == 1 { 900 } else { 10 }));
        }
        assert_eq!(
            p.within_ns(0, u64::MAX),
            10 * PAUSES_KEPT as u64,
            "the 900 ns pause was overwritten"
        );
    }
}
