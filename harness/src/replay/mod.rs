//! `mannhil replay`: a recorded real-time run re-run in one process, fed
//! exactly what each side got at each tick, so that its trajectory equals
//! the run's byte for byte; then the same run with every control on time and
//! with its misses made longer, to say what the run's timing cost the
//! control (docs/replay.md).

mod cost;
mod replay_loop;
mod run_dir;
mod summary;
mod timeline;

pub use cost::{CostAccumulator, WindowCost};
pub use replay_loop::{Replayed, replay};
pub use run_dir::{RecordedRun, Unreplayable};
pub use summary::{
    ReplayReport, TimelineCost, WindowDelta, cost_table, first_difference, first_difference_in,
};
pub use timeline::{TickFate, Timeline, TimelineError};

use crate::record::TickRow;
use crate::scenario::Scenario;

/// Which timeline a replay follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Counterfactual {
    /// The run's own timing.
    AsRun,
    /// Every control on time, every state stepped.
    Ideal,
    /// The run's timing with every run of held ticks made this many times
    /// as long.
    Stretched(u32),
}

impl Counterfactual {
    /// Its name in tables and JSON.
    pub fn label(self) -> String {
        match self {
            Counterfactual::AsRun => "as run".into(),
            Counterfactual::Ideal => "ideal".into(),
            Counterfactual::Stretched(k) => format!("misses ×{k}"),
        }
    }

    /// Its timeline, given the run's.
    pub fn timeline(self, recorded: &Timeline) -> Timeline {
        match self {
            Counterfactual::AsRun => recorded.clone(),
            Counterfactual::Ideal => Timeline::ideal(recorded.ticks()),
            Counterfactual::Stretched(k) => recorded.stretched(k),
        }
    }
}

/// Replays `run` along `which`, from a scenario built afresh from its
/// config; `on_row` as in [`replay`].
pub fn replay_run(
    run: &RecordedRun,
    which: Counterfactual,
    on_row: impl FnMut(&TickRow<'_>) -> anyhow::Result<()>,
) -> anyhow::Result<Replayed> {
    let mut scenario = Scenario::build(&run.config)?;
    let timeline = which.timeline(&run.timeline);
    replay(
        &mut scenario,
        run.config.plant.output_index,
        &timeline,
        on_row,
    )
}
