//! `mannhil simulate`: one scenario's closed loop, offline.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;

use super::CliError;
use super::input::{Use, load_scenario};
use super::outdir::{OutDir, protect_inputs};
use crate::closed_loop::run_closed_loop;
use crate::config::ScenarioConfig;
use crate::output::{self, describe_scenario, progress_bar};
use crate::record::{Metrics, TrajectoryWriter};
use crate::scenario::Scenario;

/// The files `simulate` writes into its `--out`.
const OUTPUTS: [&str; 3] = ["trajectory.csv", "metrics.json", "config.toml"];

/// Arguments of `mannhil simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario config (TOML; see configs/README.md for every key).
    pub config: PathBuf,
    /// Override a config key, e.g. --set controller.N=5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Output directory [default: runs/<config name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not write report.html.
    #[arg(long)]
    pub no_report: bool,
}

/// Writes the resolved `config.toml` into `out` and opens its
/// `trajectory.csv` for the scenario's plant.
fn open_outputs(
    out: &Path,
    config: &ScenarioConfig,
    scenario: &Scenario,
) -> Result<TrajectoryWriter<File>, CliError> {
    std::fs::write(out.join("config.toml"), config.to_toml_string())
        .with_context(|| format!("cannot write {}", out.join("config.toml").display()))
        .map_err(CliError::harness)?;
    let trajectory_path = out.join("trajectory.csv");
    let file = File::create(&trajectory_path)
        .with_context(|| format!("cannot create {}", trajectory_path.display()))
        .map_err(CliError::harness)?;
    let (n, m) = (scenario.plant.model().n(), scenario.plant.model().m());
    TrajectoryWriter::new(file, n, m).map_err(CliError::harness)
}

/// Prints the scenario (its config at `path`), its metrics, the speed of the
/// run and the files written into `out`.
fn print_summary(
    path: &Path,
    config: &ScenarioConfig,
    metrics: &Metrics,
    elapsed: Duration,
    out: &Path,
) {
    println!("mannhil simulate  {}", path.display());
    println!("{}", describe_scenario(config));
    println!("{}", output::metrics_summary(metrics));
    println!(
        "  {} steps in {:.2} s ({:.0} steps/s); {}",
        metrics.steps,
        elapsed.as_secs_f64(),
        metrics.steps as f64 / elapsed.as_secs_f64(),
        output::wrote(out, &OUTPUTS)
    );
}

/// Runs the subcommand.
pub fn run(args: SimulateArgs) -> Result<ExitCode, CliError> {
    let config: ScenarioConfig = load_scenario(&args.config, &args.overrides, Use::Offline)?;
    let mut scenario = Scenario::build(&config).map_err(CliError::input)?;
    let out = args
        .out
        .unwrap_or_else(|| output::default_dir("simulate", &args.config));
    let claimed = OutDir::claim(&out)?;
    protect_inputs(claimed.path(), &[&args.config], &OUTPUTS)?;
    let mut writer = open_outputs(&out, &config, &scenario)?;

    let interrupted = crate::signals::stop_flag().map_err(CliError::harness)?;

    let steps = config.steps();
    let bar = progress_bar(steps, "simulating");
    let started = Instant::now();
    let (metrics, outcome) = run_closed_loop(
        &mut scenario,
        steps,
        config.plant.output_index,
        |row| -> anyhow::Result<()> {
            writer.write(row)?;
            let tick = (row.t * config.run.rate_hz).round() as u64;
            if tick.is_multiple_of(1000) {
                bar.set_position(tick);
                if interrupted.load(Ordering::Relaxed) {
                    anyhow::bail!(crate::signals::interrupted());
                }
            }
            Ok(())
        },
    );
    let elapsed = started.elapsed();
    bar.finish_and_clear();
    writer.flush().map_err(CliError::harness)?;
    output::write_json(&out.join("metrics.json"), &metrics).map_err(CliError::harness)?;

    print_summary(&args.config, &config, &metrics, elapsed, &out);
    crate::html::finish_with_report(&out, args.no_report);
    outcome.map_err(CliError::failed)?;
    if metrics.diverged {
        return Err(CliError::failed(anyhow::anyhow!(
            "the closed loop diverged at t = {} s: {}",
            metrics.diverged_at_s.unwrap_or(f64::NAN),
            metrics.diverged_reason.as_deref().unwrap_or("")
        )));
    }
    Ok(ExitCode::SUCCESS)
}
