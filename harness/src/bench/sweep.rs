//! The sweep: every matrix point as a real run in its own directory, with
//! the floor re-measured right before each run (whenever it is older than
//! [`FLOOR_MAX_AGE_S`]) and the run's own path floored again right after
//! it, so every row's ratio divides by floors of the same moment: on a
//! shared VM the floor's own p50 moves 2–3× within minutes. Both run-path
//! floors come in short repeats, and the ratio divides by the quietest
//! repeat of them all (`floor::choice`).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::floor::rows::{FloorPair, measure_floor, measure_path_floor, path_of};
use super::matrix::BenchScenario;
use super::plant_peer::ask_remote_plant;
use super::sweep_row::SweepRow;
use crate::bench::floor::ping_pong::FloorError;
use crate::config::{ConfigError, ScenarioConfig};
use crate::run::{PlantChoice, RunRequest, run_in_dir};
use crate::run::{Row, RunReport, RunTiming};

/// A floor older than this is measured again before the next run, s: none
/// is reused, since a floor from a minute before was measured in another
/// moment of the host (`mannhil bench` 1 kHz, same invocation: the bare
/// iceoryx2 p50 was 2.96 µs before the first group and 1.10 µs before the
/// second).
pub const FLOOR_MAX_AGE_S: f64 = 0.0;

/// The MANN parts whose medians the table shows.
pub const PARTS: [Row; 4] = [Row::MemRead, Row::Forward, Row::MemWrite, Row::NnGrad];

/// Why a sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A point's config is invalid (bad base config or override).
    #[error("{scenario}: {source}")]
    Config {
        /// The point's label.
        scenario: String,
        /// What was rejected.
        source: ConfigError,
    },
    /// The floor could not be measured.
    #[error("measuring the floor: {0}")]
    Floor(#[from] FloorError),
    /// A run could not be started or collected.
    #[error("{scenario}: {source:#}")]
    Run {
        /// The point's label.
        scenario: String,
        /// What failed.
        source: anyhow::Error,
    },
    /// A stop signal (SIGINT, SIGTERM or SIGHUP).
    #[error("{}", crate::signals::interrupted())]
    Interrupted,
}

/// One variant the sweep runs every point on, next to the others under the
/// same floor: a plant (the built-in one, an external one) or a setting of the
/// run (over Zenoh, unrecorded); a base config and the overrides that belong
/// to it (e.g. the `plant.cmd` of an external plant).
#[derive(Debug, Clone)]
pub struct BenchPlant {
    /// What the table calls it: `builtin`, `unrecorded`, `zenoh`, or the
    /// external config's name.
    pub label: String,
    /// Its base config file.
    pub base: PathBuf,
    /// Overrides before the user's and the point's.
    pub overrides: Vec<String>,
}

/// One matrix point on one plant, with its validated config.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// The point.
    pub scenario: BenchScenario,
    /// The plant's label ([`BenchPlant::label`]).
    pub plant: String,
    /// The config: the plant's base with its overrides, the user's and the point's.
    pub config: ScenarioConfig,
}

impl PlannedRun {
    /// The table's label: the point's, after the plant's when it is not the built-in one.
    pub fn label(&self) -> String {
        match self.plant.as_str() {
            "builtin" => self.scenario.label(),
            plant => format!("{plant} {}", self.scenario.label()),
        }
    }

    /// The run directory's name.
    pub fn slug(&self) -> String {
        match self.plant.as_str() {
            "builtin" => self.scenario.slug(),
            plant => format!("{plant}_{}", self.scenario.slug()),
        }
    }
}

/// Builds and validates the config of every point on every plant (the
/// plants of one point next to each other, so they share its floor): the
/// base config, the plant's overrides, the user's `--set` overrides, then
/// the point's own.
pub fn plan_runs(
    plants: &[BenchPlant],
    user_overrides: &[String],
    scenarios: &[BenchScenario],
    duration_s: f64,
) -> Result<Vec<PlannedRun>, SweepError> {
    let mut runs = Vec::with_capacity(plants.len() * scenarios.len());
    for &scenario in scenarios {
        for plant in plants {
            let mut overrides = plant.overrides.clone();
            overrides.extend_from_slice(user_overrides);
            overrides.extend(scenario.overrides(duration_s));
            let config = ScenarioConfig::load(&plant.base, &overrides).map_err(|source| {
                SweepError::Config {
                    scenario: format!("{} {}", plant.label, scenario.label()),
                    source,
                }
            })?;
            runs.push(PlannedRun {
                scenario,
                plant: plant.label.clone(),
                config,
            });
        }
    }
    Ok(runs)
}

