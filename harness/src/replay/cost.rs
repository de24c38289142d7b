//! What a run's timing cost the control, change window by change window: the
//! peak deviation `max |y − s|` (after an uncertainty change from the change
//! on; after a command change from the output's first tick in the 1 % band
//! on, its overshoot), the settling time into that band (docs/model.md §3)
//! and the integral of `|y − s|`, over every tick the plant ran
//! (docs/replay.md).

use serde::{Deserialize, Serialize};

/// One window's cost: from a change (or the start) to the next change (or
/// the end). Angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WindowCost {
    /// Where the window starts, s.
    pub from_s: f64,
    /// Where it ends, s.
    pub to_s: f64,
    /// `max |y − s|` over the window (a command change's window: from the
    /// output's first tick in the 1 % band on), degrees; `null` when that
    /// never came.
    pub peak_deg: Option<f64>,
    /// From the window's start until `|y − s| ≤ 0.01 |s|` holds to its end,
    /// s; `null` when it is outside the band at the window's last tick.
    pub settling_s: Option<f64>,
    /// `∫ |y − s| dt` over the window (rectangle rule), degree-seconds.
    pub iae_deg_s: f64,
    /// Ticks observed in the window (fewer than its length after a
    /// divergence; 0: never reached).
    pub ticks: u64,
}

/// A window being accumulated.
#[derive(Debug, Clone, Copy)]
struct Open {
    cost: WindowCost,
    peak: f64,
    entered: bool,
    last_outside: Option<f64>,
    last_seen: Option<f64>,
}

/// Accumulates the [`WindowCost`]s of one run, tick by tick.
#[derive(Debug, Clone)]
pub struct CostAccumulator {
    h: f64,
    windows: Vec<Open>,
}

impl CostAccumulator {
    /// Windows from 0 to `end_s` split at the `changes` inside it, for a
    /// period of `h` s. The first window starts with the command's step;
    /// the others with a change of the command when `commanded`, else of
    /// the uncertainty.
    pub fn new(changes: &[f64], end_s: f64, h: f64, commanded: bool) -> CostAccumulator {
        let mut starts = vec![0.0];
        starts.extend(changes.iter().copied().filter(|&c| c > 0.0 && c < end_s));
        let windows = starts
            .iter()
            .enumerate()
            .map(|(i, &from_s)| Open {
                cost: WindowCost {
                    from_s,
                    to_s: starts.get(i + 1).copied().unwrap_or(end_s),
                    peak_deg: None,
                    settling_s: None,
                    iae_deg_s: 0.0,
                    ticks: 0,
                },
                peak: 0.0,
                entered: i > 0 && !commanded,
                last_outside: None,
                last_seen: None,
            })
            .collect();
        CostAccumulator { h, windows }
    }

    /// Takes the tick at `t` with output `y` and command `s`.
    #[inline]
    pub fn observe(&mut self, t: f64, y: f64, s: f64) {
        let tolerance = 0.5 * self.h;
        let Some(w) = self
            .windows
            .iter_mut()
            .rev()
            .find(|w| t >= w.cost.from_s - tolerance)
        else {
            return;
        };
        let deviation = (y - s).abs().to_degrees();
        if !deviation.is_finite() {
            // The loop has diverged: the metrics say where, and the replay stops.
            return;
        }
        let inside = (y - s).abs() <= 0.01 * s.abs();
        w.entered |= inside;
        if w.entered {
            w.peak = w.peak.max(deviation);
        }
        w.cost.iae_deg_s += deviation * self.h;
        w.last_seen = Some(t);
        w.cost.ticks += 1;
        if !inside {
            w.last_outside = Some(t);
        }
    }

    /// The windows' costs.
    pub fn finish(&self) -> Vec<WindowCost> {
        self.windows
            .iter()
            .map(|w| WindowCost {
                settling_s: match (w.last_seen, w.last_outside) {
                    (None, _) => None,
                    (Some(_), None) => Some(0.0),
                    (Some(seen), Some(out)) if out >= seen => None,
                    (Some(_), Some(out)) => Some(out + self.h - w.cost.from_s),
                },
                peak_deg: (w.entered && w.cost.ticks > 0).then_some(w.peak),
                ..w.cost
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_window_keeps_its_own_peak_settling_and_integral() {
        let mut acc = CostAccumulator::new(&[1.0, 9.0], 2.0, 0.1, true);
        let s = 1.0_f64.to_radians();
        for k in 0..20 {
            let t = k as f64 * 0.1;
            // Off by 0.5° until 0.5 s, then on but for 0.2° at 0.7 s; off by
            // 2° at 1.2 s only.
            let off: f64 = match k {
                0..=4 => 0.5,
                7 => 0.2,
                12 => 2.0,
                _ => 0.0,
            };
            acc.observe(t, s + off.to_radians(), s);
        }
        let w = acc.finish();
        assert_eq!(w.len(), 2, "the change at 9 s is past the end");
        // The first window's peak is the overshoot after its rise.
        let peaks = (
            w[0].peak_deg.expect("entered"),
            w[1].peak_deg.expect("entered"),
        );
        assert!((peaks.0 - 0.2).abs() < 1e-12 && (peaks.1 - 2.0).abs() < 1e-12);
        assert!((w[0].iae_deg_s - 0.27).abs() < 1e-9, "{}", w[0].iae_deg_s);
        assert!((w[0].settling_s.expect("settles") - 0.8).abs() < 1e-9);
        assert!((w[1].settling_s.expect("settles") - 0.3).abs() < 1e-9);
        assert_eq!((w[1].from_s, w[1].to_s), (1.0, 2.0));
        assert_eq!((w[0].ticks, w[1].ticks), (10, 10));
        let mut never = CostAccumulator::new(&[], 1.0, 0.1, true);
        (0..10).for_each(|k| never.observe(k as f64 * 0.1, 0.0, s));
        assert_eq!(never.finish()[0].peak_deg, None, "never in the band");
        let mut uncertain = CostAccumulator::new(&[0.5], 1.0, 0.1, false);
        (0..10).for_each(|k| uncertain.observe(k as f64 * 0.1, 0.0, s));
        let w = uncertain.finish();
        assert_eq!(w[0].peak_deg, None, "the rise is not a peak");
        assert!((w[1].peak_deg.expect("from the change") - 1.0).abs() < 1e-12);
        let mut cut = CostAccumulator::new(&[0.5], 1.0, 0.1, false);
        (0..3).for_each(|k| cut.observe(k as f64 * 0.1, 0.0, s));
        cut.observe(0.3, f64::NAN, s);
        let w = cut.finish();
        assert_eq!(
            (w[0].ticks, w[1].ticks, w[1].peak_deg),
            (3, 0, None),
            "never reached"
        );
    }
}
