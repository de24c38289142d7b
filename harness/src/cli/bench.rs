//! `mannhil bench`: the sweep of real runs beside the transport's floor, or
//! (`--scaling`) the in-process step time over `N` and `n_s`; either compared
//! with a saved baseline.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use controller::ControllerKind;

use super::CliError;
use super::input::writable_file;
use super::outdir::OutDir;
use crate::bench::{
    Baseline, Size, compare, format_comparison, parse_clock, parse_kind, parse_rate, parse_size,
    parse_wait,
};
use crate::config::{ClockMode, WaitMode};

mod scaling;
mod sweep;

fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} must be a number > 0")),
    }
}

/// Arguments of `mannhil bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Loop rates, e.g. 500,1k,10k [default: 1k,5k,10k; with --quick 1k,5k].
    #[arg(long, value_delimiter = ',', value_parser = parse_rate)]
    pub rates: Option<Vec<f64>>,
    /// Controller sizes N:n_s [default: 4:1].
    #[arg(long, value_delimiter = ',', value_parser = parse_size)]
    pub sizes: Option<Vec<Size>>,
    /// Seconds of each run [default: 10; with --quick 2].
    #[arg(long, value_parser = positive)]
    pub duration: Option<f64>,
    /// Wait modes: poll, event [default: poll].
    #[arg(long, value_delimiter = ',', value_parser = parse_wait)]
    pub wait: Option<Vec<WaitMode>>,
    /// Controllers: mann, nn [default: mann].
    #[arg(long, value_delimiter = ',', value_parser = parse_kind)]
    pub controller: Option<Vec<ControllerKind>>,
    /// Clocks: realtime, lockstep [default: realtime]. A lockstep row runs
    /// the same point with the plant waiting for each control: its
    /// `compute` is the step never cold, side by side with the real-time one.
    #[arg(long, value_delimiter = ',', value_parser = parse_clock)]
    pub clock: Option<Vec<ClockMode>>,
    /// A sweep (or scaling grid) that finishes in under a minute.
    #[arg(long)]
    pub quick: bool,
    /// Time the controller step in process over N and n_s instead of sweeping runs.
    #[arg(long)]
    pub scaling: bool,
    /// The base config every point overrides.
    #[arg(long, default_value = "configs/ex1_mann_n4.toml")]
    pub config: PathBuf,
    /// Override a base-config key, e.g. --set run.realtime_priority=true (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Also run every point on an external plant: this config's scenario,
    /// started by --plant-cmd, each run next to the built-in plant's under
    /// the same floor (the plant-step column compares the two plants' own
    /// step), e.g. --plant-config configs/jsbsim_747_mann.toml
    /// --plant-cmd "$PY -m mannhil_plant.jsbsim_747 --autothrottle --events".
    #[arg(long, value_name = "CONFIG", requires = "plant_cmd")]
    pub plant_config: Option<PathBuf>,
    /// The command that starts --plant-config's plant (its plant.cmd).
    #[arg(long, value_name = "CMD", requires = "plant_config")]
    pub plant_cmd: Option<String>,
    /// Also run every point over Zenoh (the built-in plant, loopback TCP,
    /// `run.transport = "zenoh"`), each next to its iceoryx2 run, with the
    /// runs' path over Zenoh as its floor.
    #[arg(long)]
    pub zenoh: bool,
    /// Also run every point with `run.record = false`, next to the recording
    /// run: what streaming every tick to disk costs the loop (misses and round
    /// trip side by side, same floor).
    #[arg(long)]
    pub without_recording: bool,
    /// Also measure the runs' path over Zenoh to a `mannhil floor-echo`
    /// listening at this endpoint on another host: the network's floor, a
    /// row beside the loopback floors, e.g. --floor-peer tcp/10.0.0.1:7450.
    #[arg(long, value_name = "ENDPOINT")]
    pub floor_peer: Option<String>,
    /// Also run every point over Zenoh against the built-in plant of a
    /// `mannhil plant-node --serve` listening at this endpoint on another
    /// host (rows `zenoh-peer`), each asking the node for its run first,
    /// e.g. --plant-peer tcp/10.0.0.1:7447; with --floor-peer, their ratio
    /// divides by the network's floor.
    #[arg(long, value_name = "ENDPOINT")]
    pub plant_peer: Option<String>,
    /// Output directory: one run directory per point, the table, the plots.
    #[arg(long, default_value = "runs/bench")]
    pub out: PathBuf,
    /// Round trips per floor measurement [default: 100000; with --quick 20000].
    #[arg(long, value_parser = clap::value_parser!(u64).range(100..))]
    pub floor_iterations: Option<u64>,
    /// Save this bench's numbers as a baseline.
    #[arg(long, value_name = "FILE")]
    pub save_baseline: Option<PathBuf>,
    /// Compare with a saved baseline; exit 1 on a regression.
    #[arg(long, value_name = "FILE")]
    pub baseline: Option<PathBuf>,
    /// A metric regresses when new / baseline exceeds this ratio.
    #[arg(long, default_value_t = 1.25, value_parser = positive)]
    pub threshold: f64,
    /// Do not write report.html (the sweep's and each row's).
    #[arg(long)]
    pub no_report: bool,
}

