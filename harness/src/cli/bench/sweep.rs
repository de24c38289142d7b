//! `mannhil bench`'s sweep: every matrix point as a real run beside the
//! transport's floor, with its table, `bench.json`, `bench.csv` and plots.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use controller::ControllerKind;
use serde::Serialize;

use super::{BenchArgs, Measured, create_out, harness, probe_plant_peer};
use crate::bench::Axes;
use crate::bench::{
    Baseline, BenchPlant, FLOOR_MAX_AGE_S, FLOOR_REPEAT_S, FLOOR_REPEATS, FLOOR_STALL_FACTOR,
    FloorGroup, RATIO_HIGH, RATIO_LOW, Size, SweepError, SweepPlan, format_table, matrix,
    plan_runs, plot_percentiles, read_tagged, run_sweep, state_payload_bytes, write_csv,
};
use crate::cli::CliError;
use crate::cli::input::{Use, check_scenario};
use crate::config::HostLimits;
use crate::config::{ClockMode, WaitMode};
use crate::host::HostFingerprint;
use crate::output::{progress_bar, write_json};
use crate::run::PlantChoice;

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
            overrides: crate::cli::run::plant_overrides(&[], None, Some(cmd)),
        });
    }
    plants
}

/// The axes `args` gives, or the defaults (fewer rates with --quick).
fn axes_of(args: &BenchArgs) -> Axes {
    let rates = args.rates.clone().unwrap_or_else(|| {
        if args.quick {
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
    let clocks = args
        .clock
        .clone()
        .unwrap_or_else(|| vec![ClockMode::Realtime]);
    Axes {
        rates,
        sizes,
        waits,
        kinds,
        clocks,
    }
}

/// Runs the sweep, prints its table and writes its files.
pub(super) fn sweep(args: &BenchArgs, stop: Arc<AtomicBool>) -> Result<Measured, CliError> {
    let q = args.quick;
    let axes = axes_of(args);
    let duration_s = args.duration.unwrap_or(if q { 2.0 } else { 10.0 });
    let floor_iterations = args
        .floor_iterations
        .unwrap_or(if q { 20_000 } else { 100_000 }) as usize;
    if let Some(set) = args
        .overrides
        .iter()
        .find(|o| o.trim().starts_with("run.clock"))
    {
        return Err(CliError::input(anyhow::anyhow!(
            "--set {set}: every bench point sets its own run.clock; choose with --clock realtime,lockstep"
        )));
    }
    let points = matrix(&axes);
    let runs = plan_runs(&bench_plants(args), &args.overrides, &points, duration_s)
        .map_err(CliError::input)?;
    let plan = SweepPlan {
        runs,
        floor_iterations,
        floor_peer: args.floor_peer.clone(),
        out: args.out.clone(),
    };
    check_runs(&plan)?;
    check_peers(args)?;
    let _claimed = create_out(&args.out)?;
    println!(
        "mannhil bench  {} points × {duration_s} s from {}; floor: {} B iceoryx2 and UDP ping-pong, {floor_iterations} round trips back to back, and the runs' own path (their services, messages, pacing and waits, nothing computed) paced at the rate in {FLOOR_REPEATS} repeats of up to {FLOOR_REPEAT_S} s (over Zenoh too with --zenoh), right before each run, and the run's own path again right after it",
        plan.runs.len(),
        args.config.display(),
        state_payload_bytes()
    );
    // Before the floor measurement pins this thread.
    let host = HostFingerprint::read();
    let groups = sweep_with_progress(&plan, stop)?;
    println!(
        "(ns; misses by cause as the columns say, docs/timing.md; the ratio is the run's transport legs (round trip less turnaround, tick by tick) over the quietest repeat, lowest p99, of its path's paced floors right before and right after the run ('÷ after #1': the second repeat after it); flagged: that floor's p99 above {FLOOR_STALL_FACTOR}x its p50, a ratio below {RATIO_LOW} or above {RATIO_HIGH}; * footnotes below)"
    );
    print!("{}", format_table(&groups));
    write_sweep(args, &groups, duration_s, &host)?;
    Ok(Measured {
        baseline: Baseline::of_sweep(&groups),
        incomplete: incomplete_rows(&groups),
    })
}

/// Checks every planned run's config for a real-time run on this host.
fn check_runs(plan: &SweepPlan) -> Result<(), CliError> {
    let host = HostLimits::read();
    for run in &plan.runs {
        let external = PlantChoice::of(&run.config) != PlantChoice::Builtin;
        check_scenario(&run.config, Use::Realtime { external }, &host)
            .with_context(|| format!("bench point {}", run.label()))
            .map_err(CliError::input)?;
    }
    Ok(())
}

/// Checks --floor-peer's and --plant-peer's endpoints, then that a plant
/// node answers at --plant-peer.
fn check_peers(args: &BenchArgs) -> Result<(), CliError> {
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
    Ok(())
}

/// Runs the sweep behind a progress bar; a bad point config is bad input,
/// anything else the harness failing.
fn sweep_with_progress(
    plan: &SweepPlan,
    stop: Arc<AtomicBool>,
) -> Result<Vec<FloorGroup>, CliError> {
    let bar = progress_bar(plan.runs.len() as u64, "bench");
    let groups = run_sweep(plan, stop, |what, done| {
        bar.set_position(done as u64);
        bar.set_message(what.to_string());
    })
    .map_err(|e| match e {
        SweepError::Config { .. } => CliError::input(e),
        _ => CliError::harness(e),
    })?;
    bar.finish_and_clear();
    Ok(groups)
}

/// The rows whose run did not complete, each with its directory.
fn incomplete_rows(groups: &[FloorGroup]) -> Vec<String> {
    groups
        .iter()
        .flat_map(|g| &g.rows)
        .filter(|r| !r.complete)
        .map(|r| format!("{} ({})", r.scenario, r.dir.display()))
        .collect()
}

/// What the ratios are, in `bench.json`.
const OVERHEAD: &str = "transport_legs (each tick's round trip less the controller's turnaround) / the same legs of the runs' path paced at the same rate and waiting as they wait, with nothing computed, at p50 and p99; the floor is the repeat with the lowest p99 of the repeated floors right before and right after the run (rows[].floor)";

/// `bench.json` of a sweep.
#[derive(Serialize)]
struct SweepFile<'a> {
    /// `sweep`.
    kind: &'static str,
    /// `--config`.
    base_config: &'a Path,
    /// `--plant-config`.
    plant_config: Option<&'a Path>,
    /// `--plant-cmd`.
    plant_cmd: Option<&'a str>,
    /// `--zenoh`.
    zenoh: bool,
    /// `--floor-peer`.
    floor_peer: Option<&'a str>,
    /// `--plant-peer`.
    plant_peer: Option<&'a str>,
    /// `--without-recording`.
    without_recording: bool,
    /// Each run's length, s.
    duration_s: f64,
    /// Bytes of each floor ping.
    floor_payload_bytes: usize,
    /// A floor older than this is measured again, s.
    floor_max_age_s: f64,
    /// Repeats of each run-path floor, before and after each run.
    floor_repeats: usize,
    /// Each repeat's length at most, s.
    floor_repeat_s: f64,
    /// A row is flagged when its floor's p99 exceeds this × its p50.
    floor_stall_factor: f64,
    /// A row is flagged when a ratio falls outside this range.
    ratio_flagged_outside: [f64; 2],
    /// What the ratios are.
    overhead: &'static str,
    /// The machine.
    host: &'a HostFingerprint,
    /// The floors and the rows.
    groups: &'a [FloorGroup],
}

/// Writes `bench.json`, `bench.csv`, the round-trip plots and the HTML report.
fn write_sweep(
    args: &BenchArgs,
    groups: &[FloorGroup],
    duration_s: f64,
    host: &HostFingerprint,
) -> Result<(), CliError> {
    let out = &args.out;
    write_json(
        &out.join("bench.json"),
        &SweepFile {
            kind: "sweep",
            base_config: &args.config,
            plant_config: args.plant_config.as_deref(),
            plant_cmd: args.plant_cmd.as_deref(),
            zenoh: args.zenoh,
            floor_peer: args.floor_peer.as_deref(),
            plant_peer: args.plant_peer.as_deref(),
            without_recording: args.without_recording,
            duration_s,
            floor_payload_bytes: state_payload_bytes(),
            floor_max_age_s: FLOOR_MAX_AGE_S,
            floor_repeats: FLOOR_REPEATS,
            floor_repeat_s: FLOOR_REPEAT_S,
            floor_stall_factor: FLOOR_STALL_FACTOR,
            ratio_flagged_outside: [RATIO_LOW, RATIO_HIGH],
            overhead: OVERHEAD,
            host,
            groups,
        },
    )
    .map_err(harness("writing bench.json"))?;
    write_csv(groups, &out.join("bench.csv"))
        .map_err(|e| harness("writing bench.csv")(e.into()))?;
    plot_round_trips(args, groups)?;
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

/// Plots the round-trip percentiles of every row, one plot per rate.
fn plot_round_trips(args: &BenchArgs, groups: &[FloorGroup]) -> Result<(), CliError> {
    let mut by_rate: BTreeMap<u64, Vec<_>> = Default::default();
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
        let path = args
            .out
            .join(format!("round_trip_percentiles_{rate}hz.svg"));
        plot_percentiles(&path, &format!("{rate} Hz"), series)
            .map_err(harness("plotting the round-trip percentiles"))?;
    }
    Ok(())
}
