//! `mannhil run`: the controller and the plant as two pinned processes over
//! iceoryx2, with every step timed and every missed deadline counted and
//! attributed.
//!
//! The parent ([`orchestrate`]) spawns `mannhil controller …` and `mannhil
//! plant …`; the plant ([`run_plant`]) is the clock, the controller
//! ([`run_controller`]) collects every docs/timing.md row, because each state message
//! also reports how the plant fared with the previous control. Both write
//! their results into the run directory, which the parent merges into
//! `report.json` ([`RunReport`]).

mod controller_loop;
mod directory;
mod latency;
mod monitor;
mod orchestrator;
mod plant_loop;
mod report;
mod results;
mod setup;
mod trajectory_buffer;

pub use controller_loop::run_controller;
pub use directory::{OUTPUTS, run_in_dir};
pub use latency::{LatencySet, LatencySummary, Row};
pub use monitor::{DeadlineMonitor, DeadlineSummary, MissCause, MissEvent, TickTimes};
pub use orchestrator::{PlantChoice, RunRequest, orchestrate};
pub use plant_loop::{PREV_MISSED, PREV_NONE, PREV_ON_TIME, run_plant};
pub use report::RunReport;
pub use results::{ControllerResult, Ending, PlantResult, ProcessInfo};
pub use setup::check_hello;
pub use trajectory_buffer::TrajectoryBuffer;
