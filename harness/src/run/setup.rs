//! What both child processes do before their loop: pin, ask for real-time
//! scheduling, clean up after dead runs, and agree on the run's parameters.

use anyhow::Context;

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

/// The period in whole nanoseconds.
pub fn period_ns(config: &ScenarioConfig) -> u64 {
    (1.0e9 / config.run.rate_hz).round() as u64
}

/// The wire code of the config's clock mode.
pub fn clock_code(mode: ClockMode) -> u32 {
    match mode {
        ClockMode::Lockstep => CLOCK_LOCKSTEP,
        ClockMode::Realtime => CLOCK_REALTIME,
    }
}

/// The handshake offer a plant with `n` states and `m` inputs makes for this run.
pub fn hello_for(config: &ScenarioConfig, run_id: RunId, n: u32, m: u32) -> Hello {
    let mut hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        n,
        m,
        clock_mode: clock_code(config.run.clock),
        rate_hz: config.run.rate_hz,
        run_id: run_id.0,
        ..Hello::default()
    };
    hello.set_iceoryx2_version();
    hello
}

/// Checks a plant's offer on its own ([`Hello::check`]) and against the
/// controller's config; the error names the field and both values.
pub fn check_hello(hello: &Hello, expected: &Hello) -> Result<(), String> {
    if hello.iceoryx2_version_str() != expected.iceoryx2_version_str() {
        return Err(format!(
            "iceoryx2 version mismatch: plant uses {:?}, controller uses {:?}",
            hello.iceoryx2_version_str(),
            expected.iceoryx2_version_str()
        ));
    }
    hello.check().map_err(|e| e.to_string())?;
    let fields: [(&str, String, String); 6] = [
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
        (
            "n (state dimension)",
            hello.n.to_string(),
            expected.n.to_string(),
        ),
        (
            "m (input dimension)",
            hello.m.to_string(),
            expected.m.to_string(),
        ),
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
    for (field, plant, controller) in fields {
        if plant != controller {
            return Err(format!(
                "{field} mismatch: plant says {plant}, controller expects {controller}"
            ));
        }
    }
    Ok(())
}
