//! The offline design: CARE, Lyapunov, ZOH and input validation.

use controller::{Design, DesignError, b747_plant, solve_care, solve_lyapunov};
use nalgebra::DMatrix;

/// `solve_continuous_are` / `solve_continuous_lyapunov` / `expm` of scipy 1.x on the paper plant.
const SCIPY_K: [f64; 3] = [-0.999999999999997, -1.14666779459386, -1.293480984924718];
const SCIPY_P: [f64; 9] = [
    2.1961368630502163,
    1.6527932621268018,
    0.4025380472047106,
    1.6527932621268016,
    2.4701167185579576,
    0.5777124168975591,
    0.4025380472047104,
    0.577712416897559,
    0.5086345726988928,
];
const SCIPY_GAMMA: [f64; 3] = [
    -0.0009999999966266548,
    1.0160028973672714e-08,
    5.796193405261938e-7,
];

fn paper() -> Design {
    Design::b747(1.0, 1.0, 0.001).expect("paper design")
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |acc, v| acc.max(v.abs()))
}

#[test]
fn lqr_gain_matches_scipy() {
    let d = paper();
    assert_eq!(d.k.shape(), (1, 3));
    for (got, want) in d.k.iter().zip(SCIPY_K) {
        assert!((got - want).abs() < 1e-12, "K: {got} vs scipy {want}");
    }
    // The digits quoted in the brief, to 1e-8.
    for (got, want) in d.k.iter().zip([-1.0, -1.14666779, -1.29348098]) {
        assert!((got - want).abs() < 1e-8);
    }
}

#[test]
fn care_residual_is_tiny() {
    let (a, b, _) = b747_plant();
    let q = DMatrix::identity(3, 3);
    let r = DMatrix::identity(1, 1);
    let x = solve_care(&a, &b, &q, &r).expect("stabilising solution");
    let res = a.transpose() * &x + &x * &a - &x * &b * b.transpose() * &x + &q;
    assert!(max_abs(&res) <= 1e-12, "CARE residual {}", max_abs(&res));
    assert_eq!(x, x.transpose());
    assert!(
        x.clone().cholesky().is_some(),
        "X must be positive definite"
    );
}

#[test]
fn care_on_a_larger_random_system() {
    // A deterministic, unstable 6×6 system with two inputs and non-identity weights.
    let a = DMatrix::from_fn(6, 6, |i, j| ((i * 7 + j * 3) % 11) as f64 / 5.0 - 0.8);
    let b = DMatrix::from_fn(6, 2, |i, j| ((i + 2 * j) % 5) as f64 / 4.0 - 0.3);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(6, |i, _| 1.0 + i as f64));
    let r = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
    assert!(a.complex_eigenvalues().iter().any(|l| l.re > 0.0));
    let x = solve_care(&a, &b, &q, &r).expect("stabilising solution");
    let g = &b * r.clone().try_inverse().unwrap() * b.transpose();
    let res = a.transpose() * &x + &x * &a - &x * &g * &x + &q;
    assert!(
        max_abs(&res) <= 1e-9 * (1.0 + max_abs(&x)),
        "residual {}",
        max_abs(&res)
    );
    let closed = &a - &g * &x;
    assert!(closed.complex_eigenvalues().iter().all(|l| l.re < 0.0));
}

#[test]
fn lyapunov_residual_and_scipy_p() {
    let d = paper();
    let res = d.a_ref.transpose() * &d.p + &d.p * &d.a_ref + DMatrix::identity(3, 3);
    assert!(
        max_abs(&res) <= 1e-13,
        "Lyapunov residual {}",
        max_abs(&res)
    );
    let want = DMatrix::from_row_slice(3, 3, &SCIPY_P);
    assert!(max_abs(&(&d.p - want)) < 1e-12);
    assert_eq!(
        d.pb,
        &d.p * DMatrix::from_column_slice(3, 1, &[0.0, -0.02, -1.16])
    );
    // A general (non-symmetric right-hand side) case.
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 2.0, 0.0, -3.0]);
    let c = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
    let x = solve_lyapunov(&a, &c).unwrap();
    assert!(max_abs(&(a.transpose() * &x + &x * &a + &c)) < 1e-14);
}

