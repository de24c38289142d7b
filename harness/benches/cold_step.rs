//! `cargo bench -p harness --bench cold_step`: what a wait costs the step
//! after it, printed (docs/timing.md "Warm step"). One MANN step is timed
//! after the loop spun for a gap: cold, and with one step of a shadow
//! controller 5 µs before the gap ends (what `run.warm_step` does). Pinned to
//! the last core; takes `--steps N` per cell (default 1500).

use std::hint::black_box;

use controller::{AdaptiveControl, Controller, ControllerParams, Design, Weights};
use mannhil_sdk::clock::now_ns;

const GAPS_NS: [u64; 5] = [0, 10_000, 100_000, 1_000_000, 2_000_000];
const LEAD_NS: u64 = 5_000;

fn controller(n_hidden: usize, n_s: usize) -> anyhow::Result<Controller> {
    let design = Design::b747(1.0, 1.0, 1e-3)?;
    let params = ControllerParams {
        n_hidden,
        n_s,
        ..ControllerParams::default()
    };
    let weights = Weights::seeded(design.n(), design.m(), n_hidden, n_s, 0);
    Ok(Controller::new(&params, design, weights, &[0.0; 3])?)
}

/// The p50 and p90 of `steps` steps, each after spinning `gap_ns`, with a
/// shadow step `LEAD_NS` before the gap's end when `shadow` is given.
fn time_after_gap(
    c: &mut Controller,
    mut shadow: Option<&mut Controller>,
    gap_ns: u64,
    steps: usize,
) -> (u64, u64) {
    let x = |k: usize| {
        let t = k as f64 * 1e-3;
        [0.01 * t.sin(), 0.02 * t.cos(), 0.001 * t]
    };
    let mut times: Vec<u64> = (0..steps)
        .map(|k| {
            let until = now_ns() + gap_ns;
            let mut warmed = gap_ns < LEAD_NS;
            while now_ns() < until {
                if !warmed && now_ns() + LEAD_NS >= until {
                    warmed = true;
                    if let Some(s) = shadow.as_deref_mut() {
                        black_box(s.step(&x(k), 0.05)[0]);
                    }
                }
                core::hint::spin_loop();
            }
            let t0 = now_ns();
            black_box(c.step(black_box(&x(k)), 0.05)[0]);
            now_ns() - t0
        })
        .collect();
    times.sort_unstable();
    (times[steps / 2], times[steps * 9 / 10])
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let steps = args
        .iter()
        .position(|a| a == "--steps")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(1500usize)
        .max(10);
    if let Some(core) = core_affinity::get_core_ids().and_then(|c| c.last().copied()) {
        core_affinity::set_for_current(core);
    }
    println!(
        "one MANN step after a spin of the gap, ns ({steps} steps per cell, one clock read included):"
    );
    println!(
        "{:<14} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "N, n_s", "gap µs", "cold p50", "cold p90", "warm p50", "warm p90"
    );
    for (n_hidden, n_s) in [(4, 1), (64, 4)] {
        let mut c = controller(n_hidden, n_s)?;
        let mut shadow = c.clone();
        for gap in GAPS_NS {
            let cold = time_after_gap(&mut c, None, gap, steps);
            let warm = time_after_gap(&mut c, Some(&mut shadow), gap, steps);
            println!(
                "{:<14} {:>9} {:>9} {:>9} {:>9} {:>9}",
                format!("{n_hidden}, {n_s}"),
                gap / 1000,
                cold.0,
                cold.1,
                warm.0,
                warm.1
            );
        }
    }
    Ok(())
}
