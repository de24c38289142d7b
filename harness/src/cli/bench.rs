//! `mannhil bench`: the sweep of real runs beside the transport's floor, or
//! (`--scaling`) the in-process step time over `N` and `n_s`; either compared
//! with a saved baseline.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use clap::Args;
use controller::ControllerKind;
use serde_json::json;

use super::CliError;
use super::input::{Use, check_scenario, writable_file};
use super::outdir::OutDir;
use crate::bench::{
    Baseline, BenchPlant, FLOOR_MAX_AGE_S, FloorGroup, ScalingGrid, Size, SweepError, SweepPlan,
    compare, fit_scaling, format_comparison, format_table, matrix, parse_kind, parse_rate,
    parse_size, parse_wait, plan_runs, plot_percentiles, plot_scaling, read_tagged, run_scaling,
    run_sweep, state_payload_bytes, write_csv,
};
use crate::config::HostLimits;
use crate::config::WaitMode;
use crate::host::HostFingerprint;
use crate::output::{progress_bar, write_json};
use crate::run::PlantChoice;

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

/// The built-in plant of --config; unrecorded too with --without-recording,
/// over Zenoh too with --zenoh, and --plant-config's plant when given.
fn bench_plants(args: &BenchArgs) -> Vec<BenchPlant> {
    let mut plants = vec![BenchPlant {
        label: "builtin".into(),
        base: args.config.clone(),
        overrides: Vec::new(),
    }];
    if args.without_recording {
        plants.push(BenchPlant {
            label: "unrecorded".into(),
            base: args.config.clone(),
            overrides: vec!["run.record=false".into()],
        });
    }
    if args.zenoh {
        plants.push(BenchPlant {
            label: "zenoh".into(),
            base: args.config.clone(),
            overrides: vec!["run.transport=zenoh".into()],
        });
    }
    if let Some(peer) = &args.plant_peer {
        plants.push(BenchPlant {
            label: "zenoh-peer".into(),
            base: args.config.clone(),
            overrides: vec![
                "run.transport=zenoh".into(),
                "plant.remote=true".into(),
                "run.zenoh.listen=[]".into(),
                format!("run.zenoh.connect=[{}]", toml::Value::String(peer.clone())),
            ],
        });
    }
    if let (Some(config), Some(cmd)) = (&args.plant_config, &args.plant_cmd) {
        plants.push(BenchPlant {
            label: crate::output::config_stem(config),
            base: config.clone(),
            overrides: super::run::plant_overrides(&[], None, Some(cmd)),
        });
    }
    plants
}

fn sweep(args: &BenchArgs, stop: Arc<AtomicBool>) -> Result<Measured, CliError> {
    let q = args.quick;
    let rates = args.rates.clone().unwrap_or_else(|| {
        if q {
            vec![1e3, 5e3]
        } else {
            vec![1e3, 5e3, 1e4]
        }
    });
    let sizes = args.sizes.clone().unwrap_or_else(|| {
        vec![Size {
            n_hidden: 4,
            n_s: 1,
        }]
    });
    let waits = args.wait.clone().unwrap_or_else(|| vec![WaitMode::Poll]);
    let kinds = args
        .controller
        .clone()
        .unwrap_or_else(|| vec![ControllerKind::Mann]);
    let duration_s = args.duration.unwrap_or(if q { 2.0 } else { 10.0 });
    let floor_iterations = args
        .floor_iterations
        .unwrap_or(if q { 20_000 } else { 100_000 }) as usize;
    let points = matrix(&rates, &sizes, &waits, &kinds);
    let runs = plan_runs(&bench_plants(args), &args.overrides, &points, duration_s)
        .map_err(CliError::input)?;
    let host = HostLimits::read();
    for run in &runs {
        let external = PlantChoice::of(&run.config) != PlantChoice::Builtin;
        check_scenario(&run.config, Use::Realtime { external }, &host)
            .with_context(|| format!("bench point {}", run.label()))
            .map_err(CliError::input)?;
    }
    for (flag, peer) in [
        ("floor-peer", &args.floor_peer),
        ("plant-peer", &args.plant_peer),
    ] {
        let Some(peer) = peer else { continue };
        let settings = crate::transport::zenoh::ZenohSettings {
            connect: vec![peer.clone()],
            ..Default::default()
        };
        if let Err((_, value, why)) = settings.check() {
            return Err(CliError::input(anyhow::anyhow!("--{flag} {value}: {why}")));
        }
    }
    if let Some(peer) = &args.plant_peer {
        probe_plant_peer(peer)?;
    }
    let _claimed = create_out(&args.out)?;
    let plan = SweepPlan {
        runs,
        floor_iterations,
        floor_peer: args.floor_peer.clone(),
        out: args.out.clone(),
    };
    println!(
        "mannhil bench  {} points × {duration_s} s from {}; floor: {} B iceoryx2 and UDP ping-pong, {floor_iterations} round trips back to back, and the runs' own path (their services, messages, pacing and waits, nothing computed) paced at the rate for up to 5 s (over Zenoh too with --zenoh), right before each run, and the run's own path again right after it",
        plan.runs.len(),
        args.config.display(),
        state_payload_bytes()
    );
    // Before the floor measurement pins this thread.
    let host = HostFingerprint::read();
    let bar = progress_bar(plan.runs.len() as u64, "bench");
    let groups = run_sweep(&plan, stop, |what, done| {
        bar.set_position(done as u64);
        bar.set_message(what.to_string());
    })
    .map_err(|e| match e {
        SweepError::Config { .. } => CliError::input(e),
        _ => CliError::harness(e),
    })?;
    bar.finish_and_clear();
    println!(
        "(ns; misses by cause as the columns say, docs/timing.md; the ratio is the runs' transport legs (round trip less turnaround, tick by tick) over the lower of their path's paced floors right before and right after the run, flagged BELOW THE FLOOR under 0.9 at p50)"
    );
    print!("{}", format_table(&groups));
    write_sweep(args, &groups, duration_s, &host)?;
    let incomplete = groups
        .iter()
        .flat_map(|g| &g.rows)
        .filter(|r| !r.complete)
        .map(|r| format!("{} ({})", r.scenario, r.dir.display()))
        .collect();
    Ok(Measured {
        baseline: Baseline::of_sweep(&groups),
        incomplete,
    })
}

