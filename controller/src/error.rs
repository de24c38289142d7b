//! Errors of building a controller.

use thiserror::Error;

use crate::weights::WeightsError;

/// Why a controller could not be built from the given parameters, design and weights.
#[derive(Debug, Error)]
pub enum ControllerError {
    /// A vector or matrix does not fit the design's `n`, `m`.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// What was checked, e.g. `x_ref0`.
        what: &'static str,
        /// The expected shape.
        expected: String,
        /// The shape that was given.
        got: String,
    },
    /// The weights do not fit `n`, `m`, `N`, `n_s`, or hold a non-finite value.
    #[error(transparent)]
    Weights(#[from] WeightsError),
    /// A gain is NaN, infinite or negative.
    #[error("controller parameter {name} = {value} must be finite and >= 0")]
    InvalidGain {
        /// The parameter's name.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A size parameter is too small.
    #[error("controller parameter {name} = {value} must be >= 1")]
    InvalidCount {
        /// The parameter's name (`n_hidden` or `n_s`).
        name: &'static str,
        /// The offending value.
        value: usize,
    },
    /// The clamp range is empty or NaN.
    #[error("control clamp [u_min, u_max] = [{u_min}, {u_max}] is empty or NaN")]
    InvalidClamp {
        /// Lower bound (−∞ when not configured).
        u_min: f64,
        /// Upper bound (+∞ when not configured).
        u_max: f64,
    },
}
