//! The docs/model.md §3 metrics, accumulated online tick by tick.

use serde::{Deserialize, Serialize};

/// `metrics.json` (docs/model.md §3 names; angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// `max |y − s|` over `t ≥` the first abrupt change, degrees; `null`
    /// when the run ended before it.
    pub peak_deviation_deg: Option<f64>,
    /// Time from the first change until `|y − s| ≤ 0.01 |s|` holds up to the
    /// second change, s; `null` if it never settles.
    pub settling_time_s: Option<f64>,
    /// The same after the second change, up to the end of the run.
    pub settling_time_2_s: Option<f64>,
    /// `max ‖x − x_ref‖₂` over the run.
    pub max_tracking_error: f64,
    /// A state became non-finite or `‖x‖ > 1e4`, or `|u_ad|` passed
    /// `controller.u_ad_limit`; the run stopped there.
    pub diverged: bool,
    /// When it diverged, s.
    pub diverged_at_s: Option<f64>,
    /// Why: a non-finite or too large state, or the adaptive term past
    /// `controller.u_ad_limit` (winding up against the plant's limits).
    #[serde(default)]
    pub diverged_reason: Option<String>,
    /// Ticks recorded.
    pub steps: u64,
}

/// The bound on `‖x‖` beyond which a run counts as diverged (docs/model.md §3).
pub const DIVERGENCE_NORM: f64 = 1.0e4;

/// One settling window: from a change to the next change (or the end).
#[derive(Debug, Clone)]
struct Window {
    start: f64,
    end: f64,
    /// The last tick in the window where the output was outside the band.
    last_outside: Option<f64>,
    /// The last tick seen in the window.
    last_seen: Option<f64>,
}

impl Window {
    fn settling_time(&self, h: f64) -> Option<f64> {
        let last_seen = self.last_seen?;
        match self.last_outside {
            None => Some(0.0),
            Some(t) if t >= last_seen => None,
            Some(t) => Some(t + h - self.start),
        }
    }
}

/// Accumulates [`Metrics`] from the rows of a run, allocating nothing per tick.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    output: usize,
    h: f64,
    peak_from: f64,
    peak: Option<f64>,
    max_tracking_error: f64,
    windows: [Option<Window>; 2],
    /// The peak counts only once the output first came within the band
    /// after `peak_from` (a command change: the overshoot after the rise).
    peak_after_rise: bool,
    risen: bool,
    u_ad_limit: f64,
    diverged_at: Option<f64>,
    diverged_reason: Option<String>,
    steps: u64,
}

impl MetricsAccumulator {
    /// `output` is the index of the tracked state (α = 1 for the B747),
    /// `changes` the times of the abrupt changes, `h` the period.
    pub fn new(output: usize, changes: &[f64], h: f64) -> MetricsAccumulator {
        let window = |i: usize| {
            changes.get(i).map(|&start| Window {
                start,
                end: changes.get(i + 1).copied().unwrap_or(f64::INFINITY),
                last_outside: None,
                last_seen: None,
            })
        };
        MetricsAccumulator {
            output,
            h,
            peak_from: changes.first().copied().unwrap_or(0.0),
            peak: None,
            max_tracking_error: 0.0,
            windows: [window(0), window(1)],
            peak_after_rise: false,
            risen: false,
            u_ad_limit: f64::INFINITY,
            diverged_at: None,
            diverged_reason: None,
            steps: 0,
        }
    }

    /// Metrics for a run of `uncertainty` changes and `command`: windows at
    /// the uncertainty's changes, or, when it has none (example 0, an
    /// external plant), at the command's, with the peak taken after the
    /// output first reached the band (the overshoot, not the step itself).
    pub fn for_run(
        output: usize,
        uncertainty: &[f64],
        command: &plant::Command,
        h: f64,
    ) -> MetricsAccumulator {
        if !uncertainty.is_empty() {
            return MetricsAccumulator::new(output, uncertainty, h);
        }
        let mut metrics = MetricsAccumulator::new(output, &command.change_times(2), h);
        metrics.peak_after_rise = true;
        metrics
    }

    /// Ends the run as diverged once any `|u_ad|` exceeds `limit` (none: never).
    pub fn with_u_ad_limit(mut self, limit: Option<f64>) -> Self {
        self.u_ad_limit = limit.unwrap_or(f64::INFINITY);
        self
    }

    /// Takes the tick at `t` with the adaptive term `u_ad` computed for it;
    /// returns `false` once the run has diverged (docs/model.md §3: the run
    /// stops there).
    pub fn observe(&mut self, t: f64, x: &[f64], x_ref: &[f64], s: f64, u_ad: &[f64]) -> bool {
        self.steps += 1;
        let norm: f64 = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let reason = if !norm.is_finite() || x_ref.iter().any(|v| !v.is_finite()) {
            Some("a non-finite state".to_string())
        } else if norm > DIVERGENCE_NORM {
            Some(format!("‖x‖ = {norm:.3e} > {DIVERGENCE_NORM:e}"))
        } else {
            u_ad.iter()
                .find(|v| v.is_nan() || v.abs() > self.u_ad_limit)
                .map(|v| {
                    format!(
                        "|u_ad| = {:.3e} > {} (controller.u_ad_limit)",
                        v.abs(),
                        self.u_ad_limit
                    )
                })
        };
        if let Some(reason) = reason {
            self.diverged_at = Some(t);
            self.diverged_reason = Some(reason);
            return false;
        }
        let error: f64 = x
            .iter()
            .zip(x_ref)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        self.max_tracking_error = self.max_tracking_error.max(error);
        let deviation = (x[self.output] - s).abs();
        let tolerance = 0.5 * self.h;
        if t >= self.peak_from - tolerance {
            self.risen |= !self.peak_after_rise || deviation <= 0.01 * s.abs();
            if self.risen {
                self.peak = Some(self.peak.map_or(deviation, |p| p.max(deviation)));
            }
        }
        for window in self.windows.iter_mut().flatten() {
            if t >= window.start - tolerance && t < window.end - tolerance {
                window.last_seen = Some(t);
                if deviation > 0.01 * s.abs() {
                    window.last_outside = Some(t);
                }
            }
        }
        true
    }

    /// Records that the run diverged at `t` for `reason` found elsewhere
    /// (an external plant that left its envelope ends the run itself).
    pub fn mark_diverged(&mut self, t: f64, reason: String) {
        self.diverged_at.get_or_insert(t);
        self.diverged_reason.get_or_insert(reason);
    }

    /// The metrics of everything observed so far.
    pub fn finish(&self) -> Metrics {
        let settle = |i: usize| {
            self.windows[i]
                .as_ref()
                .and_then(|w| w.settling_time(self.h))
        };
        Metrics {
            peak_deviation_deg: self.peak.map(f64::to_degrees),
            settling_time_s: if self.diverged_at.is_some() {
                None
            } else {
                settle(0)
            },
            settling_time_2_s: if self.diverged_at.is_some() {
                None
            } else {
                settle(1)
            },
            max_tracking_error: self.max_tracking_error,
            diverged: self.diverged_at.is_some(),
            diverged_at_s: self.diverged_at,
            diverged_reason: self.diverged_reason.clone(),
            steps: self.steps,
        }
    }
}
