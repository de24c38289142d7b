//! Continuous-time algebraic Riccati equation (CARE).

use nalgebra::DMatrix;

use crate::lyapunov::solve_lyapunov;

/// Largest number of matrix-sign iterations before giving up.
const SIGN_MAX_ITER: usize = 100;
/// Largest number of Newton–Kleinman refinement steps.
const NEWTON_MAX_ITER: usize = 50;

/// Solves `Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0` for the stabilising solution `X`
/// (the one that makes `A − B R⁻¹ Bᵀ X` Hurwitz).
///
/// Method, in two stages:
/// 1. the matrix sign function of the Hamiltonian `H = [[A, −G], [−Q, −Aᵀ]]`
///    (`G = B R⁻¹ Bᵀ`) by the Newton iteration `Z ← (Z/c + c Z⁻¹)/2` with
///    determinant scaling `c = |det Z|^{1/2n}`; the stable invariant subspace
///    gives `X` from `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]` (least squares by SVD).
///    This needs no initial stabilising gain;
/// 2. Newton–Kleinman refinement from that `X`: with `K = R⁻¹ Bᵀ X`, solve
///    `(A − BK)ᵀ X + X (A − BK) = −(Q + Kᵀ R K)` until `K` stops changing,
///    which brings the residual to rounding level.
///
/// Returns `None` when no stabilising solution was found: `(A, B)` not
/// stabilisable, Hamiltonian eigenvalues on the imaginary axis, `R` not
/// invertible, inconsistent shapes, or a closed loop that is not Hurwitz.
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return None;
    }
    let r_inv = r.clone().try_inverse()?;
    let g = b * &r_inv * b.transpose();
    let x0 = sign_function_solution(a, &g, q)?;
    let mut k = &r_inv * b.transpose() * &x0;
    if !is_hurwitz(&(a - b * &k)) {
        return None;
    }
    let mut x = x0;
    for _ in 0..NEWTON_MAX_ITER {
        let a_k = a - b * &k;
        let c = q + k.transpose() * r * &k;
        x = solve_lyapunov(&a_k, &c)?;
        let k_next = &r_inv * b.transpose() * &x;
        let change = (&k_next - &k).norm();
        k = k_next;
        if change <= 1e-15 * (1.0 + k.norm()) {
            break;
        }
    }
    let residual = a.transpose() * &x + &x * a - &x * &g * &x + q;
    let scale = 1.0 + q.norm() + (a.transpose() * &x).norm() + (&x * &g * &x).norm();
    (is_hurwitz(&(a - &g * &x)) && residual.norm() <= 1e-10 * scale).then_some(x)
}

/// The stabilising CARE solution from the matrix sign function of the Hamiltonian.
fn sign_function_solution(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut z = DMatrix::<f64>::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut scaling = true;
    let mut converged = false;
    for _ in 0..SIGN_MAX_ITER {
        let lu = z.clone().lu();
        let det = lu.determinant();
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = lu.try_inverse()?;
        let c = if scaling {
            det.abs().powf(1.0 / (2 * n) as f64)
        } else {
            1.0
        };
        let next = (&z / c + &inv * c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change < 1e-2 {
            scaling = false;
        }
        if change < 1e-14 {
            converged = true;
            break;
        }
    }
    if !converged && (&z * &z - DMatrix::identity(2 * n, 2 * n)).norm() > 1e-6 {
        return None;
    }
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    let x = lhs.svd(true, true).solve(&rhs, 1e-12).ok()?;
    let x = (&x + x.transpose()) * 0.5;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// True when every eigenvalue of `m` has a strictly negative real part.
pub(crate) fn is_hurwitz(m: &DMatrix<f64>) -> bool {
    m.iter().all(|v| v.is_finite()) && m.complex_eigenvalues().iter().all(|l| l.re < 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_riccati() {
        // 2 a x − x² b²/r + q = 0 with a = 1, b = 1, q = 1, r = 1: x = 1 + √2.
        let one = DMatrix::from_element(1, 1, 1.0);
        let x = solve_care(&one, &one, &one, &one).unwrap();
        assert!((x[(0, 0)] - (1.0 + 2f64.sqrt())).abs() < 1e-13);
    }

    #[test]
    fn hurwitz_check() {
        assert!(is_hurwitz(&DMatrix::from_element(1, 1, -1.0)));
        assert!(!is_hurwitz(&DMatrix::from_element(1, 1, 0.0)));
    }
}
