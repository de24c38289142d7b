//! Tests of the plant library against closed forms.

use nalgebra::{DMatrix, DVector};
use plant::{Change, Command, LinearModel, Plant, PlantError, Uncertainty, UncertaintyForm};

#[test]
fn rk4_matches_the_matrix_exponential_without_uncertainty() {
    let model = LinearModel::b747();
    let h = 0.01;
    let mut plant = Plant::new(model.clone(), Uncertainty::zero(), 10, h).unwrap();
    let s = 0.05;
    // Exact ZOH of ẋ = A x + B u + B_r s via the exponential of the augmented matrix.
    let mut aug = DMatrix::<f64>::zeros(5, 5);
    aug.view_mut((0, 0), (3, 3)).copy_from(&model.a);
    aug.view_mut((0, 3), (3, 1)).copy_from(&model.b);
    aug.view_mut((0, 4), (3, 1)).copy_from(&model.b_r);
    let e = (aug * h).exp();
    let mut exact = DVector::from_column_slice(&[0.01, -0.02, 0.03, 0.1, s]);
    plant.set_state(&[0.01, -0.02, 0.03]);
    for _ in 0..500 {
        plant.advance(&[0.1], s);
        exact = &e * exact;
    }
    for i in 0..3 {
        assert!(
            (plant.state()[i] - exact[i]).abs() < 1e-11,
            "x_{i}: rk4 {} vs exact {}",
            plant.state()[i],
            exact[i]
        );
    }
    assert_eq!(plant.tick(), 500);
}

#[test]
fn example_one_changes_apply_from_the_first_period_at_or_after_their_time() {
    let u = Uncertainty::example(1).unwrap();
    let h = 0.001;
    assert_eq!(u.phase_at(4.999, h), 0);
    // 5.0 computed as 5000 * 0.001 may land a hair below 5.0: the h/2 tolerance takes it.
    assert_eq!(u.phase_at(4999.0 * h + h * 0.9999, h), 1);
    assert_eq!(u.phase_at(5000.0 * h, h), 1);
    assert_eq!(u.phase_at(25.0, h), 2);
    let x = [0.1, 0.2, 0.3];
    let xtx = 0.14;
    assert!((u.value(0, &x) - 0.1 * xtx).abs() < 1e-15);
    assert!((u.value(1, &x) - 5.0 * xtx).abs() < 1e-15);
    assert!((u.value(2, &x) - 10.0 * xtx).abs() < 1e-15);
}

#[test]
fn examples_two_to_four_follow_the_spec_table() {
    let x = [0.3, 0.4, 0.0];
    let (xtx, norm) = (0.25, 0.5);
    let e2 = Uncertainty::example(2).unwrap();
    assert!((e2.value(1, &x) - (xtx + 0.1 * 1.0)).abs() < 1e-15);
    assert!((e2.value(2, &x) - (xtx + 0.1 * 2.0)).abs() < 1e-15);
    let e3 = Uncertainty::example(3).unwrap();
    assert!((e3.value(1, &x) - (xtx + 0.1 * 10.0)).abs() < 1e-12);
    let e4 = Uncertainty::example(4).unwrap();
    assert!((e4.value(0, &x) - (xtx + 0.01)).abs() < 1e-15);
    assert!((e4.value(1, &x) - (xtx + 0.1 * norm)).abs() < 1e-15);
    assert!((e4.value(2, &x) - (xtx + 0.1 * 10.0 * norm)).abs() < 1e-15);
    assert!(matches!(
        Uncertainty::example(5),
        Err(PlantError::OutOfRange {
            name: "plant.example",
            ..
        })
    ));
}

#[test]
fn custom_schedules_are_checked() {
    let unsorted = [
        Change::Scale {
            at: 3.0,
            factor: 2.0,
        },
        Change::Scale {
            at: 1.0,
            factor: 2.0,
        },
    ];
    assert!(Uncertainty::new(UncertaintyForm::Quadratic, 1.0, &unsorted).is_err());
    assert!(Uncertainty::new(UncertaintyForm::Quadratic, f64::NAN, &[]).is_err());
}

#[test]
fn model_rejects_mismatched_shapes_and_non_finite_entries() {
    let a = DMatrix::<f64>::identity(2, 2);
    let b = DMatrix::<f64>::zeros(3, 1);
    assert!(matches!(
        LinearModel::new(a.clone(), b, DVector::zeros(2)),
        Err(PlantError::Dimensions(_))
    ));
    let mut bad = a.clone();
    bad[(0, 1)] = f64::INFINITY;
    assert_eq!(
        LinearModel::new(bad, DMatrix::zeros(2, 1), DVector::zeros(2)),
        Err(PlantError::NonFinite {
            name: "A",
            value: f64::INFINITY
        })
    );
    assert!(Plant::new(LinearModel::b747(), Uncertainty::zero(), 0, 0.001).is_err());
}

#[test]
fn commands_hold_their_shapes() {
    let step = Command::step_deg(3.0);
    assert_eq!(step.value(0.0), 3.0f64.to_radians());
    let delayed = Command::Step {
        amplitude: 1.0,
        start: 2.0,
    };
    assert_eq!(delayed.value(1.999), 0.0);
    assert_eq!(delayed.value(2.0), 1.0);
    let square = Command::Square {
        amplitude: 1.0,
        period: 2.0,
    };
    assert_eq!(square.value(0.5), 1.0);
    assert_eq!(square.value(1.5), -1.0);
    let sine = Command::Sine {
        amplitude: 2.0,
        frequency: 0.25,
    };
    assert!((sine.value(1.0) - 2.0).abs() < 1e-12);
    let schedule = Command::Schedule(vec![(1.0, 0.1), (2.0, -0.2)]);
    assert_eq!(schedule.value(0.5), 0.0);
    assert_eq!(schedule.value(1.0), 0.1);
    assert_eq!(schedule.value(7.0), -0.2);
    assert!(Command::Schedule(vec![]).validate().is_err());
    assert!(
        Command::Schedule(vec![(2.0, 0.0), (1.0, 0.0)])
            .validate()
            .is_err()
    );
    assert!(
        Command::Square {
            amplitude: 1.0,
            period: 0.0
        }
        .validate()
        .is_err()
    );
}
