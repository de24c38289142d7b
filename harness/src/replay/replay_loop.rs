//! The closed loop of a real-time run, re-run in one process along its
//! [`Timeline`]: the controller steps the ticks it stepped, with the states
//! and applied inputs it got then, and the plant applies what it applied
//! then (docs/replay.md). The calls are those of the two real-time loops, in
//! their order, so the trajectory comes out bit for bit.

use controller::AdaptiveControl;

use super::cost::{CostAccumulator, WindowCost};
use super::timeline::{TickFate, Timeline};
use crate::fmu::StepFailure;
use crate::record::{Metrics, TickRow};
use crate::scenario::Scenario;
use crate::transport::wire::{MAX_INPUT, MAX_STATE, StateMsg};

/// What one replay produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Replayed {
    /// The cost of each change window, over every tick the plant ran.
    pub costs: Vec<WindowCost>,
    /// The docs/model.md §3 metrics over the ticks the controller stepped,
    /// as the real-time controller computes them.
    pub metrics: Metrics,
    /// Ticks the plant ran (fewer than the timeline's after a divergence).
    pub ticks: u64,
}

/// The plant's side of the replay: the input it holds and the command it
/// came with (the SDK's `held_u`, `held_s`).
struct HeldControl {
    u: [f64; MAX_INPUT],
    s: f64,
}

/// Replays `timeline` on `scenario` (fresh from its config), reading each
/// state through `view` as the controller did. `on_row` gets the row of
/// every stepped tick (the real-time `trajectory.csv`'s rows); an error from
/// it stops the replay.
pub fn replay<E: From<StepFailure>>(
    scenario: &mut Scenario,
    output_index: usize,
    timeline: &Timeline,
    mut on_row: impl FnMut(&TickRow<'_>) -> Result<(), E>,
) -> Result<Replayed, E> {
    let mut metrics = scenario.metrics(output_index);
    let Scenario {
        plant,
        controller,
        command,
        view,
        ..
    } = scenario;
    let (n, m, h) = (controller.n(), controller.m(), plant.period());
    let (changes, commanded) = match plant.change_times() {
        [] => (command.change_times(2), true),
        c => (c.to_vec(), false),
    };
    let mut costs = CostAccumulator::new(&changes, timeline.ticks() as f64 * h, h, commanded);
    // The plant sends its outputs; the view may prepend the controller's e_I.
    let from = view.outputs_from(plant.state());
    let y_index = output_index - (n - view.plant_outputs()) + from;
    let mut held = HeldControl {
        u: [0.0; MAX_INPUT],
        s: 0.0,
    };
    let (mut msg, mut x, mut x_ref) = (StateMsg::default(), [0.0; MAX_STATE], [0.0; MAX_STATE]);
    let mut ticks = 0;
    for k in 0..timeline.ticks() {
        let t = plant.time();
        costs.observe(t, plant.state()[y_index], command.value(t));
        ticks = k + 1;
        let fate = timeline.fate(k);
        if fate != TickFate::Unseen {
            msg.t = t;
            let sent = &plant.state()[from..];
            msg.x[..sent.len()].copy_from_slice(sent);
            let s = view.resolve(&msg, &mut x);
            let f = plant.uncertainty_now();
            // The real-time step (run/controller/stepper.rs), in its order.
            controller.hedge(&held.u[..m]);
            x_ref[..n].copy_from_slice(controller.x_ref());
            controller.observe(&x[..n], s);
            controller.memory_read();
            controller.control();
            if fate == TickFate::Taken {
                held.u[..m].copy_from_slice(controller.u());
                held.s = s;
            }
            controller.memory_write();
            controller.nn_update();
            let row = TickRow {
                t,
                x: &x[..n],
                x_ref: &x_ref[..n],
                s,
                u: controller.u(),
                u_ad: controller.u_ad(),
                f,
                extra: &[],
            };
            let keep_going = metrics.observe(t, row.x, row.x_ref, s, row.u_ad);
            on_row(&row)?;
            if !keep_going {
                break;
            }
        }
        plant.advance(&held.u[..m], held.s)?;
    }
    Ok(Replayed {
        costs: costs.finish(),
        metrics: metrics.finish(),
        ticks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::run_closed_loop;
    use crate::config::ScenarioConfig;
    use crate::record::TrajectoryWriter;

    fn config(overrides: &[&str]) -> ScenarioConfig {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/ex1_mann_n4.toml");
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        ScenarioConfig::load(&path, &overrides).expect("the example config loads")
    }

    /// The rows of a replay of `timeline`, as `trajectory.csv` holds them.
    fn replayed_rows(config: &ScenarioConfig, timeline: &Timeline) -> (Vec<u8>, Replayed) {
        let mut scenario = Scenario::build(config).expect("builds");
        let mut out = TrajectoryWriter::new(Vec::new(), 3, 1).expect("header");
        let replayed = replay(&mut scenario, 1, timeline, |row| -> anyhow::Result<()> {
            Ok(out.write(row)?)
        })
        .expect("replays");
        (out.into_inner().expect("flushed"), replayed)
    }

    #[test]
    fn every_control_on_time_is_the_offline_loop_byte_for_byte() {
        let config = config(&["run.duration_s=6"]);
        let mut scenario = Scenario::build(&config).expect("builds");
        let mut offline = TrajectoryWriter::new(Vec::new(), 3, 1).expect("header");
        let (metrics, ok) = run_closed_loop(
            &mut scenario,
            config.steps(),
            1,
            |row| -> anyhow::Result<()> { Ok(offline.write(row)?) },
        );
        ok.expect("runs");
        let (rows, replayed) = replayed_rows(&config, &Timeline::ideal(config.steps()));
        assert!(
            offline.into_inner().expect("flushed") == rows,
            "the ideal replay is the offline loop"
        );
        assert_eq!(replayed.metrics, metrics);
        assert_eq!(replayed.ticks, config.steps());
    }

    #[test]
    fn held_ticks_change_the_trajectory_and_unseen_ones_leave_no_row() {
        let config = config(&["run.duration_s=6"]);
        let steps = config.steps();
        let (ideal, _) = replayed_rows(&config, &Timeline::ideal(steps));
        let hold = mannhil_sdk::plant::Hold {
            first: 5_500,
            ticks: 40,
        };
        let stepped: Vec<u64> = (0..steps).filter(|k| !(5_520..5_540).contains(k)).collect();
        let timeline = Timeline::recorded(steps, &stepped, &[hold]).expect("consistent");
        let (held, replayed) = replayed_rows(&config, &timeline);
        let lines = |b: &[u8]| {
            String::from_utf8(b.to_vec())
                .expect("utf-8")
                .lines()
                .count()
        };
        assert_eq!(
            lines(&held),
            lines(&ideal) - 20,
            "no row for the 20 unseen ticks"
        );
        assert!(
            held[..held.len() / 2] == ideal[..held.len() / 2],
            "the same before the hold"
        );
        assert!(held != ideal);
        assert_eq!(replayed.ticks, steps);
    }
}
