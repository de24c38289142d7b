//! What a run leaves behind: the trajectory CSV and the SPEC §3 metrics.

mod metrics;
mod trajectory;

pub use metrics::{Metrics, MetricsAccumulator};
pub use trajectory::{TickRow, TrajectoryWriter};
