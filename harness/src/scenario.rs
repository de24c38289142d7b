//! A scenario built from its config: the plant, the command and the controller,
//! ready to step. Shared by `simulate`, `paper` and the real-time processes.

use crate::record::MetricsAccumulator;
use crate::run::PlantView;
use std::path::PathBuf;

use controller::{Controller, Design, Weights};
use nalgebra::{DMatrix, DVector};
use plant::{Command, LinearModel, Plant, Uncertainty};

use crate::fmu::FmuError;
use crate::plant_sim::PlantSim;

use crate::config::{CommandKind, PlantModel, ScenarioConfig};

/// Why a valid config still could not be turned into a runnable scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The plant matrices, uncertainty or command were rejected.
    #[error("plant: {0}")]
    Plant(#[from] plant::PlantError),
    /// The LQR / reference-model design failed.
    #[error("controller design: {0}")]
    Design(#[from] controller::DesignError),
    /// The initial weights file does not fit the controller.
    #[error("controller.init_weights {path}: {message}")]
    Weights {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The controller could not be built from its parts.
    #[error("controller: {0}")]
    Controller(#[from] controller::ControllerError),
    /// The command schedule file could not be read.
    #[error("command.file {path}: {message}")]
    CommandFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The FMU, its mapping or its nominal model was rejected.
    #[error(transparent)]
    Fmu(#[from] FmuError),
    /// A value does not fit the model it is used with.
    #[error("{key} {requirement}, got {value}")]
    OutOfRange {
        /// The dotted key.
        key: &'static str,
        /// What it must satisfy.
        requirement: String,
        /// The value given.
        value: String,
    },
    /// The LQR design failed for these weights, though it succeeds for
    /// `K_v = K_r = 1`: the weights, not the plant, are the cause.
    #[error("controller.K_v = {}, controller.K_r = {}: {source}; with K_v = K_r = 1 the design succeeds, so choose weights whose ratio K_v / K_r = {ratio:e} is less extreme", crate::config::show_f64(*k_v), crate::config::show_f64(*k_r))]
    Weighting {
        /// The state weight given.
        k_v: f64,
        /// The input weight given.
        k_r: f64,
        /// `k_v / k_r`.
        ratio: f64,
        /// The design's error.
        source: controller::DesignError,
    },
    /// A config vector has the wrong length.
    #[error("{key} must have {expected} entries, got {got}")]
    Length {
        /// The dotted key.
        key: &'static str,
        /// The length required by the model.
        expected: usize,
        /// The length given.
        got: usize,
    },
}

/// The parts of a closed loop, built and checked.
pub struct Scenario {
    /// The plant at its initial state.
    pub plant: PlantSim,
    /// The adaptive controller at its initial weights.
    pub controller: Controller,
    /// The command signal.
    pub command: Command,
    /// `controller.u_ad_limit`: past it the run counts as diverged.
    pub u_ad_limit: Option<f64>,
    /// How the controller reads the plant's outputs: as they are, or with
    /// `e_I` prepended when it integrates the error itself.
    pub view: PlantView,
}

impl Scenario {
    /// The docs/model.md §3 metrics of a run of this scenario whose tracked
    /// state is `output_index`, before its first tick.
    pub fn metrics(&self, output_index: usize) -> MetricsAccumulator {
        let (changes, h) = (self.plant.change_times(), self.plant.period());
        MetricsAccumulator::for_run(output_index, changes, &self.command, h)
            .with_u_ad_limit(self.u_ad_limit)
    }

    /// Builds the plant, command and controller a config describes.
    pub fn build(config: &ScenarioConfig) -> Result<Scenario, ScenarioError> {
        Scenario::build_with(config, false)
    }

    /// As [`Scenario::build`], for a process that never steps the plant (the
    /// controller): an FMU is not loaded, a stand-in carries its nominal model.
    pub fn build_for_controller(config: &ScenarioConfig) -> Result<Scenario, ScenarioError> {
        Scenario::build_with(config, true)
    }

    fn build_with(
        config: &ScenarioConfig,
        controller_side: bool,
    ) -> Result<Scenario, ScenarioError> {
        let model = nominal_model(config)?;
        let (n, m) = (model.n(), model.m());
        let h = config.period();
        let uncertainty = match config.plant.example {
            0 => Uncertainty::zero(),
            k => Uncertainty::example(k)?,
        };
        if config.plant.output_index >= n {
            return Err(ScenarioError::OutOfRange {
                key: "plant.output_index",
                requirement: format!("must be < {n}, the plant's state dimension"),
                value: config.plant.output_index.to_string(),
            });
        }
        if config.controller.options.integrate_error {
            integrator_row(&model, config.plant.output_index)?;
        }
        let design = design(config, &model, h)?;
        let x0 = match &config.plant.x0 {
            Some(x0) if x0.len() != n => {
                return Err(ScenarioError::Length {
                    key: "plant.x0",
                    expected: n,
                    got: x0.len(),
                });
            }
            Some(x0) => x0.clone(),
            None => vec![0.0; n],
        };
        let plant = match config.plant.model {
            PlantModel::Fmu | PlantModel::External if controller_side => {
                PlantSim::stand_in(config, model)?
            }
            PlantModel::Fmu => PlantSim::fmu(config, model)?,
            _ => {
                let mut plant = Plant::new(model, uncertainty, config.plant.substeps, h)?;
                plant.set_state(&x0);
                PlantSim::Linear(plant)
            }
        };
        let params = config.controller.params.clone();
        let weights = initial_weights(config, n, m)?;
        let controller = Controller::new(&params, design, weights, &x0)?;
        let command = command(config)?;
        command.validate()?;
        let view = PlantView::for_config(config, command.clone(), n);
        Ok(Scenario {
            plant,
            controller,
            command,
            u_ad_limit: config.controller.options.u_ad_limit,
            view,
        })
    }
}

/// With `controller.integrate_error` the controller integrates state 0
/// itself as `ė_I = x[output_index] − s`: the model's row 0 must say so.
fn integrator_row(model: &LinearModel, output_index: usize) -> Result<(), ScenarioError> {
    let (n, m) = (model.n(), model.m());
    let a_ok = (0..n).all(|j| model.a[(0, j)] == f64::from(u8::from(j == output_index)));
    let b_ok = (0..m).all(|j| model.b[(0, j)] == 0.0);
    if output_index >= 1 && a_ok && b_ok && model.b_r[0] == -1.0 {
        return Ok(());
    }
    let row: Vec<f64> = (0..n).map(|j| model.a[(0, j)]).collect();
    Err(ScenarioError::OutOfRange {
        key: "controller.integrate_error",
        requirement: format!(
            "needs state 0 to be the integrator of state {output_index} (plant.output_index): \
             a[0] = unit row {output_index}, b[0] = 0, b_r[0] = -1"
        ),
        value: format!("true with a[0] = {row:?}, b_r[0] = {}", model.b_r[0]),
    })
}

/// The LQR / reference-model design; a failure that only the weights cause
/// (the design succeeds with `K_v = K_r = 1`) names `controller.K_v` and `controller.K_r`.
fn design(config: &ScenarioConfig, model: &LinearModel, h: f64) -> Result<Design, ScenarioError> {
    let b_r = DMatrix::from_column_slice(model.n(), 1, model.b_r.as_slice());
    let (k_v, k_r) = (config.controller.options.k_v, config.controller.options.k_r);
    match Design::new(&model.a, &model.b, &b_r, k_v, k_r, h) {
        Ok(design) => Ok(design),
        Err(source @ controller::DesignError::NotStabilisable)
            if Design::new(&model.a, &model.b, &b_r, 1.0, 1.0, h).is_ok() =>
        {
            Err(ScenarioError::Weighting {
                k_v,
                k_r,
                ratio: k_v / k_r,
                source,
            })
        }
        Err(e) => Err(e.into()),
    }
}

/// The model the controller is designed for (and, unless the plant is
/// external, the model that is simulated).
pub fn nominal_model(config: &ScenarioConfig) -> Result<LinearModel, ScenarioError> {
    let p = &config.plant;
    match (&p.a, &p.b, &p.b_r) {
        (Some(a), Some(b), Some(b_r)) => Ok(LinearModel::new(
            rows_to_matrix("plant.a", a)?,
            rows_to_matrix("plant.b", b)?,
            DVector::from_column_slice(b_r),
        )?),
        _ if p.model == PlantModel::Linear => unreachable!("validated: linear needs a, b, b_r"),
        _ if p.model == PlantModel::Fmu => Err(ScenarioError::Fmu(FmuError::Missing {
            key: "plant.a, plant.b, plant.b_r",
            hint: " (the nominal model the LQR design uses; `mannhil fmu linearize FMU --config CONFIG` prints it)",
        })),
        _ => Ok(LinearModel::b747()),
    }
}

fn rows_to_matrix(key: &'static str, rows: &[Vec<f64>]) -> Result<DMatrix<f64>, ScenarioError> {
    let ncols = rows.first().map_or(0, Vec::len);
    if let Some(bad) = rows.iter().find(|r| r.len() != ncols) {
        return Err(ScenarioError::Length {
            key,
            expected: ncols,
            got: bad.len(),
        });
    }
    Ok(DMatrix::from_row_iterator(
        rows.len(),
        ncols,
        rows.iter().flatten().copied(),
    ))
}

fn initial_weights(config: &ScenarioConfig, n: usize, m: usize) -> Result<Weights, ScenarioError> {
    let (c, options) = (&config.controller.params, &config.controller.options);
    match &options.init_weights {
        None => Ok(Weights::seeded(n, m, c.n_hidden, c.n_s, options.seed)),
        Some(file) => {
            let text = std::fs::read_to_string(file).map_err(|e| ScenarioError::Weights {
                path: file.clone(),
                message: e.to_string(),
            })?;
            Weights::from_json_str(&text, n, m, c.n_hidden, c.n_s).map_err(|e| {
                ScenarioError::Weights {
                    path: file.clone(),
                    message: e.to_string(),
                }
            })
        }
    }
}

fn command(config: &ScenarioConfig) -> Result<Command, ScenarioError> {
    let c = &config.command;
    let amplitude = c.amplitude.unwrap_or(c.amplitude_deg.to_radians());
    Ok(match c.kind {
        CommandKind::Step => Command::Step {
            amplitude,
            start: c.start_s,
        },
        CommandKind::Square => Command::Square {
            amplitude,
            period: c.period_s,
        },
        CommandKind::Sine => Command::Sine {
            amplitude,
            frequency: c.frequency_hz,
        },
        CommandKind::Csv => {
            let file = c.file.as_ref().expect("validated: csv needs command.file");
            Command::Schedule(read_schedule(file)?)
        }
    })
}

/// Reads a `t_s,amplitude_deg` CSV schedule into `(t, rad)` points.
fn read_schedule(path: &std::path::Path) -> Result<Vec<(f64, f64)>, ScenarioError> {
    let fail = |message: String| ScenarioError::CommandFile {
        path: path.to_path_buf(),
        message,
    };
    let mut reader = csv::Reader::from_path(path).map_err(|e| fail(e.to_string()))?;
    let headers = reader.headers().map_err(|e| fail(e.to_string()))?.clone();
    if headers.iter().collect::<Vec<_>>() != ["t_s", "amplitude_deg"] {
        return Err(fail(format!(
            "header must be exactly `t_s,amplitude_deg`, got `{}`",
            headers.iter().collect::<Vec<_>>().join(",")
        )));
    }
    let mut points: Vec<(f64, f64)> = Vec::new();
    for (line, record) in reader.deserialize::<(f64, f64)>().enumerate() {
        let row = line + 2;
        let (t, deg) = record.map_err(|e| fail(format!("row {row}: {e}")))?;
        for (column, value) in [("t_s", t), ("amplitude_deg", deg)] {
            if !value.is_finite() {
                return Err(fail(format!(
                    "row {row}: {column} must be finite, got {value}"
                )));
            }
        }
        if let Some(&(before, _)) = points.last()
            && t < before
        {
            return Err(fail(format!(
                "row {row}: t_s must not decrease (rows sorted by time), got {t} after {before}"
            )));
        }
        points.push((t, deg.to_radians()));
    }
    if points.is_empty() {
        return Err(fail(
            "has no rows after the header; give at least one `t_s,amplitude_deg` row".into(),
        ));
    }
    Ok(points)
}