#[test]
fn zoh_matches_fine_integration() {
    let d = paper();
    let (_, _, b_r) = b747_plant();
    let s = 0.05236;
    let x0 = nalgebra::DVector::from_column_slice(&[0.01, -0.02, 0.03]);
    // RK4 of ẋ = A_ref x + B_r s over h with 10 000 sub-steps.
    let f = |x: &nalgebra::DVector<f64>| &d.a_ref * x + b_r.column(0) * s;
    let steps = 10_000;
    let dt = d.h / steps as f64;
    let mut x = x0.clone();
    for _ in 0..steps {
        let k1 = f(&x);
        let k2 = f(&(&x + &k1 * (dt / 2.0)));
        let k3 = f(&(&x + &k2 * (dt / 2.0)));
        let k4 = f(&(&x + &k3 * dt));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    let zoh = &d.phi * &x0 + &d.gamma * s;
    assert!((zoh - x).amax() < 1e-15);
    for (got, want) in d.gamma.iter().zip(SCIPY_GAMMA) {
        assert!((got - want).abs() < 1e-18, "Γ {got} vs scipy {want}");
    }
}

#[test]
fn hedging_input_hold_solves_its_identity() {
    // Γ_u = ∫₀ʰ e^{A_ref τ} dτ B satisfies A_ref Γ_u = (Φ − I) B (A_ref is
    // Hurwitz, so invertible), at the paper's h and at a coarse one.
    for h in [0.001, 0.05] {
        let d = Design::b747(1.0, 1.0, h).expect("paper design");
        let (_, b, _) = b747_plant();
        assert_eq!(d.gamma_u.shape(), (3, 1));
        let lhs = &d.a_ref * &d.gamma_u;
        let rhs = (&d.phi - DMatrix::identity(3, 3)) * &b;
        assert!(max_abs(&(lhs - &rhs)) < 1e-14, "h = {h}");
        // To first order it is h B.
        assert!(max_abs(&(&d.gamma_u - &b * h)) < h * h * 2.0, "h = {h}");
    }
}

#[test]
fn rejects_non_stabilisable() {
    // Unstable mode at +1 that B cannot reach.
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
    let b_r = DMatrix::from_column_slice(2, 1, &[1.0, 0.0]);
    assert_eq!(
        Design::new(&a, &b, &b_r, 1.0, 1.0, 0.001),
        Err(DesignError::NotStabilisable)
    );
    // Uncontrollable integrator (eigenvalue on the imaginary axis).
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, -1.0]);
    assert_eq!(
        Design::new(&a, &b, &b_r, 1.0, 1.0, 0.001),
        Err(DesignError::NotStabilisable)
    );
    // Uncontrollable oscillator.
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
    let b = DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1.0]);
    let b_r = DMatrix::from_column_slice(3, 1, &[1.0, 0.0, 0.0]);
    assert_eq!(
        Design::new(&a, &b, &b_r, 1.0, 1.0, 0.001),
        Err(DesignError::NotStabilisable)
    );
}

#[test]
fn rejects_bad_shapes_and_values() {
    let (a, b, b_r) = b747_plant();
    let err = Design::new(&a, &DMatrix::zeros(2, 1), &b_r, 1.0, 1.0, 0.001).unwrap_err();
    assert!(matches!(err, DesignError::Dimension { name: "B", .. }));
    assert_eq!(err.to_string(), "design matrix B: expected 3×1, got 2×1");
    let err = Design::new(&a, &b, &DMatrix::zeros(3, 2), 1.0, 1.0, 0.001).unwrap_err();
    assert!(matches!(err, DesignError::Dimension { name: "B_r", .. }));
    let err = Design::new(&DMatrix::zeros(3, 2), &b, &b_r, 1.0, 1.0, 0.001).unwrap_err();
    assert!(matches!(err, DesignError::Dimension { name: "A", .. }));
    for (k_v, k_r, h, name) in [
        (0.0, 1.0, 0.001, "k_v"),
        (1.0, -1.0, 0.001, "k_r"),
        (1.0, 1.0, f64::NAN, "h"),
        (f64::INFINITY, 1.0, 0.001, "k_v"),
    ] {
        let err = Design::new(&a, &b, &b_r, k_v, k_r, h).unwrap_err();
        assert!(
            matches!(err, DesignError::NonPositive { name: n, .. } if n == name),
            "{err}"
        );
        assert!(err.to_string().contains(name));
    }
    let mut bad = a.clone();
    bad[(1, 2)] = f64::NAN;
    let err = Design::new(&bad, &b, &b_r, 1.0, 1.0, 0.001).unwrap_err();
    assert_eq!(err.to_string(), "design matrix A[1][2] = NaN is not finite");
}
