//! Every docs/model.md §2 equation, on a hand-computed scalar case and against a literal
//! block-matrix transcription of docs/model.md Â§2.

use controller::{
    AdaptiveControl, Controller, ControllerError, ControllerKind, ControllerParams, Design,
    MannController, WRegressor, Weights,
};
use nalgebra::{DMatrix, DVector};

/// n = m = N = n_s = 1: K = 2, P = 1/2, B = 1, Φ = 0.9, Γ = 0.1, h = 0.1.
fn scalar_design() -> Design {
    let one = |v: f64| DMatrix::from_element(1, 1, v);
    Design {
        k: one(2.0),
        a_ref: one(-1.0),
        p: one(0.5),
        pb: one(0.5),
        phi: one(0.9),
        gamma: DVector::from_element(1, 0.1),
        gamma_u: one(0.1),
        h: 0.1,
    }
}

/// V̂ = 0, b̂_v = 0 (so p = 0, a = 1/2), Ŵ = 1, b̂_w = 1/4, μ = 2.
fn scalar_weights() -> Weights {
    let one = |v: f64| DMatrix::from_element(1, 1, v);
    Weights {
        v: one(0.0),
        b_v: DVector::from_element(1, 0.0),
        w: one(1.0),
        b_w: DVector::from_element(1, 0.25),
        mu: one(2.0),
    }
}

fn scalar_params(kind: ControllerKind) -> ControllerParams {
    ControllerParams {
        kind,
        n_hidden: 1,
        gamma_w: 2.0,
        gamma_v: 4.0,
        ..ControllerParams::default()
    }
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() < 1e-15,
        "{what}: {got} vs hand value {want}"
    );
}

#[test]
fn hand_checked_scalar_mann_tick() {
    let mut c = Controller::new(
        &scalar_params(ControllerKind::Mann),
        scalar_design(),
        scalar_weights(),
        &[0.5],
    )
    .unwrap();
    // x = 1, x_ref = 0.5, s = 1: e = 0.5, p = 0, a = 0.5.
    c.observe(&[1.0], 1.0);
    c.memory_read();
    // score μᵀa = 1, z = 1, M_r = μ z = 2.
    assert_eq!(c.memory_read_output(), &[2.0]);
    let u = c.control()[0];
    // u_ad = −(Ŵ (a + M_r) + b̂_w) = −(2.5 + 0.25); u_bl = −K x = −2; v = 0.
    assert_eq!(c.u_ad(), &[-2.75]);
    assert_eq!(u, -4.75);
    c.memory_write();
    // q_μ = eᵀPB = 0.25, r = Ŵ q_μ = 0.25; μ̇ = −zμ + c_w z a + w_q z r = −2 + 0.375 + 0.25.
    close(c.weights().mu[(0, 0)], 2.0 - 0.1 * 1.375, "μ");
    c.nn_update();
    let w = c.weights();
    // Ŵ̇ = γ_w (a − a(1−a) p) q_μ = 2 · 0.5 · 0.25; ḃ_w = γ_w q_μ = 0.5.
    close(w.w[(0, 0)], 1.0 + 0.1 * 0.25, "Ŵ");
    close(w.b_w[0], 0.25 + 0.1 * 0.5, "b̂_w");
    // g = r a (1 − a) = 0.0625 (old Ŵ); V̂̇ = γ_v x g = 0.25; ḃ_v = γ_v g = 0.25.
    close(w.v[(0, 0)], 0.025, "V̂");
    close(w.b_v[0], 0.025, "b̂_v");
    // x_ref ← Φ x_ref + Γ s = 0.45 + 0.1.
    close(c.x_ref()[0], 0.55, "x_ref");
}

