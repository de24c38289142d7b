//! `mannhil margin`: the timing margins of one or more controllers, by
//! faults injected into the offline loop.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use clap::Args;
use serde_json::json;

use super::CliError;
use super::input::{Use, load_scenario};
use crate::margin::{
    MarginSettings, SearchError, margin_rows, markdown_table, plot_margins, terminal_table,
};
use crate::output::{controller_label, progress_bar, write_json};

/// Arguments of `mannhil margin`.
#[derive(Debug, Args)]
pub struct MarginArgs {
    /// The scenario configs, one pair of columns each (e.g. a MANN and its NN).
    #[arg(required = true)]
    pub configs: Vec<PathBuf>,
    /// Override a config key in every config, e.g. --set run.rate_hz=100 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// The faults to sweep, comma-separated: delay, jitter, misses, bursts.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "delay,jitter,misses,bursts"
    )]
    pub faults: Vec<crate::margin::FaultKind>,
    /// The largest growth rate of the tracking error's envelope still called
    /// stable, 1/s (fitted over the run's second half, or after its last change).
    #[arg(long, default_value_t = 0.01, value_parser = non_negative, allow_negative_numbers = true)]
    pub growth_limit: f64,
    /// The allowed increase of the peak deviation over the fault-free run, percent.
    #[arg(long, default_value_t = 10.0, value_parser = non_negative, allow_negative_numbers = true)]
    pub peak_pct: f64,
    /// Ticks from one burst of misses to the next.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..))]
    pub burst_every: u32,
    /// The seed of the random faults (jitter, misses).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory for margin.md, margin.json and margin.svg.
    #[arg(long, default_value = "runs/margin")]
    pub out: PathBuf,
}

/// A finite number ≥ 0.
fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a finite number >= 0")),
    }
}

/// Runs the subcommand.
pub fn run(args: MarginArgs) -> Result<ExitCode, CliError> {
    let mut configs = Vec::new();
    for path in &args.configs {
        let config = load_scenario(path, &args.overrides, Use::Offline)?;
        configs.push((controller_label(&config), config));
    }
    let _claimed = super::outdir::OutDir::claim(&args.out)?;
    let settings = MarginSettings {
        kinds: args.faults.clone(),
        growth_limit: args.growth_limit,
        peak_pct: args.peak_pct,
        burst_every: args.burst_every,
        seed: args.seed,
    };
    let trials = AtomicU64::new(0);
    let bar = progress_bar(0, "faulted runs");
    let started = Instant::now();
    let rows = std::thread::scope(|scope| {
        let search = scope.spawn(|| margin_rows(&configs, &settings, &trials));
        while !search.is_finished() {
            bar.set_position(trials.load(Ordering::Relaxed));
            std::thread::sleep(Duration::from_millis(200));
        }
        search.join().expect("the search does not panic")
    })
    .map_err(|e| match e {
        SearchError::BaselineUnstable { .. } => CliError::input(e),
        _ => CliError::failed(e),
    })?;
    bar.finish_and_clear();
    print!("{}", terminal_table(&rows, args.peak_pct));
    let md = markdown_table(&rows, args.peak_pct);
    std::fs::write(args.out.join("margin.md"), &md).map_err(CliError::harness)?;
    let json = json!({
        "configs": args.configs,
        "growth_limit_per_s": args.growth_limit,
        "peak_pct": args.peak_pct,
        "burst_every": args.burst_every,
        "seed": args.seed,
        "rows": rows,
    });
    write_json(&args.out.join("margin.json"), &json).map_err(CliError::harness)?;
    plot_margins(&args.out.join("margin.svg"), &rows).map_err(CliError::harness)?;
    println!(
        "  {} faulted runs in {:.1} s; stable: no divergence and an error envelope growing at most {} /s; wrote {}/{{margin.md,margin.json,margin.svg}}",
        trials.load(Ordering::Relaxed),
        started.elapsed().as_secs_f64(),
        args.growth_limit,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
