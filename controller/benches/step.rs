//! Criterion benchmarks of the MANN and NN step and of each of its timed parts
//! (docs/timing.md: forward = observe + control, memory_read, memory_write, nn_update),
//! for N ∈ {4, 16, 64, 256} × n_s ∈ {1, 4, 16} on the paper's b747 design.

use std::hint::black_box;
use std::time::Duration;

use controller::{AdaptiveControl, Controller, ControllerKind, ControllerParams, Design, Weights};
use criterion::{Criterion, criterion_group, criterion_main};
use plant::{LinearModel, Plant, Uncertainty};

const HIDDEN: [usize; 4] = [4, 16, 64, 256];
const SLOTS: [usize; 3] = [1, 4, 16];
const TICKS: usize = 2000;

/// The 2 s of B747 states after example 1's change at 5 s, under the paper
/// MANN and a 3° step (the `plant` crate's RK4): realistic controller inputs.
fn trajectory(s: f64) -> Vec<[f64; 3]> {
    let uncertainty = Uncertainty::example(1).expect("example 1");
    let mut plant = Plant::new(LinearModel::b747(), uncertainty, 10, 0.001).expect("b747");
    let mut ctrl = controller(ControllerKind::Mann, 4, 1);
    let mut out = Vec::with_capacity(TICKS);
    while out.len() < TICKS {
        let x = plant.state();
        if plant.time() >= 5.0 {
            out.push([x[0], x[1], x[2]]);
        }
        let u = ctrl.step(x, s)[0];
        plant.advance(&[u], s);
    }
    out
}

fn controller(kind: ControllerKind, n_hidden: usize, n_s: usize) -> Controller {
    let params = ControllerParams {
        kind,
        n_hidden,
        n_s,
        ..ControllerParams::default()
    };
    let design = Design::b747(1.0, 1.0, 0.001).expect("paper design");
    Controller::new(
        &params,
        design,
        Weights::seeded(3, 1, n_hidden, n_s, 0),
        &[0.0; 3],
    )
    .expect("controller")
}

/// Benchmarks `step`, `forward` and the updates (and, for MANN, the memory parts) of one size.
fn bench_one(
    c: &mut Criterion,
    xs: &[[f64; 3]],
    s: f64,
    kind: ControllerKind,
    n_hidden: usize,
    n_s: usize,
) {
    let name = match kind {
        ControllerKind::Mann => format!("mann_N{n_hidden}_ns{n_s}"),
        ControllerKind::Nn => format!("nn_N{n_hidden}"),
    };
    let mut group = c.benchmark_group(name);
    let mut ctrl = controller(kind, n_hidden, n_s);
    let mut k = 0;
    let mut next = move || {
        k = (k + 1) % xs.len();
        &xs[k]
    };
    group.bench_function("step", |b| {
        b.iter(|| black_box(ctrl.step(black_box(next()), s)[0]))
    });
    group.bench_function("forward", |b| {
        b.iter(|| {
            ctrl.observe(black_box(next()), s);
            black_box(ctrl.control()[0])
        })
    });
    ctrl.observe(next(), s);
    ctrl.memory_read();
    ctrl.control();
    if kind == ControllerKind::Mann {
        group.bench_function("memory_read", |b| b.iter(|| ctrl.memory_read()));
        group.bench_function("memory_write", |b| b.iter(|| ctrl.memory_write()));
    }
    group.bench_function("nn_update", |b| b.iter(|| ctrl.nn_update()));
    group.finish();
}

fn benches(c: &mut Criterion) {
    let s = 3f64.to_radians();
    let xs = trajectory(s);
    for n_hidden in HIDDEN {
        for n_s in SLOTS {
            bench_one(c, &xs, s, ControllerKind::Mann, n_hidden, n_s);
        }
        bench_one(c, &xs, s, ControllerKind::Nn, n_hidden, 1);
    }
}

criterion_group! {
    name = step;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(1))
        .sample_size(50);
    targets = benches
}
criterion_main!(step);