#[test]
fn hand_checked_hedging() {
    // The tick above, clamped to u ≤ −5 would not bind (u = −4.75); clamp at
    // u_min = −1 instead: u_cmd = −4.75, u = −1.
    let hedged = |hedge| ControllerParams {
        u_min: Some(-1.0),
        hedge,
        ..scalar_params(ControllerKind::Mann)
    };
    let mut c = Controller::new(&hedged(true), scalar_design(), scalar_weights(), &[0.5]).unwrap();
    assert_eq!(c.step(&[1.0], 1.0), &[-1.0]);
    close(c.x_ref()[0], 0.55, "x_ref before the hedge");
    // The plant applied the clamped −1: x_ref += Γ_u (u_applied − u_cmd) = 0.1 · 3.75.
    c.hedge(&[-1.0]);
    close(c.x_ref()[0], 0.55 + 0.375, "x_ref hedged");
    // A plant that applied all of u_cmd leaves nothing to hedge.
    let mut c = Controller::new(&hedged(true), scalar_design(), scalar_weights(), &[0.5]).unwrap();
    c.step(&[1.0], 1.0);
    c.hedge(&[-4.75]);
    close(c.x_ref()[0], 0.55, "x_ref, no deficit");
    // Hedging off: a no-op whatever the plant applied.
    let mut c = Controller::new(&hedged(false), scalar_design(), scalar_weights(), &[0.5]).unwrap();
    c.step(&[1.0], 1.0);
    c.hedge(&[-1.0]);
    close(c.x_ref()[0], 0.55, "x_ref, hedging off");
}

#[test]
fn hand_checked_scalar_variants() {
    // Plain NN: M_r = 0, u_ad = −(0.5 + 0.25), μ untouched.
    let mut nn = Controller::new(
        &scalar_params(ControllerKind::Nn),
        scalar_design(),
        scalar_weights(),
        &[0.5],
    )
    .unwrap();
    assert_eq!(nn.step(&[1.0], 1.0), &[-2.75]);
    assert_eq!(nn.u_ad(), &[-0.75]);
    assert_eq!(nn.memory_read_output(), &[0.0]);
    assert_eq!(nn.weights().mu[(0, 0)], 2.0);
    // sigma_plus_memory: Ŵ̇ = γ_w ((a + M_r) − a(1−a) p) q_μ = 2 · 2.5 · 0.25.
    let p = ControllerParams {
        w_regressor: WRegressor::SigmaPlusMemory,
        ..scalar_params(ControllerKind::Mann)
    };
    let mut c = Controller::new(&p, scalar_design(), scalar_weights(), &[0.5]).unwrap();
    c.step(&[1.0], 1.0);
    close(
        c.weights().w[(0, 0)],
        1.0 + 0.1 * 1.25,
        "Ŵ (sigma_plus_memory)",
    );
    // κ = 0.5: extra −κ γ_w ‖e‖ Ŵ = −0.5 in Ŵ̇ and −κ γ_v ‖e‖ V̂ = 0 in V̂̇ (V̂ = 0).
    let p = ControllerParams {
        kappa: 0.5,
        ..scalar_params(ControllerKind::Mann)
    };
    let mut c = Controller::new(&p, scalar_design(), scalar_weights(), &[0.5]).unwrap();
    c.step(&[1.0], 1.0);
    close(c.weights().w[(0, 0)], 1.0 + 0.1 * (0.25 - 0.5), "Ŵ (κ)");
    close(
        c.weights().b_w[0],
        0.25 + 0.1 * (0.5 - 0.5 * 0.25),
        "b̂_w (κ)",
    );
    // k_z = 1, Z_m = 0.5: v = −(‖Ŵ‖ + ‖V̂‖ + Z_m) ‖e‖ = −0.75; with u_min = −5 the clamp bites.
    let p = ControllerParams {
        k_z: 1.0,
        z_m: 0.5,
        ..scalar_params(ControllerKind::Mann)
    };
    let mut c = Controller::new(&p, scalar_design(), scalar_weights(), &[0.5]).unwrap();
    assert_eq!(c.step(&[1.0], 1.0), &[-5.5]);
    let p = ControllerParams {
        u_min: Some(-5.0),
        u_max: Some(5.0),
        ..p
    };
    let mut c = Controller::new(&p, scalar_design(), scalar_weights(), &[0.5]).unwrap();
    assert_eq!(c.step(&[1.0], 1.0), &[-5.0]);
    assert_eq!(c.u_ad(), &[-2.75], "u_ad is reported before the clamp");
}

