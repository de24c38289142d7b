//! The mannhil plant SDK: what a process needs to close the loop with the
//! mannhil controller, and nothing else (no CLI, no plotting, no config).
//!
//! - [`transport`]: the repr(C) wire messages ([`transport::wire`]), the
//!   per-run iceoryx2 service names, the Hello/HelloAck handshake and the two
//!   endpoints ([`transport::PlantEndpoint`], [`transport::ControllerEndpoint`]);
//! - [`clock`]: `CLOCK_MONOTONIC` nanoseconds and the sleep-then-spin wait;
//! - [`realtime`]: pinning to a core and asking for SCHED_FIFO / `mlockall`;
//! - [`plant`]: a plant in a few lines — implement [`plant::Simulator`] and
//!   run it with [`plant::PlantRunner`], which speaks the whole protocol;
//! - [`signals`]: SIGINT / SIGTERM / SIGHUP as a stop flag;
//! - [`usage`]: the thread's CPU time and context switches, read lazily.
//!
//! The protocol is specified in `docs/protocol.md`; `examples/rust_plant.rs`
//! is a complete plant built on this crate.
//!
//! ```
//! use mannhil_sdk::transport::{RunId, ServiceNames};
//!
//! let names = ServiceNames::new(RunId(0x3f2a));
//! assert_eq!(names.state, "mannhil/0000000000003f2a/state");
//! ```

pub mod clock;
pub mod plant;
pub mod realtime;
pub mod signals;
pub mod transport;
pub mod usage;
