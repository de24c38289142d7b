//! The closed loop in one process (docs/model.md §1–§3): the reference every
//! real-time run is compared against, and the loop `mannhil margin` injects
//! timing faults into through a [`ControlLink`].

use controller::AdaptiveControl;

use crate::fmu::StepFailure;
use crate::record::{Metrics, TickRow};
use crate::scenario::Scenario;
use crate::transport::wire::{MAX_STATE, StateMsg};

/// What reaches the plant each tick: the control as computed ([`OnTime`]),
/// or what a timing fault made of it (`margin::FaultLink`).
pub trait ControlLink {
    /// Writes into `applied` (holding the last applied input) what the plant
    /// applies over tick `k`'s period, given the controller's `u` and `u_ad`
    /// of tick `k`. Returns whether the controller runs the tick's updates
    /// (docs/model.md §2.8); `false`: the late job was killed after `u`.
    fn deliver(&mut self, k: u64, u: &[f64], u_ad: &[f64], applied: &mut [f64]) -> bool;
}

/// Every control on time: the plant applies `u_k` over tick `k`.
#[derive(Debug, Clone, Copy, Default)]
pub struct OnTime;

impl ControlLink for OnTime {
    #[inline]
    fn deliver(&mut self, _: u64, u: &[f64], _: &[f64], applied: &mut [f64]) -> bool {
        applied.copy_from_slice(u);
        true
    }
}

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
    on_tick: impl FnMut(&TickRow<'_>) -> Result<(), E>,
) -> (Metrics, Result<(), E>) {
    run_linked(scenario, steps, output_index, &mut OnTime, on_tick)
}

/// [`run_closed_loop`] with the plant applying what `link` delivers.
pub fn run_linked<E: From<StepFailure>>(
    scenario: &mut Scenario,
    steps: u64,
    output_index: usize,
    link: &mut impl ControlLink,
    mut on_tick: impl FnMut(&TickRow<'_>) -> Result<(), E>,
) -> (Metrics, Result<(), E>) {
    let mut metrics = scenario.metrics(output_index);
    let Scenario {
        plant,
        controller,
        view,
        ..
    } = scenario;
    let n = controller.n();
    let mut x_ref = vec![0.0; n];
    let mut applied = vec![0.0; controller.m()];
    let (mut msg, mut x) = (StateMsg::default(), [0.0; MAX_STATE]);
    let from = view.outputs_from(plant.state());
    for k in 0..steps {
        let t = plant.time();
        // The state as the controller reads it (docs/protocol.md §4).
        let sent = &plant.state()[from..];
        msg.t = t;
        msg.x[..sent.len()].copy_from_slice(sent);
        let s = view.resolve(&msg, &mut x);
        let f = plant.uncertainty_now();
        // docs/model.md §2.9: what the plant applied over the last period
        // (zero before the first tick).
        controller.hedge(&applied);
        x_ref.copy_from_slice(controller.x_ref());
        controller.observe(&x[..n], s);
        controller.memory_read();
        controller.control();
        if link.deliver(k, controller.u(), controller.u_ad(), &mut applied) {
            controller.memory_write();
            controller.nn_update();
        }
        let row = TickRow {
            t,
            x: &x[..n],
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
        if let Err(e) = plant.advance(&applied, s) {
            return (metrics.finish(), Err(e.into()));
        }
    }
    (metrics.finish(), Ok(()))
}
