//! The hidden subcommands `mannhil plant` and `mannhil controller`: the two
//! processes of a real-time run, started by `mannhil run`.
//!
//! A child reads the resolved config its parent writes to its stdin (never
//! the user's file, which may have changed or been a drained pipe) and dies
//! with its parent: `PR_SET_PDEATHSIG` asks the kernel for SIGKILL when the
//! parent goes, and the parent's pid is checked right after, in case it went
//! before the request was made.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use clap::Args;

use super::CliError;
use crate::config::ScenarioConfig;
use crate::output::write_json;
use crate::run::{Ending, run_controller, run_plant};
use crate::transport::RunId;

/// Where a child's config comes from, as its errors name it.
const CONFIG_ORIGIN: &str = "the resolved config from the parent (stdin)";

/// Arguments of a child process.
#[derive(Debug, Args)]
pub struct ChildArgs {
    /// The pid of the `mannhil run` parent; the child ends when it does.
    #[arg(long)]
    pub parent_pid: i32,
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

/// Asks the kernel to SIGKILL this process when its parent ends, then checks
/// that the parent is still `parent_pid` (it may have ended before).
pub fn die_with_parent(parent_pid: i32) -> anyhow::Result<()> {
    // SAFETY: prctl(PR_SET_PDEATHSIG, sig) takes a signal number only.
    let set = unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL, 0, 0, 0) };
    if set != 0 {
        return Err(std::io::Error::last_os_error()).context("prctl(PR_SET_PDEATHSIG)");
    }
    // SAFETY: getppid has no arguments and cannot fail.
    let parent = unsafe { libc::getppid() };
    if parent != parent_pid {
        anyhow::bail!(
            "the parent mannhil process {parent_pid} has already ended (parent is now {parent}); not starting"
        );
    }
    Ok(())
}

fn prepare(args: &ChildArgs) -> Result<(ScenarioConfig, Arc<AtomicBool>), CliError> {
    die_with_parent(args.parent_pid).map_err(CliError::harness)?;
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .with_context(|| format!("reading {CONFIG_ORIGIN}"))
        .map_err(CliError::harness)?;
    let config = ScenarioConfig::from_resolved_toml(&text, Path::new(CONFIG_ORIGIN))
        .map_err(CliError::input)?;
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    Ok((config, stop))
}

/// `mannhil plant`: the built-in plant process.
pub fn plant(args: ChildArgs) -> Result<ExitCode, CliError> {
    let (config, stop) = prepare(&args)?;
    let transport = crate::run::local_plant_transport(&config);
    let result = run_plant(&config, args.run_id, transport, stop);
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
