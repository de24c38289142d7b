//! Continuous-time Lyapunov equation `Aᵀ X + X A = −C`.

use nalgebra::DMatrix;

/// Solves the continuous-time Lyapunov equation `Aᵀ X + X A = −C` for `X`.
///
/// Method: the equation is vectorised (column-major `vec`) into the `n² × n²`
/// linear system `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = −vec C` and solved by LU with full
/// pivoting, followed by one step of iterative refinement. The cost is
/// `O(n⁶)`, which is negligible for the small plants this crate is meant for
/// (`n` up to a few tens). When `C` is symmetric the result is symmetrised.
///
/// Returns `None` if `A` is not square, `C` has another shape, or the system is
/// singular (some pair of eigenvalues of `A` satisfies `λᵢ + λⱼ = 0`).
pub fn solve_lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    if a.ncols() != n || c.shape() != (n, n) {
        return None;
    }
    let nn = n * n;
    let mut l = DMatrix::<f64>::zeros(nn, nn);
    for j in 0..n {
        for i in 0..n {
            let row = i + j * n;
            for k in 0..n {
                // (Aᵀ X)[i, j] = Σ_k A[k, i] X[k, j]
                l[(row, k + j * n)] += a[(k, i)];
                // (X A)[i, j] = Σ_k X[i, k] A[k, j]
                l[(row, i + k * n)] += a[(k, j)];
            }
        }
    }
    let rhs = DMatrix::from_iterator(nn, 1, c.iter().map(|v| -v));
    let lu = l.clone().full_piv_lu();
    let mut sol = lu.solve(&rhs)?;
    let residual = &rhs - &l * &sol;
    sol += lu.solve(&residual)?;
    let mut x = DMatrix::from_column_slice(n, n, sol.as_slice());
    if x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    if c == &c.transpose() {
        x = (&x + x.transpose()) * 0.5;
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_case() {
        let a = DMatrix::from_element(1, 1, -2.0);
        let c = DMatrix::from_element(1, 1, 1.0);
        let x = solve_lyapunov(&a, &c).unwrap();
        assert!((x[(0, 0)] - 0.25).abs() < 1e-15);
    }

    #[test]
    fn singular_is_none() {
        let a = DMatrix::<f64>::zeros(2, 2);
        assert!(solve_lyapunov(&a, &DMatrix::identity(2, 2)).is_none());
    }
}
