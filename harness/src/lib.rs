//! The mannhil harness: configs, the offline closed loop, the real-time
//! processes over iceoryx2, timing, deadline monitoring and reports.

pub mod bench;
pub mod check;
pub mod cli;
pub mod closed_loop;
pub mod config;
pub mod floor;
pub mod fmu;
pub mod host;
pub mod html;
pub mod output;
pub mod paper;
pub mod plant_sim;
pub mod record;
pub mod run;
pub mod scenario;
pub mod signals;

pub use mannhil_sdk::{clock, realtime, transport};
