//! The controller's recent pauses: stretches of wall time in which it did
//! not run (a gap between two polls, an oversleep, wall time of a step its
//! thread was off the CPU), kept with when they ended. A state that waited in
//! the ring through a pause is excused by it even when the pause happened in
//! an earlier wait or step: after a 5 ms stall the states queued behind it
//! are late because of the stall, not because of the harness.

/// How many recent pauses are kept; only pauses of at least the stall
/// threshold are, so at kHz rates this spans many periods.
pub const PAUSES_KEPT: usize = 16;

/// One pause: `[end_ns - len_ns, end_ns]`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Pause {
    end_ns: u64,
    len_ns: u64,
}

/// A fixed ring of the latest pauses of at least the stall threshold.
#[derive(Debug, Clone)]
pub struct Pauses {
    stall_ns: u64,
    ring: [Pause; PAUSES_KEPT],
    next: usize,
}

impl Pauses {
    /// Keeps pauses of at least `stall_ns`.
    pub fn new(stall_ns: u64) -> Pauses {
        Pauses {
            stall_ns,
            ring: [Pause::default(); PAUSES_KEPT],
            next: 0,
        }
    }

    /// Notes a pause of `len_ns` that ended at `end_ns` (shorter than the
    /// threshold: ignored).
    pub fn note(&mut self, end_ns: u64, len_ns: u64) {
        if len_ns < self.stall_ns || len_ns == 0 {
            return;
        }
        self.ring[self.next] = Pause { end_ns, len_ns };
        self.next = (self.next + 1) % PAUSES_KEPT;
    }

    /// How much of `[from_ns, to_ns]` the kept pauses cover, ns (0: none).
    /// Pauses never overlap each other: each is a stretch between two
    /// readings of the clock by the one thread.
    pub fn within(&self, from_ns: u64, to_ns: u64) -> u64 {
        self.ring
            .iter()
            .filter(|p| p.len_ns > 0)
            .map(|p| {
                let start = (p.end_ns - p.len_ns).max(from_ns);
                p.end_ns.min(to_ns).saturating_sub(start)
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const US: u64 = 1_000;

    #[test]
    fn only_the_part_of_a_pause_inside_the_window_counts() {
        let mut p = Pauses::new(50 * US);
        p.note(1_000 * US, 40 * US);
        assert_eq!(p.within(0, 10_000 * US), 0, "below the threshold");
        p.note(2_000 * US, 500 * US); // [1500, 2000] µs
        p.note(5_000 * US, 60 * US); // [4940, 5000] µs
        assert_eq!(
            p.within(1_900 * US, 3_000 * US),
            100 * US,
            "the pause's last 100 µs"
        );
        assert_eq!(p.within(2_000 * US, 4_900 * US), 0, "between the two");
        assert_eq!(p.within(1_000 * US, 6_000 * US), 560 * US, "both, whole");
        assert_eq!(p.within(4_990 * US, 6_000 * US), 10 * US);
    }

    #[test]
    fn the_ring_forgets_the_oldest() {
        let mut p = Pauses::new(1);
        for k in 1..=(PAUSES_KEPT as u64 + 1) {
            p.note(k * 1_000, if k == 1 { 900 } else { 10 });
        }
        assert_eq!(
            p.within(0, u64::MAX),
            10 * PAUSES_KEPT as u64,
            "the 900 ns pause was overwritten"
        );
    }
}
