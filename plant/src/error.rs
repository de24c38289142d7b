//! The one error type of plant construction.

/// Why a plant, model, uncertainty or command could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlantError {
    /// The matrices of a model do not fit together.
    #[error("plant matrices do not fit: {0}")]
    Dimensions(String),
    /// A number that must be finite is not.
    #[error("{name} must be finite, got {value}")]
    NonFinite {
        /// The name of the offending value.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is out of its allowed range.
    #[error("{name} {requirement}, got {value}")]
    OutOfRange {
        /// The name of the offending value.
        name: &'static str,
        /// What it must satisfy, e.g. "must be >= 1".
        requirement: &'static str,
        /// The value given, as text.
        value: String,
    },
}
