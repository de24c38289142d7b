//! Write a plant in a few lines: implement [`Simulator`] (what the plant is,
//! `reset`, `advance`) and hand it to a [`PlantRunner`], which does the rest of
//! the protocol (docs/protocol.md): the handshake, the clock (sleep then spin
//! on absolute ticks, or lockstep), deadlines, held and late controls, skipped
//! ticks, liveness of the controller in both clock modes, END both ways and
//! Ctrl-C. The built-in plant of `mannhil run` is such a user too.
//!
//! ```no_run
//! use mannhil_sdk::plant::{Outputs, PlantInfo, PlantRunner, RunParams, SimError, Simulator, Step};
//! use mannhil_sdk::transport::RunId;
//!
//! /// A first-order lag ẏ = (u − y) / τ, sent as one output.
//! struct Lag { y: f64 }
//!
//! impl Simulator for Lag {
//!     fn info(&self) -> PlantInfo { PlantInfo::new(1, 1).id("lag tau=0.5") }
//!     fn reset(&mut self, _run: &RunParams, out: &mut Outputs) -> Result<(), SimError> {
//!         self.y = 0.0;
//!         out.x[0] = self.y;
//!         Ok(())
//!     }
//!     fn advance(&mut self, step: &Step<'_>, out: &mut Outputs) -> Result<(), SimError> {
//!         self.y += step.h * (step.u[0] - self.y) / 0.5;
//!         out.x[0] = self.y;
//!         Ok(())
//!     }
//! }
//!
//! let run_id = RunId::from_env().expect("started by mannhil run --plant-cmd");
//! let report = PlantRunner::new(run_id).stop_on_signals().run(&mut Lag { y: 0.0 }, &mut ());
//! std::process::exit(report.exit_code());
//! ```

mod exchange;
mod holds;
mod info;
mod report;
mod runner;
mod tick;

pub use holds::{Hold, MAX_LOGGED_TICKS, TakenControls};
pub use info::{Clock, Outputs, PlantInfo, RunParams, SimError, Simulator, Step};
pub use report::{PlantEnding, PlantReport};
pub use runner::{OnStall, PlantRunner};

/// What the runner tells its monitor; the harness records the plant's step
/// time from it. Every method has an empty default.
pub trait PlantMonitor {
    /// One `advance` took `wall_ns` of wall time.
    fn plant_step(&mut self, wall_ns: u64) {
        let _ = wall_ns;
    }
}

/// No monitor.
impl PlantMonitor for () {}