/// docs/model.md §2 transcribed literally with block matrices: returns (u, u_ad, M_r) and updates the state.
struct Reference {
    w: Weights,
    x_ref: DVector<f64>,
}

impl Reference {
    fn step(
        &mut self,
        d: &Design,
        p: &ControllerParams,
        x: &DVector<f64>,
        s: f64,
    ) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let nh = p.n_hidden;
        let e = x - &self.x_ref;
        let pre = self.w.v.transpose() * x + &self.w.b_v;
        let a = pre.map(|v| 1.0 / (1.0 + (-v).exp()));
        let scores = self.w.mu.transpose() * &a;
        let ex = scores.map(|v| (v - scores.max()).exp());
        let z = &ex / ex.sum();
        let m_r = &self.w.mu * &z;
        let u_ad = -(self.w.w.transpose() * (&a + &m_r) + &self.w.b_w);
        let v = -p.k_z * (self.w.w.norm() + self.w.v.norm() + p.z_m) * e.norm();
        let u = (-&d.k * x + &u_ad)
            .add_scalar(v)
            .map(|u| u.clamp(p.u_min.unwrap_or(f64::MIN), p.u_max.unwrap_or(f64::MAX)));
        let q = e.transpose() * &d.pb; // 1 × m
        let mut sig_hat = DVector::from_element(nh + 1, 1.0);
        sig_hat.rows_mut(0, nh).copy_from(&a);
        let mut sig_prime = DMatrix::zeros(nh + 1, nh);
        for j in 0..nh {
            sig_prime[(j, j)] = a[j] * (1.0 - a[j]);
        }
        let mut wb = DMatrix::zeros(nh + 1, d.m());
        wb.rows_mut(0, nh).copy_from(&self.w.w);
        wb.row_mut(nh).copy_from(&self.w.b_w.transpose());
        let mut vb = DMatrix::zeros(d.n() + 1, nh);
        vb.rows_mut(0, d.n()).copy_from(&self.w.v);
        vb.row_mut(d.n()).copy_from(&self.w.b_v.transpose());
        let mut x1 = DVector::from_element(d.n() + 1, 1.0);
        x1.rows_mut(0, d.n()).copy_from(x);
        let wb_dot = (&sig_hat - &sig_prime * &pre) * &q * p.gamma_w
            - &wb * (p.kappa * p.gamma_w * e.norm());
        let vb_dot = &x1 * &q * wb.transpose() * &sig_prime * p.gamma_v
            - &vb * (p.kappa * p.gamma_v * e.norm());
        let mut mu_dot = DMatrix::zeros(nh, p.n_s);
        for i in 0..p.n_s {
            let col = -self.w.mu.column(i) * z[i]
                + &a * (p.c_w * z[i])
                + &self.w.w * q.transpose() * (p.w_q * z[i]);
            mu_dot.set_column(i, &col);
        }
        let (wb, vb) = (wb + wb_dot * d.h, vb + vb_dot * d.h);
        self.w.w = wb.rows(0, nh).into_owned();
        self.w.b_w = wb.row(nh).transpose();
        self.w.v = vb.rows(0, d.n()).into_owned();
        self.w.b_v = vb.row(d.n()).transpose();
        self.w.mu += mu_dot * d.h;
        self.x_ref = &d.phi * &self.x_ref + &d.gamma * s;
        (u, u_ad, m_r)
    }
}

