//! `mannhil conform`: a new plant against every protocol clause.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::CliError;
use crate::conform::{Target, conform};

/// Arguments of `mannhil conform`.
#[derive(Debug, Args)]
pub struct ConformArgs {
    /// The plant command (run through `sh -c`, once per clause, with its run
    /// id in $MANNHIL_RUN_ID).
    #[arg(long, value_name = "CMD")]
    pub plant_cmd: String,
    /// The core the plant is pinned to.
    #[arg(long, default_value_t = 0)]
    pub plant_core: usize,
    /// Directory for each clause's plant output (`<clause>.log`).
    #[arg(long, default_value = "runs/conform")]
    pub out: PathBuf,
}

/// Runs the subcommand: exit 0 when every clause passes, 1 otherwise.
pub fn run(args: ConformArgs) -> Result<ExitCode, CliError> {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))
        .map_err(CliError::input)?;
    println!("mannhil conform  {}", args.plant_cmd);
    let target = Target {
        cmd: &args.plant_cmd,
        core: args.plant_core,
        dir: &args.out,
    };
    let verdicts = conform(&target, |v| println!("{}", v.line()));
    let failed = verdicts.iter().filter(|v| v.finding.is_err()).count();
    println!(
        "{} of {} clauses pass; the plant's output per clause is in {}",
        verdicts.len() - failed,
        verdicts.len(),
        args.out.display()
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
