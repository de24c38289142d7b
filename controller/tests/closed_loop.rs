//! Closed-loop properties over 1000 ticks: MANN with a dead memory is the NN, and seeding is repeatable.

use controller::{
    AdaptiveControl, Controller, ControllerKind, ControllerParams, Design, Weights, b747_plant,
};
use nalgebra::DMatrix;

/// Runs `ticks` of the b747 with example 1's uncertainty (`C_f = 5`, i.e. after the 5 s
/// change) under `ctrl`, integrating each period by 10 Euler sub-steps; returns every
/// tick's bits of `u`, `u_ad`, `M_r` and `x_ref`, and the final weights.
fn run(mut ctrl: Controller, ticks: usize) -> (Vec<u64>, Weights) {
    let (a, b, b_r) = b747_plant();
    let (h, s) = (0.001, 3f64.to_radians());
    let mut x = nalgebra::DVector::<f64>::zeros(3);
    let mut trace = Vec::new();
    for _ in 0..ticks {
        let u = ctrl.step(x.as_slice(), s)[0];
        let vals = [
            ctrl.u(),
            ctrl.u_ad(),
            ctrl.memory_read_output(),
            ctrl.x_ref(),
        ];
        trace.extend(vals.iter().flat_map(|v| v.iter().map(|f| f.to_bits())));
        for _ in 0..10 {
            let f = 5.0 * x.dot(&x);
            let dx = &a * &x + &b * (u + f) + &b_r * s;
            x += dx * (h / 10.0);
        }
    }
    (trace, ctrl.weights().clone())
}

fn build(params: &ControllerParams, weights: Weights) -> Controller {
    Controller::new(
        params,
        Design::b747(1.0, 1.0, 0.001).unwrap(),
        weights,
        &[0.0; 3],
    )
    .unwrap()
}

#[test]
fn dead_memory_mann_equals_nn_bit_for_bit() {
    let mann = ControllerParams {
        c_w: 0.0,
        w_q: 0.0,
        ..ControllerParams::default()
    };
    let nn = ControllerParams {
        kind: ControllerKind::Nn,
        ..ControllerParams::default()
    };
    let mut weights = Weights::seeded(3, 1, 4, 1, 3);
    weights.mu = DMatrix::zeros(4, 1);
    let (mann_trace, mann_w) = run(build(&mann, weights.clone()), 1000);
    let (nn_trace, nn_w) = run(build(&nn, weights), 1000);
    assert_eq!(mann_trace, nn_trace);
    assert_eq!(mann_w, nn_w);
    assert!(
        mann_w.w.iter().any(|v| *v != 0.0),
        "the weights must have adapted"
    );
}

#[test]
fn live_memory_differs_from_nn() {
    let nn = ControllerParams {
        kind: ControllerKind::Nn,
        ..ControllerParams::default()
    };
    let w = Weights::seeded(3, 1, 4, 1, 3);
    assert_ne!(
        run(build(&ControllerParams::default(), w.clone()), 200).0,
        run(build(&nn, w), 200).0
    );
}

#[test]
fn same_seed_same_bits_different_seed_differs() {
    let p = ControllerParams {
        n_hidden: 8,
        n_s: 4,
        ..ControllerParams::default()
    };
    let seeded = |seed| build(&p, Weights::seeded(3, 1, 8, 4, seed));
    let (a, wa) = run(seeded(21), 1000);
    let (b, wb) = run(seeded(21), 1000);
    let (c, _) = run(seeded(22), 1000);
    assert_eq!(a, b);
    assert_eq!(wa, wb);
    assert_ne!(a, c);
}
