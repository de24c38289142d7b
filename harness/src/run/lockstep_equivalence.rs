//! Lockstep ≡ simulate as a unit test: the plant and controller loops of
//! `mannhil run`, in two threads of this process pinned like the two
//! processes and talking over the same iceoryx2 services, compute exactly the
//! metrics the offline closed loop computes. (`tests/run_realtime.rs` checks
//! the same end to end, trajectory byte for byte, through the real binary.)

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::{Ending, run_controller, run_plant};
use crate::closed_loop::run_closed_loop;
use crate::config::{ClockMode, ScenarioConfig};
use crate::scenario::Scenario;
use crate::transport::{RunId, Transport};

#[test]
#[serial_test::file_serial(rt)]
fn the_two_loops_in_lockstep_compute_what_simulate_computes() {
    for integrate_error in [false, true] {
        let mut config = ScenarioConfig::default();
        // With it the plant sends states 1…n−1 and both loops integrate e_I.
        config.controller.options.integrate_error = integrate_error;
        lockstep_equals_simulate(config);
    }
}

/// Runs `config` in lockstep in two threads and offline; every metric equal.
fn lockstep_equals_simulate(mut config: ScenarioConfig) {
    config.run.clock = ClockMode::Lockstep;
    config.run.duration_s = 3.0;
    config.run.record = false;
    config.run.record_signals = false;
    let run_id = RunId::generate();
    let dir = tempfile::tempdir().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let (plant, controller) = std::thread::scope(|s| {
        let plant = s.spawn(|| run_plant(&config, run_id, Transport::Iceoryx2, stop.clone()));
        let controller = s.spawn(|| run_controller(&config, run_id, dir.path(), &stop, false));
        (plant.join().unwrap(), controller.join().unwrap())
    });
    assert_eq!(plant.ending, Ending::Complete, "plant: {:?}", plant.error);
    assert_eq!(
        controller.ending,
        Ending::Complete,
        "controller: {:?}",
        controller.error
    );
    assert_eq!(plant.ticks, config.steps());
    let text = std::fs::read_to_string(dir.path().join("metrics.json")).unwrap();
    let lockstep: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut scenario = Scenario::build(&config).unwrap();
    let (metrics, outcome) = run_closed_loop::<anyhow::Error>(
        &mut scenario,
        config.steps(),
        config.plant.output_index,
        |_| Ok(()),
    );
    outcome.unwrap();
    assert_eq!(
        lockstep,
        serde_json::to_value(&metrics).unwrap(),
        "every metric, to the last bit"
    );
}
