//! `mannhil run`: the controller and the plant as two pinned processes over
//! iceoryx2, with every step timed and every missed deadline counted and
//! attributed. One folder per process, and the recording between them:
//!
//! - `parent/`: `mannhil run` itself ([`orchestrate`]). It spawns the two
//!   children, watches them, and merges their results into `report.json`
//!   ([`RunReport`]).
//! - `controller/`: the controller process ([`run_controller`]). It steps
//!   the controller on each state, publishes the control, then times and
//!   attributes the tick.
//! - `plant/`: the built-in plant process ([`run_plant`]), the run's clock.
//! - `recording/`: the tick stream from the controller to the parent, and
//!   the files the parent writes from it while the run runs.
//!
//! The files at this level are what the processes share: the run's timing,
//! transports, set-up, latency rows, errors and result files.

mod controller;
mod parent;
mod plant;
mod recording;

#[cfg(test)]
mod alloc_count;
mod error;
mod latency;
#[cfg(test)]
mod lockstep_equivalence;
mod offer;
mod results;
mod setup;
mod timing;
mod transports;

pub use controller::clock_offset::{ClockOffsetSummary, OffsetWindow};
pub use controller::law_signals::SignalRecorder;
pub use controller::monitor::{
    DeadlineMonitor, DeadlineSummary, MissCause, MissEvent, PerCause, TickTimes, WINDOWS,
    WeaklyHard, WindowProfile,
};
pub use controller::plant_view::PlantView;
pub use controller::probe_cost::{ProbeCost, SPAN_PARTS, SpanBreakdown, SpanPart};
pub use controller::process::run_controller;
pub use error::{LoopError, Peer};
pub use latency::{LatencySet, LatencySummary, PerRow, Row};
pub use offer::PlantOffer;
pub use parent::directory::{OUTPUTS, run_in_dir};
pub use parent::orchestrator::{PlantChoice, RunRequest, orchestrate};
pub use parent::plant_command::{PLANT_LOG, spawn_plant_command};
pub use parent::recover::{RECOVERED_NOTE, needs_recovery, recover_report};
pub use parent::report::{Endings, PlantSideEnding, RunReport};
pub use parent::resources::{ResourceSummary, RssSummary, WARM_UP as RSS_WARM_UP};
pub use plant::process::{BuiltinPlant, ending_of, run_plant};
pub use recording::rows::TickTiming;
pub use recording::sink::RecordingSummary;
pub use recording::writer_cost::{RecordCost, WriterCost, measure_writer_cost};
pub use results::{ControllerResult, Ending, PlantResult, ProcessInfo, Verdict};
pub use setup::{Expected, HelloMismatch, check_hello};
pub use timing::{Nanos, RunTiming, TimingError};
pub use transports::{DEFAULT_ZENOH_LISTEN, controller_transport, local_plant_transport};
