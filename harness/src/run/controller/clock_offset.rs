//! The controller's clock against the plant's, NTP-style, from the four
//! timestamps every step exchange already carries: the plant publishes the
//! state at `t0` (its clock), the controller receives it at `t1` and publishes
//! the control at `t2` (its clock), the plant receives the control at `t3`
//! (its clock, reported in the next state). Then
//!
//! - offset `θ = ((t1 − t0) + (t2 − t3)) / 2` (controller minus plant),
//! - network delay `δ = (t3 − t0) − (t2 − t1)` (both directions, compute excluded),
//!
//! and the true offset lies within `θ ± δ / 2` whatever the asymmetry. In each
//! window the exchange with the least `δ` is kept (the minimum-delay filter);
//! the first window is short, so that one-way latencies can be corrected soon.
//! The summary gives the offset, its uncertainty and its drift (a least-squares
//! line through the windows). On one host both clocks are the same
//! `CLOCK_MONOTONIC`: the estimate must come out near zero, which is the
//! estimator's own test.

use serde::{Deserialize, Serialize};

/// Exchanges in the first window.
const FIRST_WINDOW: u64 = 100;
/// Exchanges in every later window.
const WINDOW: u64 = 1_000;

/// One step exchange's four timestamps, ns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exchange {
    /// The plant published the state (plant clock).
    pub t0: u64,
    /// The controller received it (controller clock).
    pub t1: u64,
    /// The controller published the control (controller clock).
    pub t2: u64,
    /// The plant received the control (plant clock).
    pub t3: u64,
}

impl Exchange {
    /// `θ`, ns (controller clock minus plant clock).
    pub fn offset_ns(&self) -> f64 {
        ((self.t1 as f64 - self.t0 as f64) + (self.t2 as f64 - self.t3 as f64)) / 2.0
    }

    /// `δ`, ns: the round trip minus the controller's turnaround.
    pub fn delay_ns(&self) -> f64 {
        (self.t3 as f64 - self.t0 as f64) - (self.t2 as f64 - self.t1 as f64)
    }
}

/// One window's minimum-delay exchange.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OffsetWindow {
    /// When its exchange began (plant clock, s since the first exchange).
    pub t_s: f64,
    /// Its offset, ns.
    pub offset_ns: f64,
    /// Its delay, ns (the offset is good to ± half of it).
    pub delay_ns: f64,
}

/// The report's `transport.clock_offset`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClockOffsetSummary {
    /// The estimate: the offset of the window with the least delay, ns
    /// (controller clock minus plant clock).
    pub offset_ns: f64,
    /// Its bound: half that window's delay, ns.
    pub uncertainty_ns: f64,
    /// Drift of the offset, ns per s (ppb; a least-squares line through the windows).
    pub drift_ns_per_s: f64,
    /// The spread of the window offsets, max − min, ns.
    pub window_spread_ns: f64,
    /// Exchanges used.
    pub exchanges: u64,
    /// Every window, in order.
    pub windows: Vec<OffsetWindow>,
}

/// The running estimate.
#[derive(Debug, Clone)]
pub struct OffsetEstimator {
    start_ns: Option<u64>,
    in_window: u64,
    best: Option<Exchange>,
    windows: Vec<OffsetWindow>,
    exchanges: u64,
}

impl OffsetEstimator {
    /// An estimator for a run of about `steps` exchanges (its windows are
    /// reserved now: adding one never allocates).
    pub fn new(steps: u64) -> OffsetEstimator {
        let capacity = (steps / WINDOW + 2).min(1 << 20) as usize;
        OffsetEstimator {
            start_ns: None,
            in_window: 0,
            best: None,
            windows: Vec::with_capacity(capacity),
            exchanges: 0,
        }
    }

    /// Takes one exchange (ignored if its timestamps are out of order).
    pub fn add(&mut self, e: Exchange) {
        if e.t3 < e.t0 || e.t2 < e.t1 {
            return;
        }
        self.exchanges += 1;
        let start = *self.start_ns.get_or_insert(e.t0);
        if self.best.is_none_or(|b| e.delay_ns() < b.delay_ns()) {
            self.best = Some(e);
        }
        self.in_window += 1;
        let length = if self.windows.is_empty() {
            FIRST_WINDOW
        } else {
            WINDOW
        };
        if self.in_window >= length
            && let Some(b) = self.best.take()
            && self.windows.len() < self.windows.capacity()
        {
            self.windows.push(OffsetWindow {
                t_s: b.t0.saturating_sub(start) as f64 / 1e9,
                offset_ns: b.offset_ns(),
                delay_ns: b.delay_ns(),
            });
            self.in_window = 0;
        }
    }

