//! `mannhil paper`: the paper's experiments over many seeds, summarised beside
//! the paper's numbers and docs/model.md §3's independent reference values.

mod plot;
mod reference;
mod scenarios;
mod stats;
mod table;

use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

pub use plot::plot_alpha;
pub use reference::{PAPER, REFERENCE, Reference};
pub use scenarios::{PaperScenario, SCENARIOS};
pub use stats::Summary;
pub use table::{markdown, reductions};

use crate::closed_loop::run_closed_loop;
use crate::config::ScenarioConfig;
use crate::record::Metrics;
use crate::scenario::Scenario;

/// The controller's place in the comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// NN controller (I): the plain NN with the MANN's `N`.
    #[serde(rename = "nn_i")]
    NnI,
    /// NN controller (II): the plain NN with `N + 1` neurons, parameter-matched to MANN.
    #[serde(rename = "nn_ii")]
    NnII,
    /// The MANN controller.
    Mann,
    /// MANN without the first update term of Memory Write (`c_w = 0`).
    MannNoCw,
    /// MANN without the third term of Memory Write (`w_q = 0`).
    MannNoWq,
    /// MANN with the `w_regressor = "sigma_plus_memory"` variant.
    MannSigmaPlusMemory,
}

impl Role {
    /// The row label in the tables.
    pub fn label(self) -> &'static str {
        match self {
            Role::NnI => "NN (I)",
            Role::NnII => "NN (II), parameter-matched",
            Role::Mann => "MANN",
            Role::MannNoCw => "MANN, c_w = 0 (ablation)",
            Role::MannNoWq => "MANN, w_q = 0 (ablation)",
            Role::MannSigmaPlusMemory => "MANN, w_regressor = sigma_plus_memory",
        }
    }
}

/// The outcome of one scenario over all seeds.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioResult {
    /// The paper's example.
    pub example: u32,
    /// The controller's role.
    pub role: Role,
    /// The config it ran (`configs/<name>.toml`).
    pub config: &'static str,
    /// Hidden neurons `N`.
    pub n_hidden: usize,
    /// The metrics of each seed, in seed order `0..K`.
    pub seeds: Vec<Metrics>,
    /// Median and IQR of the peak deviation, degrees.
    pub peak_deviation_deg: Summary,
    /// Median and IQR of the first settling time, s (unsettled seeds excluded).
    pub settling_time_s: Summary,
    /// Median and IQR of the second settling time, s (unsettled seeds excluded).
    pub settling_time_2_s: Summary,
}

/// The α(t) series of seed 0, kept for the plots.
#[derive(Debug, Clone)]
pub struct AlphaSeries {
    /// The paper's example.
    pub example: u32,
    /// The controller's role.
    pub role: Role,
    /// `(t, α − s)` in (s, degrees) for every tick.
    pub points: Vec<(f64, f64)>,
}

/// Why the experiments could not run.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    /// An embedded config was rejected (a build of a broken configs/ file).
    #[error("embedded config {name}: {message}")]
    Config {
        /// The config's name.
        name: &'static str,
        /// What is wrong.
        message: String,
    },
}

fn scenario_config(scenario: &PaperScenario, seed: u64) -> Result<ScenarioConfig, PaperError> {
    let fail = |message: String| PaperError::Config {
        name: scenario.name,
        message,
    };
    ScenarioConfig::from_toml_str(
        scenario.toml,
        &[format!("controller.seed={seed}")],
        Path::new(scenario.name),
        Path::new("configs"),
    )
    .map_err(|e| fail(e.to_string()))
}

/// One finished run: the scenario's index in `SCENARIOS`, the seed, its
/// metrics and, when kept for the plots, its α(t) series.
type SeedRun = (usize, u64, Metrics, Option<AlphaSeries>);

/// Runs scenario `i` of `SCENARIOS` with `seed`, keeping the α(t) series of
/// seed 0 for NN (I), NN (II) and MANN, then calls `progress`.
fn run_seed(i: usize, seed: u64, progress: &impl Fn()) -> Result<SeedRun, PaperError> {
    let scenario = &SCENARIOS[i];
    let config = scenario_config(scenario, seed)?;
    let mut built = Scenario::build(&config).map_err(|e| PaperError::Config {
        name: scenario.name,
        message: e.to_string(),
    })?;
    let keep = seed == 0 && matches!(scenario.role, Role::NnI | Role::NnII | Role::Mann);
    let mut points = Vec::new();
    let (metrics, _) = run_closed_loop(
        &mut built,
        config.steps(),
        config.plant.output_index,
        |row| -> Result<(), crate::fmu::StepFailure> {
            if keep {
                points.push((
                    row.t,
                    (row.x[config.plant.output_index] - row.s).to_degrees(),
                ));
            }
            Ok(())
        },
    );
    progress();
    let series = keep.then_some(AlphaSeries {
        example: scenario.example,
        role: scenario.role,
        points,
    });
    Ok((i, seed, metrics, series))
}

/// The result of scenario `i` of `SCENARIOS`: its runs' metrics in seed order
/// and their medians and IQRs.
fn scenario_result(
    i: usize,
    scenario: &PaperScenario,
    runs: &[SeedRun],
) -> Result<ScenarioResult, PaperError> {
    let mut seeds_metrics: Vec<(u64, Metrics)> = runs
        .iter()
        .filter(|r| r.0 == i)
        .map(|r| (r.1, r.2.clone()))
        .collect();
    seeds_metrics.sort_by_key(|r| r.0);
    let metrics: Vec<Metrics> = seeds_metrics.into_iter().map(|r| r.1).collect();
    let n_hidden = scenario_config(scenario, 0)?.controller.params.n_hidden;
    Ok(ScenarioResult {
        example: scenario.example,
        role: scenario.role,
        config: scenario.name,
        n_hidden,
        peak_deviation_deg: Summary::of(metrics.iter().map(|m| m.peak_deviation_deg)),
        settling_time_s: Summary::of(metrics.iter().map(|m| m.settling_time_s)),
        settling_time_2_s: Summary::of(metrics.iter().map(|m| m.settling_time_2_s)),
        seeds: metrics,
    })
}

/// Runs every scenario of `SCENARIOS` for seeds `0..seeds` on all cores,
/// calling `progress` after each finished run. Returns the per-scenario
/// results and the seed-0 α(t) series of NN (I), NN (II) and MANN.
pub fn run_experiments(
    seeds: u64,
    progress: impl Fn() + Sync,
) -> Result<(Vec<ScenarioResult>, Vec<AlphaSeries>), PaperError> {
    let jobs: Vec<(usize, u64)> = (0..SCENARIOS.len())
        .flat_map(|i| (0..seeds).map(move |seed| (i, seed)))
        .collect();
    let runs: Vec<SeedRun> = jobs
        .par_iter()
        .map(|&(i, seed)| run_seed(i, seed, &progress))
        .collect::<Result<_, PaperError>>()?;
    let mut results: Vec<ScenarioResult> = Vec::with_capacity(SCENARIOS.len());
    for (i, scenario) in SCENARIOS.iter().enumerate() {
        results.push(scenario_result(i, scenario, &runs)?);
    }
    let series = runs.into_iter().filter_map(|r| r.3).collect();
    Ok((results, series))
}
