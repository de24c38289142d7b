//! The run's weakly-hard profile: for each window of K consecutive ticks,
//! the most misses (or lost states) any one of them held, the "at most m
//! misses in any K activations" constraint of Bernat, Burns & Llamosí (2001),
//! measured rather than assumed. docs/timing.md "Weakly-hard profile".

use serde::{Deserialize, Serialize};

/// The window lengths every profile reports, ticks, shortest first.
pub const WINDOWS: [u64; 3] = [10, 100, 1000];

/// How many events back the tracker remembers: the longest window's worth.
const HISTORY: usize = WINDOWS[WINDOWS.len() - 1] as usize;

/// Follows one kind of event tick by tick (ticks in non-decreasing order)
/// without allocating after its start: ticks without an event cost nothing.
#[derive(Debug, Clone)]
pub struct WindowTracker {
    /// The latest [`HISTORY`] event ticks, oldest overwritten first.
    ticks: Box<[u64; HISTORY]>,
    /// Events so far.
    events: u64,
    /// The most events in any window of each of [`WINDOWS`].
    worst: [u64; WINDOWS.len()],
    streak: u64,
    longest_streak: u64,
}

impl Default for WindowTracker {
    fn default() -> WindowTracker {
        WindowTracker {
            ticks: Box::new([0; HISTORY]),
            events: 0,
            worst: [0; WINDOWS.len()],
            streak: 0,
            longest_streak: 0,
        }
    }
}

impl WindowTracker {
    /// An event (a miss, a lost state) at `tick`; an earlier tick than the
    /// latest counts as the latest.
    #[inline]
    pub fn event(&mut self, tick: u64) {
        let last = (self.events > 0).then(|| self.newest(0));
        let tick = last.map_or(tick, |l| tick.max(l));
        self.streak = match last {
            Some(l) if tick == l + 1 => self.streak + 1,
            Some(l) if tick == l => self.streak.max(1),
            _ => 1,
        };
        self.longest_streak = self.longest_streak.max(self.streak);
        self.ticks[(self.events % HISTORY as u64) as usize] = tick;
        self.events += 1;
        // A window's count is largest when it ends at an event.
        for (i, &k) in WINDOWS.iter().enumerate() {
            self.worst[i] = self.worst[i].max(self.in_window_ending(tick, k));
        }
    }

    /// The `j`-th newest event's tick (0: the newest); `j < events`.
    #[inline]
    fn newest(&self, j: u64) -> u64 {
        self.ticks[((self.events - 1 - j) % HISTORY as u64) as usize]
    }

    /// Events in the `k` ticks that end at `tick` (the newest event's): a
    /// binary search over the newest `k` events, which are in tick order.
    #[inline]
    fn in_window_ending(&self, tick: u64, k: u64) -> u64 {
        let (mut inside, mut outside) = (0, self.events.min(k));
        // Invariant: the `inside` newest are in the window; from `outside` on, none is.
        while inside < outside {
            let mid = (inside + outside) / 2;
            if self.newest(mid) + k > tick {
                inside = mid + 1;
            } else {
                outside = mid;
            }
        }
        inside
    }

    /// The profile so far.
    pub fn profile(&self) -> WindowProfile {
        WindowProfile {
            worst: WINDOWS
                .iter()
                .zip(self.worst)
                .map(|(&window, most)| WindowWorst { window, most })
                .collect(),
            in_run: self.events,
            longest_streak: self.longest_streak,
        }
    }
}

/// The most events one window of `window` ticks held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct WindowWorst {
    /// The window's length K, ticks.
    pub window: u64,
    /// The most events in any K consecutive ticks (m of "m in K").
    pub most: u64,
}

/// One kind of event's weakly-hard profile.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct WindowProfile {
    /// For each K of [`WINDOWS`], the most events in any K consecutive ticks.
    pub worst: Vec<WindowWorst>,
    /// Events in the whole run (its own window).
    pub in_run: u64,
    /// The longest run of events on consecutive ticks.
    pub longest_streak: u64,
}

impl WindowProfile {
    /// `3 in 10, 7 in 100, 20 in 1000, 480 in the run, streak 3`.
    pub fn text(&self) -> String {
        let windows: Vec<String> = self
            .worst
            .iter()
            .map(|w| format!("{} in {}", w.most, w.window))
            .collect();
        format!(
            "{}, {} in the run, streak {}",
            windows.join(", "),
            self.in_run,
            self.longest_streak
        )
    }

    /// The most events in any window of `window` ticks, if reported.
    pub fn most_in(&self, window: u64) -> Option<u64> {
        self.worst
            .iter()
            .find(|w| w.window == window)
            .map(|w| w.most)
    }
}

/// The deadline's weakly-hard profile: the misses, and the states the
/// controller never saw.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct WeaklyHard {
    /// Ticks whose control was not at the plant by the deadline.
    pub misses: WindowProfile,
    /// Ticks whose state the controller never read (the ring overflowed);
    /// `None` in a report rebuilt from `misses.csv`, which does not say.
    pub lost_states: Option<WindowProfile>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The most events in any `k` consecutive ticks, counted tick by tick.
    fn brute(ticks: &[u64], k: u64) -> u64 {
        let end = ticks.iter().max().map_or(0, |t| t + 1);
        (0..end)
            .map(|last| ticks.iter().filter(|&&t| t <= last && t + k > last).count() as u64)
            .max()
            .unwrap_or(0)
    }

    #[test]
    fn the_window_counts_equal_a_tick_by_tick_count() {
        // Bursts, isolated misses and a stretch longer than the history.
        let mut ticks: Vec<u64> = (5..12).collect();
        ticks.extend([20, 25, 95, 96, 97, 150]);
        ticks.extend((400..1_600).step_by(2));
        ticks.extend((3_000..3_050).chain([3_999, 4_000]));
        let mut tracker = WindowTracker::default();
        for &t in &ticks {
            tracker.event(t);
        }
        let p = tracker.profile();
        for k in WINDOWS {
            assert_eq!(p.most_in(k), Some(brute(&ticks, k)), "window {k}");
        }
        assert_eq!(p.in_run, ticks.len() as u64);
        assert_eq!(p.longest_streak, 50, "3000..3050 is the longest streak");
        assert_eq!(p.most_in(10), Some(10));
        assert_eq!(p.most_in(1000), Some(500));
    }

    #[test]
    fn no_event_is_an_empty_profile() {
        let p = WindowTracker::default().profile();
        assert_eq!(p.in_run, 0);
        assert!(p.worst.iter().all(|w| w.most == 0), "{p:?}");
        assert_eq!(
            p.text(),
            "0 in 10, 0 in 100, 0 in 1000, 0 in the run, streak 0"
        );
    }
}
