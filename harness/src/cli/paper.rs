//! `mannhil paper`: the paper's experiments over many seeds.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use serde_json::json;

use super::CliError;
use crate::output::{progress_bar, write_json};
use crate::paper::{SCENARIOS, markdown, plot_alpha, reductions, run_experiments};

/// Arguments of `mannhil paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Seeds per scenario (seeds 0..K).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..))]
    pub seeds: u64,
    /// Output directory for paper.md, paper.json and the SVG plots.
    #[arg(long, default_value = "runs/paper")]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: PaperArgs) -> Result<ExitCode, CliError> {
    let _claimed = super::outdir::OutDir::claim(&args.out)?;
    let total = SCENARIOS.len() as u64 * args.seeds;
    let bar = progress_bar(total, "paper");
    let started = Instant::now();
    let (results, series) =
        run_experiments(args.seeds, || bar.inc(1)).map_err(CliError::harness)?;
    bar.finish_and_clear();
    let reductions = reductions(&results);
    let md = markdown(&results, &reductions, args.seeds);
    print!("{md}");
    std::fs::write(args.out.join("paper.md"), &md).map_err(CliError::harness)?;
    write_json(
        &args.out.join("paper.json"),
        &json!({ "seeds": args.seeds, "scenarios": results, "reductions": reductions }),
    )
    .map_err(CliError::harness)?;
    for example in 1..=4 {
        let path = args.out.join(format!("ex{example}_alpha.svg"));
        plot_alpha(&path, example, &series, &[5.0, 25.0], 10.0).map_err(CliError::harness)?;
    }
    println!(
        "{} runs in {:.1} s; wrote {}/{{paper.md,paper.json,ex1..4_alpha.svg}}",
        total,
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