#[test]
fn matches_a_literal_block_matrix_transcription() {
    let (a, b, b_r) = (
        DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, -0.5, 0.3, 0.2, 0.0, -2.0]),
        DMatrix::from_row_slice(3, 2, &[0.0, 0.1, 1.0, 0.0, 0.5, -1.0]),
        DMatrix::from_column_slice(3, 1, &[-1.0, 0.0, 0.5]),
    );
    let design = Design::new(&a, &b, &b_r, 2.0, 0.5, 0.01).unwrap();
    let params = ControllerParams {
        n_hidden: 4,
        n_s: 3,
        kappa: 0.3,
        k_z: 0.2,
        z_m: 1.5,
        u_min: Some(-0.7),
        u_max: Some(10.0),
        ..ControllerParams::default()
    };
    let mut weights = Weights::seeded(3, 2, 4, 3, 5);
    weights.w = DMatrix::from_fn(4, 2, |i, j| 0.3 * i as f64 - 0.4 * j as f64);
    weights.b_w = DVector::from_column_slice(&[0.1, -0.2]);
    let x_ref0 = [0.01, 0.0, -0.02];
    let mut reference = Reference {
        w: weights.clone(),
        x_ref: DVector::from_column_slice(&x_ref0),
    };
    let mut c = MannController::new(&params, design.clone(), weights, &x_ref0).unwrap();
    let mut clamped = 0;
    for k in 0..50 {
        let t = k as f64 * 0.01;
        let x = DVector::from_column_slice(&[0.3 * t.sin(), 0.2 * (2.0 * t).cos(), -0.1 * t]);
        let (u, u_ad, m_r) = reference.step(&design, &params, &x, 0.05);
        c.step(x.as_slice(), 0.05);
        let diff = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        };
        assert!(
            diff(c.u(), u.as_slice()) < 1e-13,
            "tick {k}: u {:?} vs {u}",
            c.u()
        );
        assert!(diff(c.u_ad(), u_ad.as_slice()) < 1e-13, "tick {k}: u_ad");
        assert!(
            diff(c.memory_read_output(), m_r.as_slice()) < 1e-13,
            "tick {k}: M_r"
        );
        let w = c.weights();
        for (name, got, want) in [
            ("V", w.v.as_slice(), reference.w.v.as_slice()),
            ("b_v", w.b_v.as_slice(), reference.w.b_v.as_slice()),
            ("W", w.w.as_slice(), reference.w.w.as_slice()),
            ("b_w", w.b_w.as_slice(), reference.w.b_w.as_slice()),
            ("mu", w.mu.as_slice(), reference.w.mu.as_slice()),
            ("x_ref", c.x_ref(), reference.x_ref.as_slice()),
        ] {
            assert!(
                diff(got, want) < 1e-13,
                "tick {k}: {name} {got:?} vs {want:?}"
            );
        }
        assert!((c.attention().iter().sum::<f64>() - 1.0).abs() < 1e-15);
        clamped += usize::from(c.u()[1] == -0.7);
    }
    assert!(
        clamped > 0 && clamped < 50,
        "the clamp of u_1 should bite on some ticks only ({clamped})"
    );
}

#[test]
fn large_memory_scores_stay_finite() {
    let params = ControllerParams {
        n_s: 3,
        ..ControllerParams::default()
    };
    let mut w = Weights::seeded(3, 1, 4, 3, 0);
    w.mu = DMatrix::from_fn(4, 3, |i, j| 1e3 * (1.0 + i as f64 + 2.0 * j as f64));
    let mut c = MannController::new(
        &params,
        Design::b747(1.0, 1.0, 0.001).unwrap(),
        w,
        &[0.0; 3],
    )
    .unwrap();
    c.step(&[0.01, 0.02, -0.01], 0.05);
    assert!(
        c.attention().iter().all(|z| z.is_finite()),
        "{:?}",
        c.attention()
    );
    assert_eq!(c.attention()[2], 1.0);
    assert!(c.u()[0].is_finite() && c.memory_read_output().iter().all(|v| v.is_finite()));
}

