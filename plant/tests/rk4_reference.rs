//! The integrator against a textbook RK4 written out here, bit for bit: the
//! B747's sizes (n = 3, m = 1, compiled with constant sizes) and another
//! model's (n = 4, m = 2, the general loops) compute the same operations.

use nalgebra::{DMatrix, DVector};
use plant::{LinearModel, Plant, Uncertainty};

/// One period of classic RK4 with `substeps` steps, `u` and `s` held:
/// `ẋ = A x + B (u + f) + B_r s`, each sum in index order.
fn reference_period(
    model: &LinearModel,
    uncertainty: &Uncertainty,
    (phase, substeps, h): (usize, usize, f64),
    x: &mut [f64],
    (u, s): (&[f64], f64),
) {
    let derivative = |x: &[f64]| -> Vec<f64> {
        let f = uncertainty.value(phase, x);
        (0..x.len())
            .map(|i| {
                let mut acc = model.b_r[i] * s;
                for (j, xj) in x.iter().enumerate() {
                    acc += model.a[(i, j)] * xj;
                }
                for (j, uj) in u.iter().enumerate() {
                    acc += model.b[(i, j)] * (uj + f);
                }
                acc
            })
            .collect()
    };
    let along = |x: &[f64], c: f64, k: &[f64]| -> Vec<f64> {
        x.iter().zip(k).map(|(xi, ki)| xi + c * ki).collect()
    };
    let dt = h / substeps as f64;
    for _ in 0..substeps {
        let k1 = derivative(x);
        let k2 = derivative(&along(x, 0.5 * dt, &k1));
        let k3 = derivative(&along(x, 0.5 * dt, &k2));
        let k4 = derivative(&along(x, dt, &k3));
        for i in 0..x.len() {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

/// Steps `plant` and the reference side by side for `periods`, the input a
/// feedback of the state so that every entry matters; asserts equal bits.
fn assert_same_bits(mut plant: Plant, periods: usize) {
    let (model, uncertainty) = (plant.model().clone(), plant.uncertainty().clone());
    let (h, m) = (plant.period(), model.m());
    let mut x = plant.state().to_vec();
    for k in 0..periods {
        let u: Vec<f64> = (0..m).map(|j| -0.5 * x[j] + 0.01 * j as f64).collect();
        let s = if k < periods / 2 { 0.05 } else { -0.02 };
        let phase = uncertainty.phase_at(plant.time(), h);
        reference_period(&model, &uncertainty, (phase, 10, h), &mut x, (&u, s));
        plant.advance(&u, s);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(plant.state()), bits(&x), "period {k}");
    }
}

#[test]
fn the_b747_integrates_exactly_as_the_textbook_rk4() {
    let mut plant = Plant::new(
        LinearModel::b747(),
        Uncertainty::example(4).unwrap(),
        10,
        0.001,
    )
    .unwrap();
    plant.set_state(&[0.01, -0.02, 0.03]);
    assert_same_bits(plant, 8_000);
}

#[test]
fn a_four_state_two_input_plant_integrates_exactly_as_the_textbook_rk4() {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 1.0, 0.0, 0.0, 0.0, -0.32, 0.86, 0.1, 0.0, -0.93, -0.43, 0.0, 0.0, 0.1, 0.0, -1.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, -0.02, 0.1, -1.16, 0.0, 0.3, 0.5]);
    let b_r = DVector::from_column_slice(&[-1.0, 0.0, 0.0, 0.0]);
    let model = LinearModel::new(a, b, b_r).unwrap();
    let mut plant = Plant::new(model, Uncertainty::example(1).unwrap(), 10, 0.001).unwrap();
    plant.set_state(&[0.01, -0.02, 0.03, 0.04]);
    assert_same_bits(plant, 8_000);
}

#[test]
#[should_panic(expected = "advance: input has the wrong length")]
fn an_input_of_the_wrong_length_is_refused() {
    let mut plant = Plant::new(LinearModel::b747(), Uncertainty::zero(), 10, 0.001).unwrap();
    plant.advance(&[0.0, 0.0], 0.0);
}
