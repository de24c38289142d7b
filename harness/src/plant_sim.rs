//! The plant a closed loop steps: the built-in RK4 plant or an FMU
//! (`plant.model = "fmu"`). The one seam between the loops (`closed_loop`,
//! `run::plant`) and the kinds of plant.

use plant::{Change, LinearModel, Plant, Uncertainty, UncertaintyForm};

use crate::config::{PlantModel, ScenarioConfig};
use crate::fmu::{Fmu, FmuError, FmuOrigin, FmuPlant, StepFailure};

/// A plant being simulated.
#[allow(clippy::large_enum_variant)] // one per process, never moved in the loop
pub enum PlantSim {
    /// The built-in linear plant with its uncertainty, integrated by RK4.
    Linear(Plant),
    /// An FMU (Co-Simulation, or Model Exchange integrated by mannhil).
    Fmu(FmuPlant),
}

impl PlantSim {
    /// The FMU plant of a `model = "fmu"` config, designed-for model `nominal`.
    pub fn fmu(config: &ScenarioConfig, nominal: LinearModel) -> Result<PlantSim, FmuError> {
        let p = &config.plant;
        let path = p.fmu.as_ref().expect("validated: fmu needs plant.fmu");
        let fmu = Fmu::open(path, FmuOrigin::Config)?;
        let mapping = p.mapping.clone().unwrap_or_default();
        let x0 = p.x0.as_deref();
        let integrates = config.controller.options.integrate_error;
        let timing = (config.period(), p.substeps);
        let plant = FmuPlant::new(fmu, &mapping, nominal, x0, timing, integrates)?;
        Ok(PlantSim::Fmu(plant))
    }

    /// A stand-in for processes that never step the plant (the controller):
    /// the nominal model at rest, carrying the metrics' change times.
    pub fn stand_in(
        config: &ScenarioConfig,
        nominal: LinearModel,
    ) -> Result<PlantSim, plant::PlantError> {
        let times = match (&config.plant.model, &config.plant.mapping) {
            (PlantModel::Fmu, Some(m)) => m.change_times_s.clone(),
            (PlantModel::External, _) => config.plant.change_times_s.clone().unwrap_or_default(),
            _ => Vec::new(),
        };
        let changes: Vec<Change> = times
            .iter()
            .map(|&at| Change::Scale { at, factor: 1.0 })
            .collect();
        let uncertainty = Uncertainty::new(UncertaintyForm::Zero, 0.0, &changes)?;
        Ok(PlantSim::Linear(Plant::new(
            nominal,
            uncertainty,
            1,
            config.period(),
        )?))
    }

    /// The current state `x_k`.
    pub fn state(&self) -> &[f64] {
        match self {
            PlantSim::Linear(p) => p.state(),
            PlantSim::Fmu(p) => p.state(),
        }
    }

    /// `t_k`, s.
    pub fn time(&self) -> f64 {
        match self {
            PlantSim::Linear(p) => p.time(),
            PlantSim::Fmu(p) => p.time(),
        }
    }

    /// The control period `h`, s.
    pub fn period(&self) -> f64 {
        match self {
            PlantSim::Linear(p) => p.period(),
            PlantSim::Fmu(p) => p.period(),
        }
    }

    /// The model the controller is designed for (the simulated one for `Linear`).
    pub fn model(&self) -> &LinearModel {
        match self {
            PlantSim::Linear(p) => p.model(),
            PlantSim::Fmu(p) => p.nominal(),
        }
    }

    /// When the uncertainty changes abruptly, s (for the metrics).
    pub fn change_times(&self) -> &[f64] {
        match self {
            PlantSim::Linear(p) => p.uncertainty().change_times(),
            PlantSim::Fmu(p) => p.change_times(),
        }
    }

    /// The true `f_t(x_k)` now (an FMU's mapped output, else 0).
    pub fn uncertainty_now(&self) -> f64 {
        match self {
            PlantSim::Linear(p) => p.uncertainty_now(),
            PlantSim::Fmu(p) => p.uncertainty_now(),
        }
    }

    /// Integrates one period with `u` and `s` held.
    #[inline]
    pub fn advance(&mut self, u: &[f64], s: f64) -> Result<(), StepFailure> {
        match self {
            PlantSim::Linear(p) => {
                p.advance(u, s);
                Ok(())
            }
            PlantSim::Fmu(p) => p.advance(u, s),
        }
    }

    /// FMI calls that returned `Warning` (0 for the built-in plant).
    pub fn warnings(&self) -> u64 {
        match self {
            PlantSim::Linear(_) => 0,
            PlantSim::Fmu(p) => p.warnings(),
        }
    }
}
