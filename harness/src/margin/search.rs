//! One faulted trial of a scenario, and the search for the largest fault
//! each criterion allows (exponential growth, then bisection; the loop is
//! assumed to get no better as a fault grows).

use serde::{Deserialize, Serialize};

use super::{Envelope, Fault, FaultKind, FaultLink, OnMiss};
use crate::closed_loop::run_linked;
use crate::config::ScenarioConfig;
use crate::fmu::StepFailure;
use crate::scenario::{Scenario, ScenarioError};

/// Why a trial could not run.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The config does not build a scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The plant's step failed (an FMU's error status).
    #[error(transparent)]
    Plant(#[from] StepFailure),
    /// The fault-free run itself is not stable by the envelope: nothing
    /// can be measured against it.
    #[error(
        "{controller}: the fault-free run is not stable by its envelope ({}): lengthen run.duration_s so its second half is past the transients, or raise --growth-limit",
        rate_text(*rate_per_s)
    )]
    BaselineUnstable {
        /// The controller's label.
        controller: String,
        /// Its envelope's growth rate, 1/s (`None`: it diverged).
        rate_per_s: Option<f64>,
    },
}

/// `growing at 0.0175 /s`, or `diverged`.
fn rate_text(rate: Option<f64>) -> String {
    rate.map_or("diverged".into(), |r| format!("growing at {r:.4} /s"))
}

/// One faulted run of the scenario and its verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// The fault injected.
    pub fault: Fault,
    /// What a missed control did.
    pub on_miss: OnMiss,
    /// The loop left the docs/model.md §3 bounds.
    pub diverged: bool,
    /// The tracking error envelope's fitted growth rate over the run's
    /// second half or after its last change, 1/s (`None`: too short a
    /// stretch to fit).
    pub rate_per_s: Option<f64>,
    /// The peak deviation after the first change, degrees.
    pub peak_deviation_deg: Option<f64>,
    /// Controls that missed.
    pub misses: u64,
}

impl Trial {
    /// Not diverged, and its envelope grows no faster than `growth_limit` (1/s).
    pub fn stable(&self, growth_limit: f64) -> bool {
        !self.diverged && self.rate_per_s.is_none_or(|r| r <= growth_limit)
    }
}

/// Runs `config`'s scenario with `fault`, missed controls handled as `on_miss`.
pub fn trial(
    config: &ScenarioConfig,
    fault: Fault,
    on_miss: OnMiss,
    seed: u64,
) -> Result<Trial, SearchError> {
    let mut scenario = Scenario::build(config)?;
    let steps = config.steps();
    let mut link = FaultLink::new(fault, on_miss, seed);
    let mut envelope = Envelope::new(steps, config.period());
    // Fit past the transients: the run's second half, or from its last change.
    let duration_s = steps as f64 * config.period();
    let last_change = scenario
        .plant
        .change_times()
        .iter()
        .copied()
        .filter(|&t| t < duration_s);
    let fit_from_s = last_change.fold(duration_s / 2.0, f64::max);
    let (metrics, outcome) = run_linked::<StepFailure>(
        &mut scenario,
        steps,
        config.plant.output_index,
        &mut link,
        |row| {
            envelope.observe(row.x, row.x_ref);
            Ok(())
        },
    );
    outcome?;
    Ok(Trial {
        fault,
        on_miss,
        diverged: metrics.diverged,
        rate_per_s: envelope.rate_per_s(fit_from_s),
        peak_deviation_deg: metrics.peak_deviation_deg,
        misses: link.misses,
    })
}

/// What a fault must leave of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Stable: no divergence, an envelope growing no faster than the limit (1/s).
    Stable {
        /// The largest growth rate still called stable, 1/s.
        growth_limit: f64,
    },
    /// Stable, and the peak deviation at most `1 + pct/100` times `baseline`'s.
    Within {
        /// The largest growth rate still called stable, 1/s.
        growth_limit: f64,
        /// The allowed increase, percent.
        pct: f64,
        /// The fault-free run's peak deviation, degrees.
        baseline_deg: f64,
    },
}

