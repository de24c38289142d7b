//! Which ticks' own controls the plant took: one bit per tick, set on the hot
//! path with one OR, turned into the runs of held ticks at the end. With the
//! controller's record of its steps, that is all a replay needs to know of
//! what the plant applied (docs/replay.md).

use serde::{Deserialize, Serialize};

/// The most ticks whose bits are kept (16 MiB of bits, 3.7 h at 10 kHz); a
/// longer run reports no holds.
pub const MAX_LOGGED_TICKS: u64 = 1 << 27;

/// A run of consecutive ticks over which the plant applied an older control
/// than the tick's own: its control missed (late, discarded, never sent) or
/// the tick was skipped whole after a stall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Hold {
    /// The run's first tick.
    pub first: u64,
    /// How many ticks it lasted.
    pub ticks: u64,
}

/// One bit per tick: set when the plant took that tick's own control.
#[derive(Debug, Clone, Default)]
pub struct TakenControls {
    words: Vec<u64>,
}

impl TakenControls {
    /// Room for `steps` ticks, allocated now (none when `steps` passes
    /// [`MAX_LOGGED_TICKS`]: the log is not kept).
    pub fn for_steps(steps: u64) -> TakenControls {
        let words = match steps <= MAX_LOGGED_TICKS {
            true => vec![0; steps.div_ceil(64) as usize],
            false => Vec::new(),
        };
        TakenControls { words }
    }

    /// Notes that the plant took tick `tick`'s own control.
    #[inline]
    pub fn take(&mut self, tick: u64) {
        if let Some(w) = self.words.get_mut((tick / 64) as usize) {
            *w |= 1 << (tick % 64);
        }
    }

    /// Whether tick `tick`'s own control was taken.
    pub fn taken(&self, tick: u64) -> bool {
        self.words
            .get((tick / 64) as usize)
            .is_some_and(|w| w & (1 << (tick % 64)) != 0)
    }

    /// The runs of held ticks among the first `ticks`, in order; `None` when
    /// the log was not kept for that many.
    pub fn holds(&self, ticks: u64) -> Option<Vec<Hold>> {
        if ticks > self.words.len() as u64 * 64 {
            return None;
        }
        let mut holds: Vec<Hold> = Vec::new();
        for tick in (0..ticks).filter(|&k| !self.taken(k)) {
            match holds.last_mut() {
                Some(h) if h.first + h.ticks == tick => h.ticks += 1,
                _ => holds.push(Hold {
                    first: tick,
                    ticks: 1,
                }),
            }
        }
        Some(holds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_untaken_ticks_come_back_as_runs() {
        let mut log = TakenControls::for_steps(200);
        (0..200)
            .filter(|k| !(3..5).contains(k) && *k != 64 && *k < 190)
            .for_each(|k| log.take(k));
        let holds = log.holds(200).expect("kept");
        let runs: Vec<(u64, u64)> = holds.iter().map(|h| (h.first, h.ticks)).collect();
        assert_eq!(runs, [(3, 2), (64, 1), (190, 10)]);
        assert_eq!(log.holds(100).expect("kept").len(), 2);
        assert_eq!(log.holds(257), None, "more ticks than were logged");
    }

    #[test]
    fn a_run_too_long_keeps_no_log() {
        let mut log = TakenControls::for_steps(MAX_LOGGED_TICKS + 1);
        log.take(5);
        assert!(!log.taken(5));
        assert_eq!(log.holds(10), None);
    }
}
