//! The zero-order-hold discretisation inverted by series: `A = log(Φ)/h` and
//! `B = (h Ψ)⁻¹ Γ` with `Ψ = Σ (A h)^k/(k+1)!`. Both converge fast because
//! `A h` is small at control rates.

use nalgebra::DMatrix;

/// Terms of the series for `log(Φ)` and `Ψ`.
const SERIES_TERMS: usize = 30;

/// `log(I + E) = Σ_{k≥1} (-1)^{k+1} E^k / k`, from `E = Φ − I` (kept apart for precision).
pub(super) fn log_series(e: &DMatrix<f64>) -> DMatrix<f64> {
    let mut term = e.clone();
    let mut sum = DMatrix::zeros(e.nrows(), e.ncols());
    for k in 1..=SERIES_TERMS {
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        sum += &term * (sign / k as f64);
        term = &term * e;
    }
    sum
}

/// `Ψ = Σ_{k≥0} M^k / (k+1)!` for `M = A h`.
pub(super) fn psi_series(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let mut term = DMatrix::identity(n, n);
    let mut sum = DMatrix::zeros(n, n);
    let mut fact = 1.0;
    for k in 0..SERIES_TERMS {
        fact *= (k + 1) as f64;
        sum += &term / fact;
        term = &term * m;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `exp(M)` by its Taylor series (small `M`).
    fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
        let n = m.nrows();
        let (mut term, mut sum) = (DMatrix::identity(n, n), DMatrix::identity(n, n));
        for k in 1..40 {
            term = &term * m / k as f64;
            sum += &term;
        }
        sum
    }

    #[test]
    fn the_series_invert_the_zero_order_hold_discretisation() {
        // A singular A (an integrator state), as the B747's is.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, -0.5, 2.0, 0.0, -3.0, -0.7]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.3, -1.2]);
        let h = 1e-3;
        let phi = expm(&(&a * h));
        let gamma = &psi_series(&(&a * h)) * &b * h;
        let a_back = log_series(&(phi - DMatrix::identity(3, 3))) / h;
        assert!((&a_back - &a).amax() < 1e-9, "{a_back} vs {a}");
        let b_back = psi_series(&(&a_back * h)).try_inverse().unwrap() * gamma / h;
        assert!((&b_back - &b).amax() < 1e-9, "{b_back} vs {b}");
    }
}
