//! `mannhil run`: the controller and the plant as two pinned processes over
//! iceoryx2, with every step timed and every missed deadline counted and
//! attributed.
//!
//! The parent ([`orchestrate`]) spawns `mannhil controller …` and `mannhil
//! plant …`; the plant ([`run_plant`]) is the clock, the controller
//! ([`run_controller`]) collects every docs/timing.md row, because each state message
//! also reports how the plant fared with the previous control, and streams
//! every tick to the parent, which writes `recording.mcap`, `trajectory.csv`,
//! `ticks.csv` and `misses.csv` while the run runs. Both write their results
//! into the run directory, which the parent merges into `report.json`
//! ([`RunReport`]).

mod accounting;
#[cfg(test)]
mod alloc_count;
mod child_wait;
mod clock_offset;
mod controller_loop;
mod directory;
mod drain_window;
mod ends;
mod error;
mod latency;
mod latency_batch;
#[cfg(test)]
mod lockstep_equivalence;
mod mcap_out;
mod monitor;
mod offer;
mod orchestrator;
mod pauses;
mod plant_command;
mod plant_loop;
mod plant_view;
mod probe_cost;
mod receiver;
mod recorder;
mod recording;
mod recording_messages;
mod recover;
mod report;
mod resources;
mod results;
mod run_files;
mod setup;
mod signals;
mod stale;
mod stepper;
mod tick_log;
mod tick_record;
mod tick_stream;
mod timing;
mod transports;
mod warm_step;
mod writer_cost;

pub use clock_offset::{ClockOffsetSummary, OffsetWindow};
pub use controller_loop::run_controller;
pub use directory::{OUTPUTS, run_in_dir};
pub use error::{LoopError, Peer};
pub use latency::{LatencySet, LatencySummary, PerRow, Row};
pub use monitor::{
    DeadlineMonitor, DeadlineSummary, MissCause, MissEvent, PerCause, TickTimes, WINDOWS,
    WeaklyHard, WindowProfile,
};
pub use offer::PlantOffer;
pub use orchestrator::{PlantChoice, RunRequest, orchestrate};
pub use plant_command::{PLANT_LOG, spawn_plant_command};
pub use plant_loop::{BuiltinPlant, ending_of, run_plant};
pub use probe_cost::{ProbeCost, SPAN_PARTS, SpanBreakdown, SpanPart};
pub use recording::RecordingSummary;
pub use recover::{RECOVERED_NOTE, needs_recovery, recover_report};
pub use report::{Endings, PlantEnding, RunReport};
pub use resources::{ResourceSummary, RssSummary, WARM_UP as RSS_WARM_UP};
pub use results::{ControllerResult, Ending, PlantResult, ProcessInfo, Verdict};
pub use setup::{Expected, HelloMismatch, check_hello};
pub use signals::SignalRecorder;
pub use tick_log::TickTiming;
pub use timing::{Nanos, RunTiming, TimingError};
pub use transports::{DEFAULT_ZENOH_LISTEN, controller_transport, local_plant_transport};
pub use writer_cost::{RecordCost, WriterCost, measure_writer_cost};
