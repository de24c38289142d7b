//! The margin search against theory (docs/margin.md "The LQR's delay
//! margin"): with both learning rates zero and no uncertainty the controller
//! is the LQR, and the largest stable constant input delay in whole periods
//! follows from the delay-augmented discrete loop. Computed here on its own:
//! the plant's exact zero-order hold, the crossover of its loop gain, and
//! the spectral radius of the augmented transition matrix on either side.

use std::path::Path;

use controller::{Design, b747_plant};
use harness::config::ScenarioConfig;
use harness::margin::{Fault, OnMiss, largest_passing, trial};
use nalgebra::{Complex, DMatrix};

/// `(A_d, B_d)`: the exact zero-order hold of `(A, B)` over `h`.
fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = aug.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// The transition of `[x_k, u_{k−1}, …, u_{k−d}]` under `u_k = −K x_k`
/// with the plant applying `u_{k−d}`.
fn augmented(ad: &DMatrix<f64>, bd: &DMatrix<f64>, k: &DMatrix<f64>, d: usize) -> DMatrix<f64> {
    let (n, m) = (ad.nrows(), bd.ncols());
    if d == 0 {
        return ad - bd * k;
    }
    let size = n + d * m;
    let mut t = DMatrix::<f64>::zeros(size, size);
    t.view_mut((0, 0), (n, n)).copy_from(ad);
    t.view_mut((0, n + (d - 1) * m), (n, m)).copy_from(bd);
    t.view_mut((n, 0), (m, n)).copy_from(&(-k));
    for j in 1..d {
        t.view_mut((n + j * m, n + (j - 1) * m), (m, m))
            .fill_with_identity();
    }
    t
}

fn spectral_radius(t: &DMatrix<f64>) -> f64 {
    t.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// The loop gain `K (zI − A_d)⁻¹ B_d` at `z = e^{jω}` (one input).
fn loop_gain(ad: &DMatrix<f64>, bd: &DMatrix<f64>, k: &DMatrix<f64>, w: f64) -> Complex<f64> {
    let n = ad.nrows();
    let z = Complex::new(w.cos(), w.sin());
    let zi_a = DMatrix::<Complex<f64>>::identity(n, n) * z - ad.map(|v| Complex::new(v, 0.0));
    let inv = zi_a.try_inverse().expect("no pole on the unit circle here");
    (k.map(|v| Complex::new(v, 0.0)) * inv * bd.map(|v| Complex::new(v, 0.0)))[(0, 0)]
}

/// The delay margin from the crossovers of `|L(e^{jω})| = 1`: the smallest
/// phase margin over frequency, `(π + arg L) / ω`, in periods.
fn crossover_margin(ad: &DMatrix<f64>, bd: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
    let grid: Vec<f64> = (0..40_000)
        .map(|i| 1e-6 * (std::f64::consts::PI / 1e-6).powf(i as f64 / 39_999.0))
        .collect();
    let excess = |w: f64| loop_gain(ad, bd, k, w).norm() - 1.0;
    let mut margin = f64::INFINITY;
    for pair in grid.windows(2) {
        let (mut lo, mut hi) = (pair[0], pair[1]);
        if excess(lo).signum() == excess(hi).signum() {
            continue;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if excess(mid).signum() == excess(lo).signum() {
                lo = mid
            } else {
                hi = mid
            }
        }
        let w = 0.5 * (lo + hi);
        let phase = (std::f64::consts::PI + loop_gain(ad, bd, k, w).arg())
            .rem_euclid(2.0 * std::f64::consts::PI);
        margin = margin.min(phase / w);
    }
    margin
}

/// The LQR scenario at `rate_hz`: example 1's config, learning off, no uncertainty.
fn lqr_config(rate_hz: f64) -> ScenarioConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/ex1_mann_n4.toml");
    let sets = [
        "controller.gamma_w=0",
        "controller.gamma_v=0",
        "plant.example=0",
    ];
    let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sets.push(format!("run.rate_hz={rate_hz}"));
    ScenarioConfig::load(&path, &sets).expect("the config loads")
}

#[test]
fn the_searched_delay_margin_of_the_lqr_matches_its_eigenvalues() {
    for rate_hz in [100.0, 1000.0] {
        let h = 1.0 / rate_hz;
        let (a, b, _) = b747_plant();
        let k = Design::b747(1.0, 1.0, h).expect("the paper's design").k;
        let (ad, bd) = zoh(&a, &b, h);
        let theory = crossover_margin(&ad, &bd, &k);
        // The largest whole delay is below the crossover's margin: check the
        // spectral radius on either side of it.
        let d = theory.ceil() as usize - 1;
        let (inside, outside) = (
            spectral_radius(&augmented(&ad, &bd, &k, d)),
            spectral_radius(&augmented(&ad, &bd, &k, d + 1)),
        );
        assert!(
            inside < 1.0 && outside > 1.0,
            "{rate_hz} Hz: ρ({d}) = {inside}, ρ({}) = {outside}",
            d + 1
        );

        let config = lqr_config(rate_hz);
        let upper = (config.steps() / 4) as f64;
        let (searched, past) = largest_passing(upper, true, |periods| {
            let t = trial(
                &config,
                Fault::Delay {
                    periods: periods as u32,
                },
                OnMiss::Hold,
                0,
            )?;
            Ok((t.stable(0.01), t))
        })
        .expect("the trials run");
        let error = (searched - d as f64).abs() / d as f64;
        println!(
            "{rate_hz} Hz: eigenvalues {d} periods (crossover {theory:.2}; ρ {inside:.6} / {outside:.6}), search {searched} (next: {:?} /s), error {:.2} %",
            past.and_then(|t| t.rate_per_s),
            100.0 * error
        );
        assert!(
            error <= 0.03,
            "{rate_hz} Hz: the search found {searched}, the eigenvalues {d}"
        );
    }
}
