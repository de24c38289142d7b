//! `mannhil bench --scaling`: the in-process step time over `N` and `n_s`,
//! with a line fitted to each controller's medians.

use serde::Serialize;
use serde_json::json;

use super::{BenchArgs, Measured, create_out, harness, probe_plant_peer};
use crate::bench::{Baseline, ScalingGrid, fit_scaling, plot_scaling, run_scaling};
use crate::cli::CliError;
use crate::host::HostFingerprint;
use crate::output::{progress_bar, write_json};

/// Times the grid (`--quick`'s or the full one), prints its table and fits
/// and writes `scaling.json` and `scaling.svg`.
pub(super) fn scaling(args: &BenchArgs) -> Result<Measured, CliError> {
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
    write_scaling_json(args, &grid, &host, &points, &fits)?;
    plot_scaling(&args.out.join("scaling.svg"), &points)
        .map_err(harness("plotting the scaling"))?;
    println!("wrote {}/{{scaling.json,scaling.svg}}", args.out.display());
    Ok(Measured {
        baseline: Baseline::of_scaling(&points, &fits),
        incomplete: Vec::new(),
    })
}

/// Writes `scaling.json`: the model, the grid's repetitions, the host, the
/// points and the fits.
fn write_scaling_json(
    args: &BenchArgs,
    grid: &ScalingGrid,
    host: &HostFingerprint,
    points: &impl Serialize,
    fits: &impl Serialize,
) -> Result<(), CliError> {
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
    .map_err(harness("writing scaling.json"))
}
