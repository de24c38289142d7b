//! The mannhil harness: configs, the offline closed loop, the real-time
//! processes over iceoryx2, timing, deadline monitoring and reports.
//!
//! Its public surface is what the `mannhil` binary ([`cli`]) and the
//! property tests need (configs, scenarios, the run layer, the transport
//! re-exported from `mannhil-sdk`); everything else is crate-private, so the
//! compiler sees dead code. A plant of your own needs only `mannhil-sdk`.

pub(crate) mod bench;
pub(crate) mod check;
pub mod cli;
pub(crate) mod closed_loop;
pub mod config;
pub(crate) mod conform;
pub(crate) mod fmu;
pub(crate) mod host;
pub(crate) mod html;
pub mod margin;
pub(crate) mod output;
pub(crate) mod paper;
pub(crate) mod plant_sim;
pub(crate) mod record;
pub mod replay;
pub mod run;
pub mod scenario;

pub use mannhil_sdk::{clock, realtime, signals, transport};