    /// The latest window's offset, ns, once a window is complete.
    pub fn current_ns(&self) -> Option<f64> {
        self.windows.last().map(|w| w.offset_ns)
    }

    /// [`OffsetEstimator::current_ns`], or before the first window is
    /// complete the least-delay exchange so far (`None` before any).
    pub fn provisional_ns(&self) -> Option<f64> {
        self.current_ns()
            .or_else(|| self.best.map(|b| b.offset_ns()))
    }

    /// The summary; `None` before the first window is complete.
    pub fn summary(&self) -> Option<ClockOffsetSummary> {
        let best = self
            .windows
            .iter()
            .min_by(|a, b| a.delay_ns.total_cmp(&b.delay_ns))?;
        let (lo, hi) = self
            .windows
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), w| {
                (lo.min(w.offset_ns), hi.max(w.offset_ns))
            });
        Some(ClockOffsetSummary {
            offset_ns: best.offset_ns,
            uncertainty_ns: best.delay_ns / 2.0,
            drift_ns_per_s: slope(&self.windows),
            window_spread_ns: hi - lo,
            exchanges: self.exchanges,
            windows: self.windows.clone(),
        })
    }
}

/// The least-squares slope of offset over time, ns/s (0 with fewer than two windows).
fn slope(windows: &[OffsetWindow]) -> f64 {
    let n = windows.len() as f64;
    if windows.len() < 2 {
        return 0.0;
    }
    let mean_t = windows.iter().map(|w| w.t_s).sum::<f64>() / n;
    let mean_o = windows.iter().map(|w| w.offset_ns).sum::<f64>() / n;
    let (mut num, mut den) = (0.0, 0.0);
    for w in windows {
        num += (w.t_s - mean_t) * (w.offset_ns - mean_o);
        den += (w.t_s - mean_t) * (w.t_s - mean_t);
    }
    if den > 0.0 { num / den } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exchange at plant time `at` ns with the controller's clock ahead
    /// by `offset`, `out`/`back` ns each way and 10 µs of compute.
    fn exchange(at: u64, offset: i64, out: u64, back: u64) -> Exchange {
        let at = at + 1_000_000_000;
        let t1 = (at + out) as i64 + offset;
        let t2 = t1 + 10_000;
        Exchange {
            t0: at,
            t1: t1 as u64,
            t2: t2 as u64,
            t3: (t2 - offset) as u64 + back,
        }
    }

    #[test]
    fn a_symmetric_path_gives_the_offset_exactly() {
        let e = exchange(1_000_000, 5_000, 20_000, 20_000);
        assert_eq!(e.offset_ns(), 5_000.0);
        assert_eq!(e.delay_ns(), 40_000.0);
    }

    #[test]
    fn the_minimum_delay_exchange_wins_and_bounds_the_error() {
        let mut est = OffsetEstimator::new(10_000);
        for k in 0..3_100u64 {
            // Mostly slow, asymmetric exchanges; every 37th a fast one.
            let (out, back) = if k % 37 == 0 {
                (10_000, 12_000)
            } else {
                (90_000, 20_000)
            };
            est.add(exchange(1_000_000 * k, -7_000_000, out, back));
        }
        let s = est.summary().unwrap();
        assert_eq!(s.exchanges, 3_100);
        assert_eq!(s.windows.len(), 4, "100 + 3 × 1000 exchanges");
        assert!((s.offset_ns + 7_000_000.0).abs() <= s.uncertainty_ns);
        assert_eq!(s.uncertainty_ns, 11_000.0);
        assert!(s.drift_ns_per_s.abs() < 1e-6, "{}", s.drift_ns_per_s);
    }

    #[test]
    fn a_drifting_clock_shows_as_drift() {
        let mut est = OffsetEstimator::new(20_000);
        for k in 0..10_100u64 {
            let at = 1_000_000 * k;
            // 50 ppm: 50 ns more offset per ms.
            est.add(exchange(at, 50 * k as i64, 20_000, 20_000));
        }
        let s = est.summary().unwrap();
        assert!(
            (s.drift_ns_per_s - 50_000.0).abs() < 100.0,
            "{}",
            s.drift_ns_per_s
        );
    }

    #[test]
    fn nothing_before_the_first_window() {
        let mut est = OffsetEstimator::new(100);
        for k in 0..99 {
            est.add(exchange(1_000 * k, 0, 1, 1));
        }
        assert!(est.summary().is_none() && est.current_ns().is_none());
        est.add(exchange(1_000 * 99, 0, 1, 1));
        assert_eq!(est.current_ns(), Some(0.0));
    }
}
