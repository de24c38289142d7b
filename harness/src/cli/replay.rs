//! `mannhil replay`: a recorded real-time run re-run exactly, then with every
//! control on time and with its misses made longer.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;

use super::CliError;
use crate::output::write_json;
use crate::record::TrajectoryWriter;
use crate::replay::{
    Counterfactual, RecordedRun, ReplayReport, TimelineCost, cost_table, first_difference,
    replay_run,
};
use crate::scenario::nominal_model;

/// Arguments of `mannhil replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The directory of a recorded real-time run (`mannhil run`'s `--out`).
    pub run_dir: PathBuf,
    /// Also replay with every run of held ticks made K times as long (repeatable).
    #[arg(long = "stretch", value_name = "K", value_delimiter = ',', value_parser = clap::value_parser!(u32).range(2..=1000))]
    pub stretch: Vec<u32>,
    /// Output directory [default: RUN_DIR/replay].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Replays the run as it ran into `out/trajectory.csv` and compares it with
/// the run's own.
fn replay_as_run(
    run: &RecordedRun,
    out: &Path,
) -> Result<(TimelineCost, u64, Option<String>), CliError> {
    let path = out.join("trajectory.csv");
    let file = File::create(&path).map_err(CliError::harness)?;
    let model = nominal_model(&run.config).map_err(CliError::input)?;
    let (n, m) = (model.n(), model.m());
    let mut writer = TrajectoryWriter::new(file, n, m).map_err(CliError::harness)?;
    let mut rows = 0;
    let replayed = replay_run(run, Counterfactual::AsRun, |row| {
        rows += 1;
        Ok(writer.write(row)?)
    })
    .map_err(CliError::failed)?;
    writer.flush().map_err(CliError::harness)?;
    let difference =
        first_difference(&path, &run.dir.join("trajectory.csv")).map_err(CliError::harness)?;
    let cost = TimelineCost::of(Counterfactual::AsRun.label(), &run.timeline, &replayed);
    Ok((cost, rows, difference))
}

/// Runs the subcommand.
pub fn run(args: ReplayArgs) -> Result<ExitCode, CliError> {
    let run = RecordedRun::load(&args.run_dir).map_err(CliError::input)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.run_dir.join("replay"));
    let _claimed = super::outdir::OutDir::claim(&out)?;
    let started = Instant::now();
    let (as_run, rows, difference) = replay_as_run(&run, &out)?;
    let mut timelines = vec![as_run];
    let others = std::iter::once(Counterfactual::Ideal)
        .chain(args.stretch.iter().map(|&k| Counterfactual::Stretched(k)));
    for which in others {
        let replayed = replay_run(&run, which, |_| Ok(())).map_err(CliError::failed)?;
        let timeline = which.timeline(&run.timeline);
        timelines.push(TimelineCost::of(which.label(), &timeline, &replayed));
    }
    let report = ReplayReport::new(
        &args.run_dir,
        rows,
        difference.clone(),
        &run.timeline,
        timelines,
    );
    write_json(&out.join("replay.json"), &report).map_err(CliError::harness)?;
    print_report(&report, &run, started.elapsed().as_secs_f64(), &out);
    match difference {
        None => Ok(ExitCode::SUCCESS),
        Some(d) => Err(CliError::failed(anyhow::anyhow!(
            "the replay's trajectory differs from the run's: {d}"
        ))),
    }
}

/// Prints what the replay found.
fn print_report(report: &ReplayReport, run: &RecordedRun, seconds: f64, out: &Path) {
    println!("mannhil replay  {}", report.run);
    let t = &run.timeline;
    let runs = t.held_runs();
    println!(
        "  {} ticks ({} clock): the plant held an older control over {} ({} runs, longest {}); the controller never saw {}",
        t.ticks(),
        run.clock,
        t.held(),
        runs.len(),
        runs.iter().map(|r| r.1).max().unwrap_or(0),
        report.unseen_ticks,
    );
    match &report.first_difference {
        None => println!(
            "  trajectory: identical to the run's trajectory.csv, byte for byte ({} rows)",
            report.rows
        ),
        Some(d) => println!("  trajectory: DIFFERS from the run's trajectory.csv at {d}"),
    }
    println!(
        "  what the timing cost the control, per change window (Δ: against every control on time):"
    );
    print!("{}", cost_table(report));
    println!(
        "  {} replays in {seconds:.2} s; wrote {}/{{trajectory.csv,replay.json}}",
        report.timelines.len(),
        out.display()
    );
}
