//! A complete external plant in Rust on the `mannhil-sdk` crate: the paper's
//! B747 with uncertainty example 1, integrated by the `plant` crate's RK4.
//! The SDK's [`PlantRunner`] speaks the protocol; this file only says what
//! the plant is and how it steps.
//!
//! ```sh
//! cargo build --release --example rust_plant
//! mannhil run configs/ex1_mann_n4.toml --set run.clock=lockstep \
//!     --plant-cmd target/release/examples/rust_plant
//! ```
//!
//! Started by hand instead, it takes the run id `mannhil run --plant external`
//! prints: `rust_plant --run-id <RUN ID>`.

use mannhil_sdk::plant::{Outputs, PlantInfo, PlantRunner, RunParams, SimError, Simulator, Step};
use mannhil_sdk::transport::RunId;
use plant::{LinearModel, Plant, Uncertainty};

/// The paper's aircraft: `x = [e_I, α, q]`, one elevator input.
struct B747(Plant);

impl B747 {
    fn write(&self, out: &mut Outputs) {
        out.t = self.0.time();
        out.x[..3].copy_from_slice(self.0.state());
        out.f[0] = self.0.uncertainty_now();
    }
}

impl Simulator for B747 {
    fn info(&self) -> PlantInfo {
        PlantInfo::new(3, 1).id("mannhil-b747 example=1 substeps=10")
    }

    fn reset(&mut self, run: &RunParams, out: &mut Outputs) -> Result<(), SimError> {
        let uncertainty = Uncertainty::example(1)?;
        self.0 = Plant::new(LinearModel::b747(), uncertainty, 10, run.h())?;
        self.write(out);
        Ok(())
    }

    fn advance(&mut self, step: &Step<'_>, out: &mut Outputs) -> Result<(), SimError> {
        self.0.advance(step.u, step.s);
        self.write(out);
        Ok(())
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let run_id = match (args.next().as_deref(), args.next()) {
        (Some("--run-id"), Some(id)) => id.parse().ok(),
        (None, _) => RunId::from_env(),
        _ => None,
    };
    let Some(run_id) = run_id else {
        eprintln!(
            "usage: rust_plant [--run-id HEX]   (or MANNHIL_RUN_ID set by mannhil run --plant-cmd)"
        );
        std::process::exit(2);
    };
    let placeholder = Plant::new(LinearModel::b747(), Uncertainty::zero(), 1, 1e-3);
    let mut plant = B747(placeholder.expect("the B747 model is valid"));
    let report = PlantRunner::new(run_id)
        .stop_on_signals()
        .run(&mut plant, &mut ());
    eprintln!("{}", report.summary());
    std::process::exit(report.exit_code());
}
