//! The MANN and NN model-reference adaptive controllers of Muthirayan &
//! Khargonekar, "Memory Augmented Neural Network Adaptive Controllers", as a
//! pure library: the math of docs/model.md §2 and nothing else (no I/O, no clocks).
//!
//! - [`Design`]: the offline part (LQR gain `K`, `A_ref`, `P`, `PB`, the exact
//!   ZOH `Φ`, `Γ` of the reference model), with its own CARE and Lyapunov solvers
//!   ([`solve_care`], [`solve_lyapunov`]);
//! - [`ControllerParams`]: gains and options, `Default` = the paper's;
//! - [`Weights`]: `V̂, b̂_v, Ŵ, b̂_w, μ`, numpy-compatible seeding and the JSON form of docs/files.md;
//! - [`NnController`], [`MannController`] and the run-time choice [`Controller`],
//!   all driven through [`AdaptiveControl`], whose step is split into the parts
//!   docs/timing.md times. Nothing allocates after construction.
//!
//! ```
//! use controller::{AdaptiveControl, Controller, ControllerParams, Design, Weights};
//!
//! let design = Design::b747(1.0, 1.0, 0.001)?; // K_v = K_r = 1, h = 1 ms
//! let params = ControllerParams::default(); // the paper's MANN, N = 4, n_s = 1
//! let weights = Weights::seeded(3, 1, params.n_hidden, params.n_s, 0);
//! let mut ctrl = Controller::new(&params, design, weights, &[0.0; 3])?;
//! let s = 3f64.to_radians();
//! let u = ctrl.step(&[0.0, 0.01, 0.0], s)[0];
//! assert!(u.is_finite());
//! assert_eq!(ctrl.memory_read_output().len(), 4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod adaptive;
mod care;
mod controller;
mod core;
mod design;
mod error;
mod lyapunov;
mod mann;
mod memory;
mod nn;
mod numpy_rng;
mod params;
mod validate;
mod weights;

pub use adaptive::AdaptiveControl;
pub use care::solve_care;
pub use controller::Controller;
pub use design::{Design, DesignError, b747_plant};
pub use error::ControllerError;
pub use lyapunov::solve_lyapunov;
pub use mann::MannController;
pub use memory::softmax_in_place;
pub use nn::NnController;
pub use params::{ControllerKind, ControllerParams, WRegressor};
pub use weights::{Weights, WeightsError};
