//! What a run leaves behind: the trajectory CSV and the docs/model.md §3 metrics.

mod metrics;
mod trajectory;

pub use metrics::{Metrics, MetricsAccumulator};
pub use trajectory::{TickRow, TrajectoryWriter};
