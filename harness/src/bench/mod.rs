//! `mannhil bench`: the harness measured against its own floor.
//!
//! The sweep ([`run_sweep`]) runs every point of a rates × sizes × wait
//! modes × controllers matrix ([`matrix`]) as a real `mannhil run`, each in
//! its own directory. Right before each run it measures the transport's
//! floor (`floor::rows`): a bare iceoryx2 ping-pong of one state message
//! between the same cores, UDP loopback for contrast, and the runs' own path
//! paced at their rate. It measures the run's path again right after, so each
//! row's overhead ratio divides by a floor of the same moment: the quietest
//! of its short repeats ([`FLOOR_REPEATS`]).
//!
//! The scaling bench ([`run_scaling`]) times the controller step in process
//! over `N` and `n_s` and fits its growth ([`fit_scaling`]). Either can be
//! saved as a [`Baseline`] and compared with one later ([`compare`]).

mod baseline;
mod csv_out;
mod fit;
pub(crate) mod floor;
mod hlog;
mod isolated;
mod matrix;
mod plant_peer;
mod plot;
mod scaling;
mod sweep;
mod sweep_row;
mod table;

pub use baseline::{Baseline, compare, format_comparison};
pub use csv_out::write_csv;
pub use floor::choice::{FLOOR_REPEAT_S, FLOOR_REPEATS, FLOOR_STALL_FACTOR, RATIO_HIGH, RATIO_LOW};
pub use floor::rows::state_payload_bytes;
pub use hlog::read_tagged;
pub use isolated::{IsolatedStep, isolated_step};
pub use matrix::{Axes, Size, matrix, parse_clock, parse_kind, parse_rate, parse_size, parse_wait};
pub use plot::{plot_percentiles, plot_scaling};
pub use scaling::{ScalingGrid, fit_scaling, run_scaling};
pub use sweep::{
    BenchPlant, FLOOR_MAX_AGE_S, FloorGroup, SweepError, SweepPlan, plan_runs, run_sweep,
};
pub use table::format_table;
