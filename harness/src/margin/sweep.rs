//! The whole margin table: every fault kind and strategy for every
//! controller, searched in parallel on all cores.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::search::{
    Criterion, MarginPoint, MarginRow, SearchError, fault_at, largest_passing, trial,
};
use super::{FaultKind, OnMiss};
use crate::config::ScenarioConfig;

/// What the sweep searches and how it judges.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginSettings {
    /// The fault kinds, in table order.
    pub kinds: Vec<FaultKind>,
    /// The largest envelope growth still called stable, 1/s.
    pub growth_limit: f64,
    /// The allowed peak-deviation increase over the fault-free run, percent.
    pub peak_pct: f64,
    /// Ticks from one burst to the next.
    pub burst_every: u32,
    /// The seed of the random faults.
    pub seed: u64,
}

/// The search's upper end for `kind` in a run of `steps` ticks: a quarter of
/// the run for delays, the whole interval for bursts, 1 for a probability.
fn upper(kind: FaultKind, steps: u64, every: u32) -> f64 {
    match kind {
        FaultKind::Delay | FaultKind::Jitter => (steps / 4).min(u64::from(u32::MAX)) as f64,
        FaultKind::Misses => 1.0,
        FaultKind::Bursts => f64::from(every),
    }
}

/// One row: the fault-free peak, then the largest stable size, then the
/// largest within the peak bound (at most the stable one).
fn search_row(
    config: &ScenarioConfig,
    controller: &str,
    (kind, on_miss): (FaultKind, Option<OnMiss>),
    s: &MarginSettings,
    trials: &AtomicU64,
) -> Result<MarginRow, SearchError> {
    let strategy = on_miss.unwrap_or(OnMiss::Hold);
    let mut points = Vec::new();
    let mut run = |size: f64| {
        trials.fetch_add(1, Ordering::Relaxed);
        let t = trial(
            config,
            fault_at(kind, size, s.burst_every),
            strategy,
            s.seed,
        )?;
        points.push(MarginPoint {
            size,
            peak_deviation_deg: t.peak_deviation_deg,
            stable: t.stable(s.growth_limit),
        });
        Ok::<_, SearchError>(t)
    };
    let baseline = run(0.0)?;
    if !baseline.stable(s.growth_limit) {
        return Err(SearchError::BaselineUnstable {
            controller: controller.to_string(),
            rate_per_s: (!baseline.diverged)
                .then_some(baseline.rate_per_s)
                .flatten(),
        });
    }
    let baseline_deg = baseline.peak_deviation_deg.unwrap_or(f64::NAN);
    let integer = kind != FaultKind::Misses;
    let top = upper(kind, config.steps(), s.burst_every);
    let stable = Criterion::Stable {
        growth_limit: s.growth_limit,
    };
    let (stable_max, first_bad) = largest_passing(top, integer, |v| {
        let t = run(v)?;
        Ok((stable.met(&t), t))
    })?;
    let within = Criterion::Within {
        growth_limit: s.growth_limit,
        pct: s.peak_pct,
        baseline_deg,
    };
    let (within_max, _) = largest_passing(stable_max, integer, |v| {
        let t = run(v)?;
        Ok((within.met(&t), t))
    })?;
    let trials = points.len() as u64;
    points.sort_by(|a, b| a.size.total_cmp(&b.size));
    points.dedup_by(|a, b| a.size == b.size);
    Ok(MarginRow {
        controller: controller.to_string(),
        rate_hz: config.run.rate_hz,
        kind,
        on_miss,
        stable_max,
        within_max,
        upper: top,
        unstable_rate_per_s: first_bad.and_then(|t| t.rate_per_s),
        trials,
        points,
    })
}

/// Every row for every `(label, config)`, in table order; `trials` counts
/// the faulted runs as they finish (for a progress line).
pub fn margin_rows(
    configs: &[(String, ScenarioConfig)],
    settings: &MarginSettings,
    trials: &AtomicU64,
) -> Result<Vec<MarginRow>, SearchError> {
    let mut jobs = Vec::new();
    for (label, config) in configs {
        for &kind in &settings.kinds {
            let strategies: Vec<Option<OnMiss>> = match kind.misses() {
                true => OnMiss::ALL.iter().copied().map(Some).collect(),
                false => vec![None],
            };
            for on_miss in strategies {
                jobs.push((label, config, kind, on_miss));
            }
        }
    }
    jobs.par_iter()
        .map(|(label, config, kind, on_miss)| {
            search_row(config, label, (*kind, *on_miss), settings, trials)
        })
        .collect()
}
