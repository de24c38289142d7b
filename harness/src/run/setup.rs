//! What both child processes do before their loop: pin, ask for real-time
//! scheduling, clean up after dead runs, and agree on the run's parameters.

use anyhow::Context;

use super::timing::RunTiming;
use crate::config::{ClockMode, ScenarioConfig};
use crate::realtime::{Granted, pin_to_core, request_realtime};
use crate::transport::wire::{
    CLOCK_ANY, CLOCK_LOCKSTEP, CLOCK_REALTIME, Hello, HelloAck, ICEORYX2_VERSION, PROTOCOL_VERSION,
};
use crate::transport::{RunId, cleanup_dead_nodes};

/// Pins the calling process to `core`, requests SCHED_FIFO and mlockall
/// when `run.realtime_priority` is set (warning on stderr where denied),
/// and removes the iceoryx2 leftovers of dead processes; what the OS granted.
fn enter_process(core: usize, config: &ScenarioConfig) -> anyhow::Result<Granted> {
    pin_to_core(core).with_context(|| format!("pinning to core {core}"))?;
    let granted = if config.run.realtime_priority {
        let granted = request_realtime(config.run.fifo_priority);
        for warning in &granted.warnings {
            eprintln!("warning: {warning}; going on without it");
        }
        granted
    } else {
        Granted::default()
    };
    cleanup_dead_nodes().context("cleaning up dead iceoryx2 nodes")?;
    Ok(granted)
}

/// What both child processes do first: resolve the run's timing, pin to
/// `core` and ask for real-time scheduling; `process` then records what the
/// OS granted.
pub fn enter_child(
    config: &ScenarioConfig,
    core: usize,
    process: &mut super::results::ProcessInfo,
) -> Result<RunTiming, super::error::LoopError> {
    use super::error::LoopError;
    let timing = RunTiming::resolve(&config.run).map_err(LoopError::setup)?;
    let granted = enter_process(core, config).map_err(LoopError::Setup)?;
    *process = super::results::ProcessInfo::current(core, &granted);
    Ok(timing)
}

/// The wire code of the config's clock mode.
pub fn clock_code(mode: ClockMode) -> u32 {
    match mode {
        ClockMode::Lockstep => CLOCK_LOCKSTEP,
        ClockMode::Realtime => CLOCK_REALTIME,
    }
}

/// What the controller expects of a plant's offer.
#[derive(Debug, Clone, PartialEq)]
pub struct Expected {
    /// The run.
    pub run_id: RunId,
    /// Outputs per state.
    pub n: u32,
    /// Inputs.
    pub m: u32,
    /// The run's timing (clock and rate).
    pub timing: RunTiming,
    /// The config's `plant.id`, when set.
    pub plant_id: Option<String>,
}

impl Expected {
    /// The acceptance carrying the run's parameters.
    pub fn accept(&self) -> HelloAck {
        let t = &self.timing;
        HelloAck {
            accepted: 1,
            clock_mode: clock_code(t.clock),
            rate_hz: t.rate_hz,
            period_ns: t.period.0,
            deadline_ns: t.deadline.0,
            steps: t.steps,
            peer_timeout_ns: t.peer_timeout.0,
            n: self.n,
            m: self.m,
            ..HelloAck::default()
        }
    }
}

/// A plant's offer that does not match the controller's run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field} mismatch: plant says {plant}, controller expects {controller}")]
pub struct HelloMismatch {
    /// The `Hello` field.
    pub field: &'static str,
    /// The plant's value.
    pub plant: String,
    /// The controller's value.
    pub controller: String,
}

/// Checks a plant's offer against the run; the error names the field and
/// both values. A plant may leave the clock (`CLOCK_ANY`) and the rate (0)
/// to the controller.
pub fn check_hello(hello: &Hello, expected: &Expected) -> Result<(), HelloMismatch> {
    check_versions(hello)?;
    match field_checks(hello, expected)
        .into_iter()
        .find(|(_, ok, _, _)| !ok)
    {
        None => Ok(()),
        Some((field, _, plant, controller)) => Err(mismatch(field, plant, controller)),
    }
}

/// The mismatch of `field`, with the plant's and the controller's values.
fn mismatch(field: &'static str, plant: String, controller: String) -> HelloMismatch {
    HelloMismatch {
        field,
        plant,
        controller,
    }
}

/// Checks that the plant speaks the controller's iceoryx2 and protocol
/// versions and that its offer is valid in itself.
fn check_versions(hello: &Hello) -> Result<(), HelloMismatch> {
    if hello.iceoryx2_version_str() != ICEORYX2_VERSION {
        let plant = format!("{:?}", hello.iceoryx2_version_str());
        return Err(mismatch(
            "iceoryx2_version",
            plant,
            format!("{ICEORYX2_VERSION:?}"),
        ));
    }
    if hello.protocol_version != PROTOCOL_VERSION {
        let (plant, ours) = (
            hello.protocol_version.to_string(),
            PROTOCOL_VERSION.to_string(),
        );
        return Err(mismatch("protocol_version", plant, ours));
    }
    if let Err(e) = hello.check() {
        return Err(mismatch(
            e.field,
            e.to_string(),
            "a valid offer".to_string(),
        ));
    }
    Ok(())
}

/// One check of an offer's field: its name, whether it matches, and the
/// plant's and the controller's values.
type FieldCheck = (&'static str, bool, String, String);

/// The checks of the offer's fields against the run's, in the order they
/// are reported.
fn field_checks(hello: &Hello, expected: &Expected) -> [FieldCheck; 6] {
    let t = &expected.timing;
    let clock = clock_code(t.clock);
    let rate_ok = hello.rate_hz == 0.0 || hello.rate_hz == t.rate_hz;
    [
        (
            "run_id",
            hello.run_id == expected.run_id.0,
            format!("{:x}", hello.run_id),
            format!("{:x}", expected.run_id.0),
        ),
        (
            "n",
            hello.n == expected.n,
            hello.n.to_string(),
            expected.n.to_string(),
        ),
        (
            "m",
            hello.m == expected.m,
            hello.m.to_string(),
            expected.m.to_string(),
        ),
        (
            "clock_mode",
            hello.clock_mode == CLOCK_ANY || hello.clock_mode == clock,
            hello.clock_mode.to_string(),
            clock.to_string(),
        ),
        (
            "rate_hz",
            rate_ok,
            hello.rate_hz.to_string(),
            t.rate_hz.to_string(),
        ),
        (
            "plant_id",
            expected
                .plant_id
                .as_deref()
                .is_none_or(|id| id == hello.plant_id_str()),
            format!("{:?}", hello.plant_id_str()),
            format!("{:?}", expected.plant_id.as_deref().unwrap_or("")),
        ),
    ]
}
