//! The hidden subcommands `mannhil plant` and `mannhil controller`: the two
//! processes of a real-time run, started by `mannhil run`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;

use super::CliError;
use crate::config::ScenarioConfig;
use crate::output::write_json;
use crate::run::{Ending, run_controller, run_plant};
use crate::transport::RunId;

/// Arguments of a child process.
#[derive(Debug, Args)]
pub struct ChildArgs {
    /// The scenario config.
    pub config: PathBuf,
    /// The same overrides as the parent.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// The run id (hex) the services live under.
    #[arg(long)]
    pub run_id: RunId,
    /// The run directory to write results into.
    #[arg(long)]
    pub out: PathBuf,
    /// Print a live progress line on stderr.
    #[arg(long)]
    pub progress: bool,
}

fn prepare(args: &ChildArgs) -> Result<(ScenarioConfig, Arc<AtomicBool>), CliError> {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let config = ScenarioConfig::load(&args.config, &args.overrides).map_err(CliError::input)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).map_err(CliError::harness)?;
    Ok((config, stop))
}

/// `mannhil plant`: the built-in plant process.
pub fn plant(args: ChildArgs) -> Result<ExitCode, CliError> {
    let (config, stop) = prepare(&args)?;
    let result = run_plant(&config, args.run_id, &stop);
    write_json(&args.out.join("plant.json"), &result).map_err(CliError::harness)?;
    Ok(exit_for(result.ending))
}

/// `mannhil controller`: the controller process.
pub fn controller(args: ChildArgs) -> Result<ExitCode, CliError> {
    let (config, stop) = prepare(&args)?;
    let result = run_controller(&config, args.run_id, &args.out, &stop, args.progress);
    write_json(&args.out.join("controller.json"), &result).map_err(CliError::harness)?;
    Ok(exit_for(result.ending))
}

/// A child's exit code says how its part of the run ended (the same table
/// as `mannhil run`); the parent reads the result file, not the code.
fn exit_for(ending: Ending) -> ExitCode {
    ExitCode::from(ending.verdict().code())
}
