//! What happened at each tick of a real-time run, as far as the closed loop
//! is concerned: whether the controller stepped the tick's state, and whether
//! the plant took that step's control or held an older one (docs/replay.md).

use mannhil_sdk::plant::Hold;

/// One tick's fate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickFate {
    /// The controller never stepped this tick's state (lost in the ring, or
    /// the plant skipped the tick whole); the plant held an older control.
    Unseen,
    /// The controller stepped it, but the plant held an older control (the
    /// control missed its deadline).
    Held,
    /// The controller stepped it and the plant applied its control.
    Taken,
}

/// The fate of every tick of a run, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Timeline {
    fates: Vec<TickFate>,
}

/// Why a run's record and its plant's holds do not make one timeline.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TimelineError {
    /// A stepped tick lies beyond the ticks the plant ran.
    #[error("the controller stepped tick {tick}, but the plant ran only {ticks} ticks")]
    StepBeyondEnd {
        /// The tick.
        tick: u64,
        /// Ticks the plant ran.
        ticks: u64,
    },
    /// The plant took a control the controller never computed.
    #[error("the plant took the control of tick {0}, which the controller never stepped")]
    TakenUnseen(u64),
}

impl Timeline {
    /// `ticks` ticks, each stepped and taken: every control on time.
    pub fn ideal(ticks: u64) -> Timeline {
        Timeline {
            fates: vec![TickFate::Taken; ticks as usize],
        }
    }

    /// The timeline of a recorded run of `ticks` ticks: the ticks the
    /// controller `stepped` (ascending) and the plant's `holds`.
    pub fn recorded(
        ticks: u64,
        stepped: &[u64],
        holds: &[Hold],
    ) -> Result<Timeline, TimelineError> {
        let mut stepped_at = vec![false; ticks as usize];
        for &tick in stepped {
            *stepped_at
                .get_mut(tick as usize)
                .ok_or(TimelineError::StepBeyondEnd { tick, ticks })? = true;
        }
        let mut held_at = vec![false; ticks as usize];
        for hold in holds {
            let end = (hold.first + hold.ticks).min(ticks);
            held_at[hold.first.min(end) as usize..end as usize].fill(true);
        }
        let fates = stepped_at
            .iter()
            .zip(&held_at)
            .enumerate()
            .map(|(k, fate)| match fate {
                (true, true) => Ok(TickFate::Held),
                (true, false) => Ok(TickFate::Taken),
                (false, true) => Ok(TickFate::Unseen),
                (false, false) => Err(TimelineError::TakenUnseen(k as u64)),
            })
            .collect::<Result<Vec<TickFate>, TimelineError>>()?;
        Ok(Timeline { fates })
    }

    /// This timeline with every run of ticks the plant held made `factor`
    /// times as long: the `(factor − 1) · L` ticks after a run of `L` hold
    /// too (stepped ones become [`TickFate::Held`]).
    pub fn stretched(&self, factor: u32) -> Timeline {
        let mut fates = self.fates.clone();
        let extra = u64::from(factor.saturating_sub(1));
        for (first, len) in self.held_runs() {
            let from = first + len;
            let to = (from + extra * len).min(self.ticks());
            for fate in &mut fates[from as usize..to as usize] {
                if *fate == TickFate::Taken {
                    *fate = TickFate::Held;
                }
            }
        }
        Timeline { fates }
    }

    /// The maximal runs of held ticks ([`TickFate::Unseen`] or
    /// [`TickFate::Held`]) as `(first tick, length)`.
    pub fn held_runs(&self) -> Vec<(u64, u64)> {
        let mut runs: Vec<(u64, u64)> = Vec::new();
        for (k, fate) in self.fates.iter().enumerate() {
            let k = k as u64;
            if *fate == TickFate::Taken {
                continue;
            }
            match runs.last_mut() {
                Some((first, len)) if *first + *len == k => *len += 1,
                _ => runs.push((k, 1)),
            }
        }
        runs
    }

    /// The fate of tick `k`.
    #[inline]
    pub fn fate(&self, k: u64) -> TickFate {
        self.fates[k as usize]
    }

    /// How many ticks it holds.
    pub fn ticks(&self) -> u64 {
        self.fates.len() as u64
    }

    /// How many ticks the controller never stepped.
    pub fn unseen(&self) -> u64 {
        self.fates
            .iter()
            .filter(|f| **f == TickFate::Unseen)
            .count() as u64
    }

    /// How many ticks the plant held an older control for.
    pub fn held(&self) -> u64 {
        self.fates.iter().filter(|f| **f != TickFate::Taken).count() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use TickFate::{Held, Taken, Unseen};

    fn hold(first: u64, ticks: u64) -> Hold {
        Hold { first, ticks }
    }

    #[test]
    fn a_recorded_run_tells_unseen_held_and_taken_apart() {
        let t = Timeline::recorded(6, &[0, 1, 2, 4, 5], &[hold(2, 2)]).expect("consistent");
        let fates: Vec<TickFate> = (0..6).map(|k| t.fate(k)).collect();
        assert_eq!(fates, [Taken, Taken, Held, Unseen, Taken, Taken]);
        assert_eq!(t.held_runs(), [(2, 2)]);
        assert_eq!(t.held(), 2);
    }

    #[test]
    fn a_control_never_computed_cannot_have_been_taken() {
        let err = Timeline::recorded(4, &[0, 1, 3], &[]).expect_err("tick 2 unseen but taken");
        assert_eq!(err, TimelineError::TakenUnseen(2));
        let err = Timeline::recorded(2, &[0, 2], &[]).expect_err("beyond the end");
        assert_eq!(err, TimelineError::StepBeyondEnd { tick: 2, ticks: 2 });
    }

    #[test]
    fn stretching_makes_each_held_run_k_times_longer() {
        let t = Timeline::recorded(12, &(0..12).collect::<Vec<_>>(), &[hold(2, 2), hold(9, 1)])
            .expect("consistent");
        let s = t.stretched(3);
        assert_eq!(s.held_runs(), [(2, 6), (9, 3)]);
        assert_eq!(t.stretched(1), t, "a factor of 1 changes nothing");
        assert_eq!(Timeline::ideal(5).held(), 0);
    }
}