fn write_sweep(
    args: &BenchArgs,
    groups: &[FloorGroup],
    duration_s: f64,
    host: &HostFingerprint,
) -> Result<(), CliError> {
    let out = &args.out;
    write_json(
        &out.join("bench.json"),
        &json!({
            "kind": "sweep",
            "base_config": args.config,
            "plant_config": args.plant_config,
            "plant_cmd": args.plant_cmd,
            "zenoh": args.zenoh,
            "floor_peer": args.floor_peer,
            "plant_peer": args.plant_peer,
            "without_recording": args.without_recording,
            "duration_s": duration_s,
            "floor_payload_bytes": state_payload_bytes(),
            "floor_max_age_s": FLOOR_MAX_AGE_S,
            "overhead": "transport_legs (each tick's round trip less the controller's turnaround) / the same legs of the runs' path paced at the same rate and waiting as they wait, with nothing computed, at p50 and p99",
            "host": host,
            "groups": groups,
        }),
    )
    .map_err(harness("writing bench.json"))?;
    write_csv(groups, &out.join("bench.csv"))
        .map_err(|e| harness("writing bench.csv")(e.into()))?;
    let mut by_rate: std::collections::BTreeMap<u64, Vec<_>> = Default::default();
    for g in groups {
        for r in &g.rows {
            if let Some(h) = read_tagged(&r.dir.join("latency.hlog"), "round_trip")
                .map_err(|e| harness("reading a run's round trips")(e.into()))?
            {
                by_rate
                    .entry(g.rate_hz as u64)
                    .or_default()
                    .push((r.scenario.clone(), h));
            }
        }
    }
    for (rate, series) in &by_rate {
        let path = out.join(format!("round_trip_percentiles_{rate}hz.svg"));
        plot_percentiles(&path, &format!("{rate} Hz"), series)
            .map_err(harness("plotting the round-trip percentiles"))?;
    }
    println!(
        "wrote {}/{{bench.json,bench.csv,round_trip_percentiles_<rate>hz.svg}} and one run directory per row",
        out.display()
    );
    let rows: Vec<_> = groups
        .iter()
        .flat_map(|g| &g.rows)
        .map(|r| r.dir.clone())
        .collect();
    crate::html::finish_bench(out, &rows, args.no_report);
    Ok(())
}

fn scaling(args: &BenchArgs) -> Result<Measured, CliError> {
    let grid = if args.quick {
        ScalingGrid::quick()
    } else {
        ScalingGrid::full()
    };
    if let Some(peer) = &args.plant_peer {
        probe_plant_peer(peer)?;
    }
    let _claimed = create_out(&args.out)?;
    let total = grid.hidden.len() * (grid.slots.len() + 1);
    println!(
        "mannhil bench --scaling  N ∈ {:?}, n_s ∈ {:?} (and the NN), median of {} repetitions of {} steps, in process",
        grid.hidden, grid.slots, grid.repetitions, grid.batch
    );
    // Before this thread pins itself.
    let host = HostFingerprint::read();
    if let Err(e) = crate::realtime::pin_to_core(1) {
        eprintln!("warning: not pinned to core 1 ({e}); the times may be noisier");
    }
    let bar = progress_bar(total as u64, "scaling");
    let points = run_scaling(&grid, || bar.inc(1)).map_err(CliError::harness)?;
    bar.finish_and_clear();
    let fits = fit_scaling(&points);
    println!(
        "{:<6} {:>5} {:>4} {:>7} {:>11} {:>11} {:>11}",
        "ctrl", "N", "n_s", "terms", "median ns", "p10 ns", "p90 ns"
    );
    for p in &points {
        println!(
            "{:<6} {:>5} {:>4} {:>7} {:>11.1} {:>11.1} {:>11.1}",
            p.controller, p.n_hidden, p.n_s, p.terms, p.median_ns, p.p10_ns, p.p90_ns
        );
    }
    for f in &fits {
        println!(
            "{}: {:.3} ns per N·(n+n_s) term + {:.1} ns, R² = {:.4}",
            f.controller, f.fit.slope, f.fit.intercept, f.fit.r2
        );
    }
    write_json(
        &args.out.join("scaling.json"),
        &json!({
            "kind": "scaling",
            "model": "median step ns = slope · N·(n + n_s) + intercept (n_s = 0 for the NN)",
            "repetitions": grid.repetitions,
            "steps_per_repetition": grid.batch,
            "host": host,
            "points": points,
            "fits": fits,
        }),
    )
    .map_err(harness("writing scaling.json"))?;
    plot_scaling(&args.out.join("scaling.svg"), &points)
        .map_err(harness("plotting the scaling"))?;
    println!("wrote {}/{{scaling.json,scaling.svg}}", args.out.display());
    Ok(Measured {
        baseline: Baseline::of_scaling(&points, &fits),
        incomplete: Vec::new(),
    })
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
        scaling(&args)?
    } else {
        sweep(&args, stop)?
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
