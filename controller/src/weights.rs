//! The adaptive weights `V̂, b̂_v, Ŵ, b̂_w, μ`, their seeded initialisation and JSON form.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::numpy_rng::NumpyRandom;

/// Why weights could not be read or do not fit a controller.
#[derive(Debug, Error)]
pub enum WeightsError {
    /// The text is not JSON of the docs/model.md §2 schema (a missing or unknown key is named).
    #[error("weights JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// An array has the wrong shape.
    #[error("weights key `{key}`: expected {expected}, got {got}")]
    Shape {
        /// The JSON key (`V`, `b_v`, `W`, `b_w` or `mu`).
        key: &'static str,
        /// The expected shape, e.g. `3×4`.
        expected: String,
        /// What was found.
        got: String,
    },
    /// An entry is NaN or infinite.
    #[error("weights key `{key}`[{row}][{col}] = {value} is not finite")]
    NonFinite {
        /// The JSON key.
        key: &'static str,
        /// Row of the entry (0 for vectors).
        row: usize,
        /// Column of the entry (the index for vectors).
        col: usize,
        /// The offending value.
        value: f64,
    },
}

/// The controller's adaptive parameters (docs/model.md §2 "State").
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// Hidden-layer weights `V̂` (`n × N`).
    pub v: DMatrix<f64>,
    /// Hidden-layer biases `b̂_v` (length `N`).
    pub b_v: DVector<f64>,
    /// Output-layer weights `Ŵ` (`N × m`).
    pub w: DMatrix<f64>,
    /// Output-layer biases `b̂_w` (length `m`).
    pub b_w: DVector<f64>,
    /// External memory `μ` (`N × n_s`), one memory vector per column.
    pub mu: DMatrix<f64>,
}

/// The docs/model.md §2 JSON schema: all matrices row-major, as lists of rows.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsJson {
    #[serde(rename = "V")]
    v: Vec<Vec<f64>>,
    b_v: Vec<f64>,
    #[serde(rename = "W")]
    w: Vec<Vec<f64>>,
    b_w: Vec<f64>,
    mu: Vec<Vec<f64>>,
}

impl Weights {
    /// The docs/model.md §2 initial values: `Ŵ = 0`, `b̂_w = 0`, and `V̂`, `b̂_v`, `μ`
    /// uniform in `[0, 1)`, drawn exactly as numpy does
    /// (`rng = numpy.random.default_rng(seed)`) in this order:
    /// `V = rng.random((n, N))` (row-major), `b_v = rng.random(N)`,
    /// `mu = rng.random((N, n_s))` (row-major). Same seed, same bits.
    pub fn seeded(n: usize, m: usize, n_hidden: usize, n_s: usize, seed: u64) -> Weights {
        let mut rng = NumpyRandom::new(seed);
        let mut draw = std::iter::repeat_with(move || rng.next_f64());
        let v = DMatrix::from_row_iterator(n, n_hidden, draw.by_ref().take(n * n_hidden));
        let b_v = DVector::from_iterator(n_hidden, draw.by_ref().take(n_hidden));
        let mu = DMatrix::from_row_iterator(n_hidden, n_s, draw.take(n_hidden * n_s));
        Weights {
            v,
            b_v,
            w: DMatrix::zeros(n_hidden, m),
            b_w: DVector::zeros(m),
            mu,
        }
    }

    /// Parses the docs/model.md §2 JSON schema and checks it against `n`, `m`, `N = n_hidden`, `n_s`.
    pub fn from_json_str(
        s: &str,
        n: usize,
        m: usize,
        n_hidden: usize,
        n_s: usize,
    ) -> Result<Weights, WeightsError> {
        let json: WeightsJson = serde_json::from_str(s)?;
        Ok(Weights {
            v: matrix_from_rows("V", &json.v, n, n_hidden)?,
            b_v: vector_from("b_v", &json.b_v, n_hidden)?,
            w: matrix_from_rows("W", &json.w, n_hidden, m)?,
            b_w: vector_from("b_w", &json.b_w, m)?,
            mu: matrix_from_rows("mu", &json.mu, n_hidden, n_s)?,
        })
    }

    /// The docs/model.md §2 JSON form (shortest round-trip floats; a non-finite entry becomes `null`).
    pub fn to_json_string(&self) -> String {
        let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
            m.row_iter().map(|r| r.iter().copied().collect()).collect()
        };
        let json = WeightsJson {
            v: rows(&self.v),
            b_v: self.b_v.iter().copied().collect(),
            w: rows(&self.w),
            b_w: self.b_w.iter().copied().collect(),
            mu: rows(&self.mu),
        };
        serde_json::to_string(&json).expect("a struct of f64 lists always serialises")
    }

    /// Checks every shape against `n`, `m`, `N = n_hidden`, `n_s` and that all entries are finite.
    pub fn check(
        &self,
        n: usize,
        m: usize,
        n_hidden: usize,
        n_s: usize,
    ) -> Result<(), WeightsError> {
        check_matrix("V", self.v.shape(), self.v.as_slice(), n, n_hidden)?;
        check_matrix("b_v", self.b_v.shape(), self.b_v.as_slice(), n_hidden, 1)?;
        check_matrix("W", self.w.shape(), self.w.as_slice(), n_hidden, m)?;
        check_matrix("b_w", self.b_w.shape(), self.b_w.as_slice(), m, 1)?;
        check_matrix("mu", self.mu.shape(), self.mu.as_slice(), n_hidden, n_s)
    }
}

/// Builds a `rows × cols` matrix from a list of rows, checking shape and finiteness.
fn matrix_from_rows(
    key: &'static str,
    data: &[Vec<f64>],
    rows: usize,
    cols: usize,
) -> Result<DMatrix<f64>, WeightsError> {
    let shape_error = |got: String| WeightsError::Shape {
        key,
        expected: format!("{rows}×{cols} (list of {rows} rows of {cols})"),
        got,
    };
    if data.len() != rows {
        return Err(shape_error(format!("{} rows", data.len())));
    }
    if let Some((i, row)) = data.iter().enumerate().find(|(_, r)| r.len() != cols) {
        return Err(shape_error(format!("row {i} with {} entries", row.len())));
    }
    let mat = DMatrix::from_fn(rows, cols, |i, j| data[i][j]);
    check_matrix(key, mat.shape(), mat.as_slice(), rows, cols)?;
    Ok(mat)
}

/// Builds a vector of length `len`, checking length and finiteness.
fn vector_from(key: &'static str, data: &[f64], len: usize) -> Result<DVector<f64>, WeightsError> {
    if data.len() != len {
        return Err(WeightsError::Shape {
            key,
            expected: format!("a list of {len}"),
            got: format!("a list of {}", data.len()),
        });
    }
    let vec = DVector::from_column_slice(data);
    check_matrix(key, vec.shape(), vec.as_slice(), len, 1)?;
    Ok(vec)
}

/// Fails unless `shape` is `rows × cols` and every entry of the column-major `data` is finite.
fn check_matrix(
    key: &'static str,
    shape: (usize, usize),
    data: &[f64],
    rows: usize,
    cols: usize,
) -> Result<(), WeightsError> {
    if shape != (rows, cols) {
        return Err(WeightsError::Shape {
            key,
            expected: format!("{rows}×{cols}"),
            got: format!("{}×{}", shape.0, shape.1),
        });
    }
    match data.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(WeightsError::NonFinite {
            key,
            row: k % rows,
            col: k / rows,
            value: data[k],
        }),
        None => Ok(()),
    }
}
