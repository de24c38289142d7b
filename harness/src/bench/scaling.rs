//! `mannhil bench --scaling`: the MANN and NN step timed in process over `N`
//! and `n_s` (median of many repetitions), and the growth fitted as ns per
//! `N·(n + n_s)` term plus an intercept.

use std::hint::black_box;

use controller::{
    AdaptiveControl, Controller, ControllerError, ControllerKind, ControllerParams, Design,
    DesignError, Weights,
};
use serde::{Deserialize, Serialize};

use super::fit::{LinearFit, least_squares};
use crate::clock::now_ns;
use crate::closed_loop::run_closed_loop;
use crate::config::ScenarioConfig;
use crate::scenario::{Scenario, ScenarioError};

/// Ticks of replayed plant states the timed steps cycle through.
const TICKS: usize = 2000;

/// Why the scaling run failed.
#[derive(Debug, thiserror::Error)]
pub enum ScalingError {
    /// The LQR design failed.
    #[error("design: {0}")]
    Design(#[from] DesignError),
    /// A controller could not be built.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
    /// The example-1 scenario whose states feed the steps could not be built.
    #[error("scenario: {0}")]
    Scenario(#[from] ScenarioError),
}

/// The grid and the repetitions.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingGrid {
    /// Hidden sizes `N`.
    pub hidden: Vec<usize>,
    /// Memory sizes `n_s` (MANN).
    pub slots: Vec<usize>,
    /// Timed repetitions per point (the median is reported).
    pub repetitions: usize,
    /// Steps per repetition.
    pub batch: usize,
}

impl ScalingGrid {
    /// `N ∈ {4 … 256}`, `n_s ∈ {1, 4, 16}`, 201 repetitions of 32 steps.
    pub fn full() -> ScalingGrid {
        ScalingGrid {
            hidden: vec![4, 8, 16, 32, 64, 128, 256],
            slots: vec![1, 4, 16],
            repetitions: 201,
            batch: 32,
        }
    }

    /// A few seconds: `N ∈ {4, 16, 64, 256}`, `n_s ∈ {1, 4}`, 51 repetitions.
    pub fn quick() -> ScalingGrid {
        ScalingGrid {
            hidden: vec![4, 16, 64, 256],
            slots: vec![1, 4],
            repetitions: 51,
            batch: 32,
        }
    }
}

/// The step time of one controller size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalingPoint {
    /// `mann` or `nn`.
    pub controller: String,
    /// Hidden neurons.
    #[serde(rename = "N")]
    pub n_hidden: usize,
    /// Memory locations (0 for the NN).
    pub n_s: usize,
    /// `N·(n + n_s)`.
    pub terms: usize,
    /// Median step time, ns.
    pub median_ns: f64,
    /// 10th and 90th percentile of the repetitions, ns.
    pub p10_ns: f64,
    /// 90th percentile of the repetitions, ns.
    pub p90_ns: f64,
}

impl ScalingPoint {
    /// The key baselines match points by, e.g. `mann N=16 n_s=4`.
    pub fn key(&self) -> String {
        format!("{} N={} n_s={}", self.controller, self.n_hidden, self.n_s)
    }
}

/// A controller's fit: ns per `N·(n + n_s)` term plus an intercept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalingFit {
    /// `mann` or `nn`.
    pub controller: String,
    /// The fit of median ns against terms.
    pub fit: LinearFit,
}

/// The plant states of the paper's example 1 (MANN, 3° step, 1 kHz) in the
/// [`TICKS`] ticks after its change at 5 s, from the closed loop `simulate`
/// runs: realistic inputs.
fn trajectory() -> Result<Vec<[f64; 3]>, ScalingError> {
    let config = ScenarioConfig::default();
    let mut scenario = Scenario::build(&config)?;
    let mut out = Vec::with_capacity(TICKS);
    let first = (5.0 * config.run.rate_hz) as u64;
    let (_, outcome) = run_closed_loop(
        &mut scenario,
        first + TICKS as u64,
        config.plant.output_index,
        |row| -> Result<(), crate::fmu::StepFailure> {
            if row.t >= 5.0 {
                out.push([row.x[0], row.x[1], row.x[2]]);
            }
            Ok(())
        },
    );
    outcome.expect("the built-in RK4 plant never fails a step");
    Ok(out)
}

fn controller(
    kind: ControllerKind,
    n_hidden: usize,
    n_s: usize,
    design: &Design,
) -> Result<Controller, ScalingError> {
    let params = ControllerParams {
        kind,
        n_hidden,
        n_s,
        ..ControllerParams::default()
    };
    Ok(Controller::new(
        &params,
        design.clone(),
        Weights::seeded(design.n(), design.m(), n_hidden, n_s, 0),
        &[0.0; 3],
    )?)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn time_point(
    kind: ControllerKind,
    n_hidden: usize,
    n_s: usize,
    design: &Design,
    xs: &[[f64; 3]],
    grid: &ScalingGrid,
) -> Result<ScalingPoint, ScalingError> {
    let mut ctrl = controller(kind, n_hidden, n_s, design)?;
    let s = 3f64.to_radians();
    let mut k = 0;
    let mut run = |steps: usize| {
        for _ in 0..steps {
            k = (k + 1) % xs.len();
            black_box(ctrl.step(black_box(&xs[k]), s)[0]);
        }
    };
    run(grid.batch * 10);
    let mut per_step: Vec<f64> = (0..grid.repetitions.max(1))
        .map(|_| {
            let start = now_ns();
            run(grid.batch);
            (now_ns() - start) as f64 / grid.batch as f64
        })
        .collect();
    per_step.sort_by(f64::total_cmp);
    let n_s = if kind == ControllerKind::Mann { n_s } else { 0 };
    Ok(ScalingPoint {
        controller: kind.to_string(),
        n_hidden,
        n_s,
        terms: n_hidden * (design.n() + n_s),
        median_ns: quantile(&per_step, 0.5),
        p10_ns: quantile(&per_step, 0.1),
        p90_ns: quantile(&per_step, 0.9),
    })
}

/// Times every MANN point of `grid` and the NN for each `N`, calling
/// `progress()` after each.
pub fn run_scaling(
    grid: &ScalingGrid,
    mut progress: impl FnMut(),
) -> Result<Vec<ScalingPoint>, ScalingError> {
    let design = Design::b747(1.0, 1.0, 0.001)?;
    let xs = trajectory()?;
    let mut points = Vec::new();
    for &n_hidden in &grid.hidden {
        for &n_s in &grid.slots {
            points.push(time_point(
                ControllerKind::Mann,
                n_hidden,
                n_s,
                &design,
                &xs,
                grid,
            )?);
            progress();
        }
        points.push(time_point(
            ControllerKind::Nn,
            n_hidden,
            1,
            &design,
            &xs,
            grid,
        )?);
        progress();
    }
    Ok(points)
}

/// The fit of each controller's medians against its terms.
pub fn fit_scaling(points: &[ScalingPoint]) -> Vec<ScalingFit> {
    ["mann", "nn"]
        .iter()
        .filter_map(|&c| {
            let xy: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.controller == c)
                .map(|p| (p.terms as f64, p.median_ns))
                .collect();
            least_squares(&xy).map(|fit| ScalingFit {
                controller: c.into(),
                fit,
            })
        })
        .collect()
}
