//! `mannhil report DIR…`: (re)writes the HTML page of a directory, or compares runs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::CliError;
use crate::html::{DirKind, dir_kind, write_comparison, write_report};

/// Arguments of `mannhil report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A run, simulate, bench or check directory; two or more run or simulate
    /// directories are compared side by side.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where the comparison page goes [default: compare.html in the current directory].
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Runs the subcommand: 0 written, 2 a DIR that is not a mannhil directory, 3 I/O.
pub fn run(args: ReportArgs) -> Result<ExitCode, CliError> {
    let mut kinds = Vec::new();
    for dir in &args.dirs {
        recover_if_lost(dir)?;
        kinds.push(dir_kind(dir).map_err(CliError::input)?);
    }
    if args.dirs.len() == 1 {
        if args.out.is_some() {
            return Err(CliError::input(anyhow::anyhow!(
                "--out is for comparisons (two or more DIRs); one DIR's page is always DIR/report.html"
            )));
        }
        let path = write_report(&args.dirs[0]).map_err(CliError::harness)?;
        println!("  report {}", path.display());
        return Ok(ExitCode::SUCCESS);
    }
    for (dir, kind) in args.dirs.iter().zip(&kinds) {
        if !matches!(kind, DirKind::Run | DirKind::Simulate) {
            return Err(CliError::input(anyhow::anyhow!(
                "DIR `{}` is a {kind:?} directory: only run and simulate directories can be compared",
                dir.display()
            )));
        }
    }
    let out = args.out.unwrap_or_else(|| PathBuf::from("compare.html"));
    let path = write_comparison(&args.dirs, &out).map_err(CliError::harness)?;
    println!("  report {}", path.display());
    Ok(ExitCode::SUCCESS)
}

/// Rebuilds the `report.json` of a run directory whose parent died before
/// writing it, from the files the run streamed, marked incomplete.
fn recover_if_lost(dir: &std::path::Path) -> Result<(), CliError> {
    if !crate::run::needs_recovery(dir) {
        return Ok(());
    }
    let report = crate::run::recover_report(dir).map_err(CliError::input)?;
    let path = dir.join("report.json");
    crate::output::write_json(&path, &report).map_err(CliError::harness)?;
    println!(
        "  recovered {} from the streamed ticks.csv and misses.csv ({} steps, {} misses): incomplete",
        path.display(),
        report.steps,
        report.deadline.as_ref().map_or(0, |d| d.misses)
    );
    Ok(())
}
