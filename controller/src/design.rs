//! Offline design of the baseline LQR, the reference model and its Lyapunov matrix.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

use crate::care::{is_hurwitz, solve_care};
use crate::lyapunov::solve_lyapunov;

/// Why a [`Design`] could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    /// A matrix has the wrong shape.
    #[error("design matrix {name}: expected {expected}, got {got}")]
    Dimension {
        /// Which matrix (`A`, `B` or `B_r`).
        name: &'static str,
        /// The expected shape, e.g. `3×3`.
        expected: String,
        /// The shape that was given.
        got: String,
    },
    /// A matrix entry is NaN or infinite.
    #[error("design matrix {name}[{row}][{col}] = {value} is not finite")]
    NonFiniteEntry {
        /// Which matrix.
        name: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A scalar parameter is non-finite or not strictly positive.
    #[error("design parameter {name} = {value} must be finite and > 0")]
    NonPositive {
        /// Which parameter (`k_v`, `k_r` or `h`).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// `(A, B)` is not stabilisable, so the LQR Riccati equation has no stabilising solution.
    #[error("(A, B) is not stabilisable: the LQR Riccati equation has no stabilising solution")]
    NotStabilisable,
}

/// Everything docs/model.md §2 precomputes once, for a plant `ẋ = A x + B (u + f) + B_r s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// LQR gain `K` (`m × n`) of `(A, B)` with `Q = K_v I`, `R = K_r I`; `u_bl = −K x`.
    pub k: DMatrix<f64>,
    /// Reference-model matrix `A_ref = A − B K` (`n × n`, Hurwitz).
    pub a_ref: DMatrix<f64>,
    /// `P` solving `A_refᵀ P + P A_ref = −Q` (`n × n`, symmetric positive definite).
    pub p: DMatrix<f64>,
    /// `P B` (`n × m`), so that `q_μ = eᵀ P B`.
    pub pb: DMatrix<f64>,
    /// `Φ = e^{A_ref h}`, the exact zero-order-hold state transition of the reference model.
    pub phi: DMatrix<f64>,
    /// `Γ = ∫₀ʰ e^{A_ref τ} dτ B_r` (length `n`), the exact zero-order-hold command input.
    pub gamma: DVector<f64>,
    /// `Γ_u = ∫₀ʰ e^{A_ref τ} dτ B` (`n × m`), the zero-order hold of an input
    /// held over one period: how the hedged reference model takes the
    /// saturation deficit (docs/model.md §2.9).
    pub gamma_u: DMatrix<f64>,
    /// Control period `h` in seconds.
    pub h: f64,
}

impl Design {
    /// Computes the design for `(A, B, B_r)` (`n×n`, `n×m`, `n×1`), LQR weights
    /// `Q = k_v I_n`, `R = k_r I_m` and period `h`.
    ///
    /// `K` comes from [`solve_care`](crate::solve_care); `Φ` and `Γ` are the
    /// top blocks of `exp(h [[A_ref, B_r], [0, 0]])`.
    pub fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        b_r: &DMatrix<f64>,
        k_v: f64,
        k_r: f64,
        h: f64,
    ) -> Result<Design, DesignError> {
        let n = a.nrows();
        check_shape("A", a, n.max(1), n.max(1))?;
        let m = b.ncols();
        check_shape("B", b, n, m.max(1))?;
        check_shape("B_r", b_r, n, 1)?;
        for (name, mat) in [("A", a), ("B", b), ("B_r", b_r)] {
            check_finite(name, mat)?;
        }
        for (name, value) in [("k_v", k_v), ("k_r", k_r), ("h", h)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(DesignError::NonPositive { name, value });
            }
        }
        let q = DMatrix::identity(n, n) * k_v;
        let r = DMatrix::identity(m, m) * k_r;
        let x = solve_care(a, b, &q, &r).ok_or(DesignError::NotStabilisable)?;
        let k = b.transpose() * &x / k_r;
        let a_ref = a - b * &k;
        if !is_hurwitz(&a_ref) {
            return Err(DesignError::NotStabilisable);
        }
        let p = solve_lyapunov(&a_ref, &q).ok_or(DesignError::NotStabilisable)?;
        let pb = &p * b;
        let mut aug = DMatrix::<f64>::zeros(n + 1, n + 1);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&a_ref * h));
        aug.view_mut((0, n), (n, 1)).copy_from(&(b_r * h));
        let e = aug.exp();
        let phi = e.view((0, 0), (n, n)).into_owned();
        let gamma = DVector::from_iterator(n, e.view((0, n), (n, 1)).iter().copied());
        let gamma_u = zoh_input(&a_ref, b, h);
        Ok(Design {
            k,
            a_ref,
            p,
            pb,
            phi,
            gamma,
            gamma_u,
            h,
        })
    }

    /// The paper's plant ("b747", docs/model.md §1) designed with LQR weights `k_v`, `k_r` and period `h`.
    pub fn b747(k_v: f64, k_r: f64, h: f64) -> Result<Design, DesignError> {
        let (a, b, b_r) = b747_plant();
        Design::new(&a, &b, &b_r, k_v, k_r, h)
    }

    /// State dimension `n`.
    pub fn n(&self) -> usize {
        self.a_ref.nrows()
    }

    /// Input dimension `m`.
    pub fn m(&self) -> usize {
        self.k.nrows()
    }
}

/// The paper's plant matrices `(A, B, B_r)` of docs/model.md §1 (Boeing 747 longitudinal
/// dynamics with the angle-of-attack error integrator, `x = [e_I, α, q]`).
pub fn b747_plant() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, -0.32, 0.86, 0.0, -0.93, -0.43]);
    let b = DMatrix::from_column_slice(3, 1, &[0.0, -0.02, -1.16]);
    let b_r = DMatrix::from_column_slice(3, 1, &[-1.0, 0.0, 0.0]);
    (a, b, b_r)
}

/// `∫₀ʰ e^{A τ} dτ B`: the top-right block of `exp(h [[A, B], [0, 0]])`.
fn zoh_input(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    aug.exp().view((0, n), (n, m)).into_owned()
}

/// Fails unless `mat` is `rows × cols`.
fn check_shape(
    name: &'static str,
    mat: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), DesignError> {
    if mat.shape() == (rows, cols) {
        Ok(())
    } else {
        Err(DesignError::Dimension {
            name,
            expected: format!("{rows}×{cols}"),
            got: format!("{}×{}", mat.nrows(), mat.ncols()),
        })
    }
}

/// Fails on the first non-finite entry of `mat`.
fn check_finite(name: &'static str, mat: &DMatrix<f64>) -> Result<(), DesignError> {
    for row in 0..mat.nrows() {
        for col in 0..mat.ncols() {
            let value = mat[(row, col)];
            if !value.is_finite() {
                return Err(DesignError::NonFiniteEntry {
                    name,
                    row,
                    col,
                    value,
                });
            }
        }
    }
    Ok(())
}