#[test]
fn constructor_rejects_inconsistent_inputs() {
    let d = || Design::b747(1.0, 1.0, 0.001).unwrap();
    let p = ControllerParams::default();
    let w = || Weights::seeded(3, 1, 4, 1, 0);
    let err = Controller::new(&p, d(), w(), &[0.0; 2]).unwrap_err();
    assert_eq!(err.to_string(), "x_ref0: expected length 3, got length 2");
    let err = Controller::new(&p, d(), Weights::seeded(3, 1, 5, 1, 0), &[0.0; 3]).unwrap_err();
    assert!(matches!(err, ControllerError::Weights(_)));
    assert_eq!(err.to_string(), "weights key `V`: expected 3×4, got 3×5");
    let err = Controller::new(
        &ControllerParams {
            n_s: 0,
            ..p.clone()
        },
        d(),
        Weights::seeded(3, 1, 4, 0, 0),
        &[0.0; 3],
    )
    .unwrap_err();
    assert!(matches!(
        err,
        ControllerError::InvalidCount { name: "n_s", .. }
    ));
    let err = Controller::new(
        &ControllerParams {
            gamma_v: -1.0,
            ..p.clone()
        },
        d(),
        w(),
        &[0.0; 3],
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "controller parameter gamma_v = -1 must be finite and >= 0"
    );
    let err = Controller::new(
        &ControllerParams {
            c_w: f64::NAN,
            ..p.clone()
        },
        d(),
        w(),
        &[0.0; 3],
    )
    .unwrap_err();
    assert!(matches!(
        err,
        ControllerError::InvalidGain { name: "c_w", .. }
    ));
    let err = Controller::new(
        &ControllerParams {
            u_min: Some(1.0),
            u_max: Some(-1.0),
            ..p.clone()
        },
        d(),
        w(),
        &[0.0; 3],
    )
    .unwrap_err();
    assert!(matches!(err, ControllerError::InvalidClamp { .. }));
    let mut bad = d();
    bad.pb = DMatrix::zeros(3, 2);
    let err = Controller::new(&p, bad, w(), &[0.0; 3]).unwrap_err();
    assert_eq!(err.to_string(), "design.pb: expected 3×1, got 3×2");
    // The plain NN accepts n_s = 0 (it has no memory).
    let nn = ControllerParams {
        kind: ControllerKind::Nn,
        n_s: 0,
        ..p
    };
    assert!(Controller::new(&nn, d(), Weights::seeded(3, 1, 4, 0, 0), &[0.0; 3]).is_ok());
}

#[test]
fn params_default_and_serde_names() {
    let p = ControllerParams::default();
    assert_eq!(
        (p.kind, p.n_hidden, p.n_s, p.c_w, p.w_q),
        (ControllerKind::Mann, 4, 1, 0.75, 1.0)
    );
    assert_eq!(
        (p.gamma_w, p.gamma_v, p.kappa, p.k_z, p.z_m),
        (10.0, 10.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(
        (p.w_regressor, p.u_min, p.u_max),
        (WRegressor::Sigma, None, None)
    );
    assert_eq!(
        serde_json::to_string(&ControllerKind::Mann).unwrap(),
        "\"mann\""
    );
    assert_eq!(
        serde_json::to_string(&ControllerKind::Nn).unwrap(),
        "\"nn\""
    );
    assert_eq!(
        serde_json::to_string(&WRegressor::SigmaPlusMemory).unwrap(),
        "\"sigma_plus_memory\""
    );
    assert_eq!(
        serde_json::from_str::<WRegressor>("\"sigma\"").unwrap(),
        WRegressor::Sigma
    );
    assert!(serde_json::from_str::<ControllerKind>("\"Mann\"").is_err());
}