/// The floor and the rows measured right after it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorGroup {
    /// The rate of the group's runs, Hz.
    pub rate_hz: f64,
    /// The floor.
    pub floor: FloorPair,
    /// The runs.
    pub rows: Vec<SweepRow>,
}

/// What the sweep runs and how.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    /// Every point on every plant, grouped by rate.
    pub runs: Vec<PlannedRun>,
    /// Round trips per floor measurement.
    pub floor_iterations: usize,
    /// A `mannhil floor-echo` on another host to measure the network's floor
    /// against (a Zenoh endpoint).
    pub floor_peer: Option<String>,
    /// Where each run's directory goes.
    pub out: PathBuf,
}

/// Runs the sweep, calling `progress(what, runs done)` before each floor and run.
pub fn run_sweep(
    plan: &SweepPlan,
    stop: Arc<AtomicBool>,
    mut progress: impl FnMut(&str, usize),
) -> Result<Vec<FloorGroup>, SweepError> {
    let started = Instant::now();
    let mut groups: Vec<FloorGroup> = Vec::new();
    for (done, planned) in plan.runs.iter().enumerate() {
        if stop.load(Ordering::Relaxed) {
            return Err(SweepError::Interrupted);
        }
        let rate = planned.scenario.rate_hz;
        if floor_is_stale(groups.last(), rate, started) {
            progress(&format!("floor before the {rate} Hz runs"), done);
            groups.push(floor_group(plan, planned, started)?);
        }
        let label = planned.label();
        progress(&label, done);
        let group = groups.last_mut().expect("a floor group was just ensured");
        let floor_age_s = started.elapsed().as_secs_f64() - group.floor.measured_at_s;
        let dir = plan.out.join(planned.slug());
        let report = run_point(planned, &dir, &stop, label)?;
        if stop.load(Ordering::Relaxed) {
            return Err(SweepError::Interrupted);
        }
        progress(&format!("floor after {}", planned.label()), done);
        let path = path_of(&planned.config, plan.floor_peer.as_deref());
        let run = &planned.config.run;
        let after = measure_path_floor(
            (run.plant_core, run.controller_core),
            (rate, group.floor.spin_ns),
            run.duration_s,
            &path,
        )?;
        let before = group.floor.of_path(&path);
        let size = planned.scenario.size;
        let isolated = super::isolated_step(planned.scenario.kind, size.n_hidden, size.n_s);
        let row = SweepRow::new(
            planned,
            dir,
            &report,
            (before, after),
            floor_age_s,
            isolated,
        );
        group.rows.push(row);
    }
    Ok(groups)
}

/// Whether a run at `rate` needs a new floor: the last group's is at
/// another rate, older than [`FLOOR_MAX_AGE_S`], or there is none yet.
fn floor_is_stale(last: Option<&FloorGroup>, rate: f64, started: Instant) -> bool {
    last.is_none_or(|g| {
        g.rate_hz != rate
            || started.elapsed().as_secs_f64() - g.floor.measured_at_s > FLOOR_MAX_AGE_S
    })
}

/// Measures the floor of `planned`'s rate (over Zenoh too when any run at
/// that rate goes over Zenoh) and opens its group.
fn floor_group(
    plan: &SweepPlan,
    planned: &PlannedRun,
    started: Instant,
) -> Result<FloorGroup, SweepError> {
    let rate = planned.scenario.rate_hz;
    let run = &planned.config.run;
    let spin = RunTiming::resolve(run)
        .map_err(|e| SweepError::Run {
            scenario: planned.label(),
            source: e.into(),
        })?
        .spin
        .0;
    let zenoh = plan.runs.iter().any(|r| {
        r.scenario.rate_hz == rate && r.config.run.transport == crate::config::TransportKind::Zenoh
    });
    let floor = measure_floor(
        plan.floor_iterations,
        (run.plant_core, run.controller_core),
        (rate, spin),
        (run.duration_s, zenoh),
        plan.floor_peer.as_deref(),
        started,
    )?;
    Ok(FloorGroup {
        rate_hz: rate,
        floor,
        rows: Vec::new(),
    })
}

/// Runs `planned` in `dir` (asking a remote plant for its run id first),
/// its errors under `label`.
fn run_point(
    planned: &PlannedRun,
    dir: &Path,
    stop: &Arc<AtomicBool>,
    label: String,
) -> Result<RunReport, SweepError> {
    let run_id = ask_remote_plant(&planned.config).map_err(|e| SweepError::Run {
        scenario: label.clone(),
        source: e.into(),
    })?;
    run_in_dir(&RunRequest {
        config: &planned.config,
        out: dir,
        plant: PlantChoice::of(&planned.config),
        stop: stop.clone(),
        run_id,
    })
    .map_err(|source| SweepError::Run {
        scenario: label,
        source,
    })
}