/// What a bench produced, before the baseline steps.
struct Measured {
    baseline: Baseline,
    incomplete: Vec<String>,
}

fn create_out(out: &Path) -> Result<OutDir, CliError> {
    OutDir::claim(out)
}

fn harness(context: &str) -> impl FnOnce(anyhow::Error) -> CliError + '_ {
    move |e| CliError::harness(e.context(context.to_string()))
}

fn compare_with(
    path: &Path,
    old: &Baseline,
    new: &Baseline,
    threshold: f64,
) -> Result<bool, CliError> {
    let compared = compare(old, new, threshold, path).map_err(CliError::input)?;
    println!(
        "compared with {} ({}, measured on {} at unix {}):",
        path.display(),
        old.kind,
        old.host,
        old.measured_unix_s
    );
    print!("{}", format_comparison(&compared, threshold));
    Ok(compared.iter().any(|c| c.regression))
}

/// Runs the subcommand: 0 done, 1 a regression against the baseline, 2 bad
/// input, 3 the harness failed (including a run that did not complete).
pub fn run(args: BenchArgs) -> Result<ExitCode, CliError> {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let old = args
        .baseline
        .as_deref()
        .map(Baseline::load)
        .transpose()
        .map_err(CliError::input)?;
    if let Some(path) = &args.save_baseline {
        writable_file("--save-baseline", path)?;
    }
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    let measured = if args.scaling {
        scaling::scaling(&args)?
    } else {
        sweep::sweep(&args, stop)?
    };
    if let Some(path) = &args.save_baseline {
        measured.baseline.save(path).map_err(CliError::harness)?;
        println!("saved the baseline to {}", path.display());
    }
    let regressed = match (&old, &args.baseline) {
        (Some(old), Some(path)) => compare_with(path, old, &measured.baseline, args.threshold)?,
        _ => false,
    };
    if !measured.incomplete.is_empty() {
        return Err(CliError::harness(anyhow::anyhow!(
            "runs did not complete: {}",
            measured.incomplete.join(", ")
        )));
    }
    if regressed {
        return Err(CliError::failed(anyhow::anyhow!(
            "a metric regressed beyond {}x the baseline",
            args.threshold
        )));
    }
    Ok(ExitCode::SUCCESS)
}

/// Fails fast (exit 3) when no `mannhil plant-node --serve` answers at `peer`.
fn probe_plant_peer(peer: &str) -> Result<(), CliError> {
    let settings = crate::transport::zenoh::ZenohSettings {
        connect: vec![peer.to_owned()],
        ..Default::default()
    };
    crate::transport::zenoh::serve::probe(&settings, std::time::Duration::from_secs(10)).map_err(
        |e| CliError::harness(anyhow::Error::new(e).context(format!("--plant-peer {peer}"))),
    )
}
