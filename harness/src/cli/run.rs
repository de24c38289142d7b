//! `mannhil run`: a real-time run of one scenario (the parent process).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use super::CliError;
use super::input::{Use, check_scenario};
use super::outdir::{OutDir, protect_inputs};
use crate::config::{HostLimits, ScenarioConfig};
use crate::output::{self, describe_scenario};
use crate::run::{OUTPUTS, PlantChoice, RunRequest, RunTiming, Verdict, run_in_dir};

/// `--plant`: which plant closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantArg {
    /// The built-in plant process (the config's `plant.model`).
    Builtin,
    /// An external simulator speaking docs/protocol.md attaches instead.
    External,
    /// The built-in plant runs as `mannhil plant-node` on another host
    /// (exactly `--set plant.remote=true`; see --run-id).
    Remote,
}

/// Arguments of `mannhil run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario config (TOML; see configs/README.md).
    pub config: PathBuf,
    /// Override a config key, e.g. --set run.rate_hz=5000 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Run directory [default: runs/run-<config name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Use an external plant instead of the built-in one: exactly
    /// `--set plant.model=external`. Started by hand, it needs only the run
    /// id printed (docs/protocol.md).
    #[arg(long, value_enum)]
    pub plant: Option<PlantArg>,
    /// Start this external plant command (through `sh -c`, pinned to
    /// run.plant_core, run id in $MANNHIL_RUN_ID, output in plant-cmd.log);
    /// the same as plant.cmd. Implies --plant external.
    #[arg(long, value_name = "CMD")]
    pub plant_cmd: Option<String>,
    /// Do not write report.html.
    #[arg(long)]
    pub no_report: bool,
    /// The run id (hex) to use instead of a fresh one: the one a
    /// `mannhil plant-node` on another host was started with.
    #[arg(long, value_name = "HEX")]
    pub run_id: Option<crate::transport::RunId>,
}

/// Runs the subcommand.
pub fn run(args: RunArgs) -> Result<ExitCode, CliError> {
    let overrides = plant_overrides(&args.overrides, args.plant, args.plant_cmd.as_deref());
    let config = ScenarioConfig::load(&args.config, &overrides).map_err(CliError::input)?;
    RunTiming::resolve(&config.run).map_err(CliError::input)?;
    let plant = PlantChoice::of(&config);
    let external = plant != PlantChoice::Builtin;
    check_scenario(&config, Use::Realtime { external }, &HostLimits::read())
        .map_err(CliError::input)?;
    let out = args
        .out
        .unwrap_or_else(|| output::default_dir("run", &args.config));
    let claimed = OutDir::claim(&out)?;
    protect_inputs(claimed.path(), &[&args.config], &OUTPUTS)?;
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    println!("mannhil run  {}", args.config.display());
    println!("{}", describe_scenario(&config));
    let report = run_in_dir(&RunRequest {
        config: &config,
        out: &out,
        plant,
        stop: stop.clone(),
        run_id: args.run_id,
    })
    .inspect_err(|_| crate::html::finish_with_report(&out, args.no_report))
    .map_err(CliError::harness)?;
    if let Ok(text) = std::fs::read_to_string(out.join("metrics.json"))
        && let Ok(metrics) = serde_json::from_str(&text)
    {
        println!("{}", output::metrics_summary(&metrics));
    }
    print!("{}", report.summary());
    println!("  {}", output::wrote(&out, &OUTPUTS));
    crate::html::finish_with_report(&out, args.no_report);
    match report.verdict() {
        Verdict::Success => Ok(ExitCode::SUCCESS),
        Verdict::BadInput => Err(CliError::input(anyhow::anyhow!(
            "the plant refused its input: {}",
            report.errors.join("; ")
        ))),
        verdict => Err(CliError::with_code(
            verdict.code(),
            anyhow::anyhow!("the run is incomplete: {}", report.errors.join("; ")),
        )),
    }
}

/// The `--set` overrides with `--plant` and `--plant-cmd` as the config keys
/// they stand for (`plant.model`, `plant.cmd`), so that each is exactly its key.
pub fn plant_overrides(sets: &[String], plant: Option<PlantArg>, cmd: Option<&str>) -> Vec<String> {
    let mut all = sets.to_vec();
    match plant {
        Some(PlantArg::External) => all.push("plant.model=\"external\"".into()),
        Some(PlantArg::Remote) => all.push("plant.remote=true".into()),
        Some(PlantArg::Builtin) | None => {}
    }
    if let Some(cmd) = cmd {
        let quoted = toml::Value::String(cmd.to_owned()).to_string();
        all.push(format!("plant.cmd={quoted}"));
    }
    all
}
