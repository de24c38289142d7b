//! `mannhil fmu inspect|linearize`: what a user needs to attach an FMU.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::CliError;
use crate::config::ScenarioConfig;
use crate::fmu::{Fmu, FmuError, FmuOrigin, inspect, linearize};

/// Arguments of `mannhil fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    /// What to do with the FMU.
    #[command(subcommand)]
    pub action: FmuAction,
}

/// The `mannhil fmu` subcommands.
#[derive(Debug, Subcommand)]
pub enum FmuAction {
    /// Print the FMI version, interfaces, step-size limits and every variable
    /// (value reference, causality, variability, initial, type, unit,
    /// dimensions, alias, start).
    Inspect {
        /// The FMU file.
        fmu: PathBuf,
    },
    /// Print `a`, `b`, `b_r` at the operating point (u = 0, s = 0), as TOML for `[plant]`.
    ///
    /// The method is the first the FMU supports. start-values: the states
    /// take start values; fresh instances at plant.x0 ± delta (default
    /// x0 = 0), central differences. fmu-state: FMI 2 with
    /// canGetAndSetFMUstate; held input steps from the saved operating point,
    /// mirrored. identification: otherwise; one run with input doublets, a
    /// least-squares fit. The last two linearize where the FMU starts.
    /// Comment lines name the method, why, and the error estimate (the
    /// largest change of any entry between delta and delta/2).
    Linearize {
        /// The FMU file [default: the config's plant.fmu].
        fmu: Option<PathBuf>,
        /// The config whose `[plant.mapping]`, `plant.x0` and `run.rate_hz` are used.
        #[arg(long)]
        config: PathBuf,
        /// Override a config key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// The perturbation of each state and input, or the size of each input step.
        #[arg(long, default_value_t = 1e-6)]
        delta: f64,
    },
}

/// Runs the subcommand.
pub fn run(args: FmuArgs) -> Result<ExitCode, CliError> {
    match args.action {
        FmuAction::Inspect { fmu } => {
            let fmu = Fmu::open(&fmu, FmuOrigin::Argument).map_err(CliError::input)?;
            print!("{}", inspect(&fmu));
            Ok(ExitCode::SUCCESS)
        }
        FmuAction::Linearize {
            fmu,
            config,
            overrides,
            delta,
        } => {
            let config = ScenarioConfig::load(&config, &overrides).map_err(CliError::input)?;
            let (path, origin) = match (fmu, &config.plant.fmu) {
                (Some(p), _) => (p, FmuOrigin::Argument),
                (None, Some(p)) => (p.clone(), FmuOrigin::Config),
                (None, None) => {
                    return Err(CliError::input(FmuError::Missing {
                        key: "plant.fmu",
                        hint: " (or give the FMU on the command line)",
                    }));
                }
            };
            let fmu = Fmu::open(&path, origin).map_err(CliError::input)?;
            let mapping = config.plant.mapping.clone().unwrap_or_default();
            let lin = linearize(
                &fmu,
                &mapping,
                config.plant.x0.as_deref(),
                (config.period(), config.plant.substeps),
                delta,
            )
            .map_err(CliError::input)?;
            println!(
                "# mannhil fmu linearize {}: x_op = {:?}, u = 0, s = 0, h = {} s, delta = {delta}",
                path.display(),
                lin.x_op,
                config.period()
            );
            print!("{}", lin.to_toml());
            Ok(ExitCode::SUCCESS)
        }
    }
}
