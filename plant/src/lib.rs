//! Linear plants with matched, abruptly changing uncertainty, as a pure library.
//!
//! The plant of docs/model.md §1 is `ẋ = A x + B (u + f_t(x)) + B_r s`. This crate holds
//! the model ([`LinearModel`], with the paper's Boeing-747 preset), the
//! uncertainty and its schedule of abrupt changes ([`Uncertainty`], the paper's
//! examples 1–4), the command signals ([`Command`]) and the fixed-step
//! integrator ([`Plant`]: classic RK4 with sub-steps, zero-order-hold input).
//! Nothing here does I/O or allocates after construction.
//!
//! ```
//! use plant::{Command, LinearModel, Plant, Uncertainty};
//!
//! let mut plant = Plant::new(LinearModel::b747(), Uncertainty::example(1).unwrap(), 10, 0.001).unwrap();
//! let s = Command::step_deg(3.0).value(0.0);
//! plant.advance(&[0.0], s);
//! assert!((plant.time() - 0.001).abs() < 1e-15);
//! assert!(plant.state()[0] < 0.0); // the integrator of the α error moves first
//! ```

mod command;
mod error;
mod integrator;
mod model;
mod uncertainty;

pub use command::Command;
pub use error::PlantError;
pub use integrator::Plant;
pub use model::LinearModel;
pub use uncertainty::{Change, Uncertainty, UncertaintyForm};
