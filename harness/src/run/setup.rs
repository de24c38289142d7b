//! What both child processes do before their loop: pin, ask for real-time
//! scheduling, clean up after dead runs, and agree on the run's parameters.

use anyhow::Context;

use super::timing::RunTiming;
use crate::config::{ClockMode, ScenarioConfig, WaitMode as ConfigWait};
use crate::realtime::{Granted, pin_to_core, request_realtime};
use crate::transport::wire::{CLOCK_LOCKSTEP, CLOCK_REALTIME, Hello, PROTOCOL_VERSION};
use crate::transport::{RunId, WaitMode, cleanup_dead_nodes};

/// A child process, pinned and (if asked) real-time.
pub struct ProcessSetup {
    /// What the OS granted.
    pub granted: Granted,
    /// The transport's wait mode for this run.
    pub wait_mode: WaitMode,
}

impl ProcessSetup {
    /// Pins the calling process to `core`, requests SCHED_FIFO and mlockall
    /// when `run.realtime_priority` is set (warning on stderr where denied),
    /// and removes the iceoryx2 leftovers of dead processes.
    pub fn enter(core: usize, config: &ScenarioConfig) -> anyhow::Result<ProcessSetup> {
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
        let wait_mode = match config.run.wait {
            ConfigWait::Poll => WaitMode::Poll,
            ConfigWait::Event => WaitMode::Event,
        };
        Ok(ProcessSetup { granted, wait_mode })
    }
}

/// What both child processes do first: resolve the run's timing, pin to
/// `core` and ask for real-time scheduling; `process` then records what the
/// OS granted.
pub fn enter_child(
    config: &ScenarioConfig,
    core: usize,
    process: &mut super::results::ProcessInfo,
) -> Result<(RunTiming, ProcessSetup), super::error::LoopError> {
    use super::error::LoopError;
    let timing = RunTiming::resolve(&config.run).map_err(LoopError::setup)?;
    let setup = ProcessSetup::enter(core, config).map_err(LoopError::Setup)?;
    *process = super::results::ProcessInfo::current(core, &setup.granted);
    Ok((timing, setup))
}

/// The wire code of the config's clock mode.
pub fn clock_code(mode: ClockMode) -> u32 {
    match mode {
        ClockMode::Lockstep => CLOCK_LOCKSTEP,
        ClockMode::Realtime => CLOCK_REALTIME,
    }
}

/// The handshake offer a plant with `n` states and `m` inputs makes for this run.
pub fn hello_for(timing: &RunTiming, run_id: RunId, n: u32, m: u32) -> Hello {
    let mut hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        n,
        m,
        clock_mode: clock_code(timing.clock),
        rate_hz: timing.rate_hz,
        run_id: run_id.0,
        ..Hello::default()
    };
    hello.set_iceoryx2_version();
    hello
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

/// Checks a plant's offer against the controller's; the error names the
/// field and both values.
pub fn check_hello(hello: &Hello, expected: &Hello) -> Result<(), HelloMismatch> {
    if let Err(e) = hello.check() {
        return Err(HelloMismatch {
            field: e.field,
            plant: e.to_string(),
            controller: "a valid offer".to_string(),
        });
    }
    let fields: [(&'static str, String, String); 7] = [
        (
            "iceoryx2_version",
            format!("{:?}", hello.iceoryx2_version_str()),
            format!("{:?}", expected.iceoryx2_version_str()),
        ),
        (
            "protocol_version",
            hello.protocol_version.to_string(),
            expected.protocol_version.to_string(),
        ),
        (
            "run_id",
            format!("{:x}", hello.run_id),
            format!("{:x}", expected.run_id),
        ),
        ("n", hello.n.to_string(), expected.n.to_string()),
        ("m", hello.m.to_string(), expected.m.to_string()),
        (
            "clock_mode",
            hello.clock_mode.to_string(),
            expected.clock_mode.to_string(),
        ),
        (
            "rate_hz",
            hello.rate_hz.to_string(),
            expected.rate_hz.to_string(),
        ),
    ];
    match fields
        .into_iter()
        .find(|(_, plant, controller)| plant != controller)
    {
        None => Ok(()),
        Some((field, plant, controller)) => Err(HelloMismatch {
            field,
            plant,
            controller,
        }),
    }
}