impl Criterion {
    /// Whether `t` meets it.
    pub fn met(&self, t: &Trial) -> bool {
        match *self {
            Criterion::Stable { growth_limit } => t.stable(growth_limit),
            Criterion::Within {
                growth_limit,
                pct,
                baseline_deg,
            } => {
                t.stable(growth_limit)
                    && t.peak_deviation_deg
                        .is_some_and(|p| p <= baseline_deg * (1.0 + pct / 100.0))
            }
        }
    }
}

/// The fault of `kind` at size `value` (bursts every `every` ticks).
pub fn fault_at(kind: FaultKind, value: f64, every: u32) -> Fault {
    match kind {
        FaultKind::Delay => Fault::Delay {
            periods: value as u32,
        },
        FaultKind::Jitter => Fault::Jitter {
            periods: value as u32,
        },
        FaultKind::Misses => Fault::Misses { probability: value },
        FaultKind::Bursts => Fault::Bursts {
            length: (value as u32).min(every),
            every,
        },
    }
}

/// The largest size of `kind` in `0..=upper` that `criterion` allows, and
/// the first trial past it (`None`: `upper` itself passed). Whole sizes
/// except the miss probability, which is searched to 0.001.
pub fn largest_passing(
    upper: f64,
    integer: bool,
    mut passes: impl FnMut(f64) -> Result<(bool, Trial), SearchError>,
) -> Result<(f64, Option<Trial>), SearchError> {
    let (mut good, mut bad, mut first_bad) = (0.0, None, None);
    // Grow until a size fails, then bisect.
    let mut probe = if integer { 1.0 } else { 0.001 };
    while probe <= upper {
        let (ok, t) = passes(probe)?;
        if !ok {
            (bad, first_bad) = (Some(probe), Some(t));
            break;
        }
        good = probe;
        probe = if probe == upper {
            upper + 1.0
        } else {
            (probe * 2.0).min(upper)
        };
    }
    let Some(mut bad) = bad else {
        return Ok((good, None));
    };
    let resolution = if integer { 1.0 } else { 0.001 };
    while bad - good > resolution {
        let mid = if integer {
            ((good + bad) / 2.0).floor()
        } else {
            (good + bad) / 2.0
        };
        let (ok, t) = passes(mid)?;
        if ok {
            good = mid;
        } else {
            (bad, first_bad) = (mid, Some(t));
        }
    }
    Ok((good, first_bad))
}

/// One row of the margin table: a fault kind and strategy, for one controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginRow {
    /// The controller, e.g. `MANN N=4 n_s=1`.
    pub controller: String,
    /// The loop's rate, Hz (sizes in periods and ticks are at this rate).
    pub rate_hz: f64,
    /// The fault swept.
    pub kind: FaultKind,
    /// What a miss did (`None` for delays, which deliver every control).
    pub on_miss: Option<OnMiss>,
    /// The largest size that kept the loop stable.
    pub stable_max: f64,
    /// The largest size that kept the peak deviation within the bound.
    pub within_max: f64,
    /// The search's upper end; a value equal to it held at every size tried.
    pub upper: f64,
    /// The first size past `stable_max`: its envelope's growth rate, 1/s.
    pub unstable_rate_per_s: Option<f64>,
    /// Faulted runs the row took.
    pub trials: u64,
    /// Every trial's size and outcome, by size (the cost curve).
    pub points: Vec<MarginPoint>,
}

/// One trial of a row: the fault's size and what it did to the loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MarginPoint {
    /// The fault's size.
    pub size: f64,
    /// The peak deviation after the first change, degrees.
    pub peak_deviation_deg: Option<f64>,
    /// Whether the loop stayed stable.
    pub stable: bool,
}
