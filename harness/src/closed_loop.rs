//! The closed loop in one process (docs/model.md §1–§3): the reference every
//! real-time run is compared against.

use controller::AdaptiveControl;

use crate::fmu::StepFailure;
use crate::record::{Metrics, MetricsAccumulator, TickRow};
use crate::scenario::Scenario;

/// Runs `steps` ticks of the loop: read `x_k`, `s_k`, compute and apply `u_k`,
/// integrate one period. `on_tick` sees every row (docs/files.md values at the start
/// of the tick) before the plant moves; an error from it stops the loop and is
/// returned beside the metrics of the ticks run so far. Stops early, marked
/// diverged, when the state leaves the docs/model.md §3 bounds. A plant step
/// that fails (an FMU's `Discard`/`Error`/`Fatal`) stops the loop the same way.
pub fn run_closed_loop<E: From<StepFailure>>(
    scenario: &mut Scenario,
    steps: u64,
    output_index: usize,
    mut on_tick: impl FnMut(&TickRow<'_>) -> Result<(), E>,
) -> (Metrics, Result<(), E>) {
    let Scenario {
        plant,
        controller,
        command,
        u_ad_limit,
    } = scenario;
    let h = plant.period();
    let mut metrics = MetricsAccumulator::for_run(output_index, plant.change_times(), command, h)
        .with_u_ad_limit(*u_ad_limit);
    let mut x_ref = vec![0.0; controller.n()];
    let mut applied = vec![0.0; controller.m()];
    for _ in 0..steps {
        let t = plant.time();
        let s = command.value(t);
        let f = plant.uncertainty_now();
        // docs/model.md §2.9: what the plant applied over the last period is
        // the controller's own clamped u (zero before the first tick).
        controller.hedge(&applied);
        x_ref.copy_from_slice(controller.x_ref());
        controller.step(plant.state(), s);
        applied.copy_from_slice(controller.u());
        let row = TickRow {
            t,
            x: plant.state(),
            x_ref: &x_ref,
            s,
            u: controller.u(),
            u_ad: controller.u_ad(),
            f,
            extra: &[],
        };
        let keep_going = metrics.observe(t, row.x, &x_ref, s, row.u_ad);
        if let Err(e) = on_tick(&row) {
            return (metrics.finish(), Err(e));
        }
        if !keep_going {
            break;
        }
        if let Err(e) = plant.advance(controller.u(), s) {
            return (metrics.finish(), Err(e.into()));
        }
    }
    (metrics.finish(), Ok(()))
}
