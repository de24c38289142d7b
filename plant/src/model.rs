//! The linear part of the plant: `ẋ = A x + B (u + f) + B_r s`.

use nalgebra::{DMatrix, DVector};

use crate::PlantError;

/// The matrices `A` (n×n), `B` (n×m) and `B_r` (n) of docs/model.md §1.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// State matrix `A`.
    pub a: DMatrix<f64>,
    /// Input matrix `B`, through which both `u` and the matched uncertainty enter.
    pub b: DMatrix<f64>,
    /// Command input vector `B_r`.
    pub b_r: DVector<f64>,
}

impl LinearModel {
    /// Builds a model from row-major rows, checking that the shapes fit and
    /// every entry is finite.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        b_r: DVector<f64>,
    ) -> Result<LinearModel, PlantError> {
        let n = a.nrows();
        if n == 0 || a.ncols() != n {
            return Err(PlantError::Dimensions(format!(
                "A must be square and non-empty, got {}x{}",
                a.nrows(),
                a.ncols()
            )));
        }
        if b.nrows() != n || b.ncols() == 0 {
            return Err(PlantError::Dimensions(format!(
                "B must be {n}xm with m >= 1, got {}x{}",
                b.nrows(),
                b.ncols()
            )));
        }
        if b_r.len() != n {
            return Err(PlantError::Dimensions(format!(
                "B_r must have {n} entries, got {}",
                b_r.len()
            )));
        }
        for (name, value) in a
            .iter()
            .map(|v| ("A", *v))
            .chain(b.iter().map(|v| ("B", *v)))
            .chain(b_r.iter().map(|v| ("B_r", *v)))
        {
            if !value.is_finite() {
                return Err(PlantError::NonFinite { name, value });
            }
        }
        Ok(LinearModel { a, b, b_r })
    }

    /// The paper's Boeing-747 longitudinal model at 0.8 Mach / 6000 m with the
    /// integrator of the angle-of-attack error appended: `x = [e_I, α, q]`
    /// (docs/model.md §1, preset `"b747"`).
    pub fn b747() -> LinearModel {
        LinearModel {
            a: DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, -0.32, 0.86, 0.0, -0.93, -0.43]),
            b: DMatrix::from_row_slice(3, 1, &[0.0, -0.02, -1.16]),
            b_r: DVector::from_column_slice(&[-1.0, 0.0, 0.0]),
        }
    }

    /// The state dimension `n`.
    pub fn n(&self) -> usize {
        self.a.nrows()
    }

    /// The input dimension `m`.
    pub fn m(&self) -> usize {
        self.b.ncols()
    }
}
