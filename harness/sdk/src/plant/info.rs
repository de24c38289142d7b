//! What a simulator says about itself, what the controller answers, and the
//! values exchanged each tick.

use crate::transport::RunId;
use crate::transport::wire::{
    CLOCK_ANY, CLOCK_LOCKSTEP, CLOCK_REALTIME, HELLO_HAS_LIMITS, HELLO_HAS_TRIM, Hello, HelloAck,
    MAX_EXTRA, MAX_INPUT, MAX_STATE, PROTOCOL_VERSION,
};

/// A simulator's error: any error, boxed.
pub type SimError = Box<dyn std::error::Error + Send + Sync>;

/// The two clock modes of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// No wall clock: each tick waits for its control.
    Lockstep,
    /// Ticks on absolute `CLOCK_MONOTONIC` times; a late control is a miss.
    Realtime,
}

impl Clock {
    /// The wire code.
    pub fn code(self) -> u32 {
        match self {
            Clock::Lockstep => CLOCK_LOCKSTEP,
            Clock::Realtime => CLOCK_REALTIME,
        }
    }

    /// The clock of wire code `code` (`CLOCK_ANY` is not a clock).
    pub fn from_code(code: u32) -> Option<Clock> {
        match code {
            CLOCK_LOCKSTEP => Some(Clock::Lockstep),
            CLOCK_REALTIME => Some(Clock::Realtime),
            _ => None,
        }
    }
}

/// What a plant is: its dimensions, limits, operating point, extra signals
/// and what it needs of the run. Built with [`PlantInfo::new`] and setters.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantInfo {
    /// Outputs sent per state (`StateMsg::x`).
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// A clock the plant insists on (`None`: either).
    pub clock: Option<Clock>,
    /// A rate the plant insists on, Hz (`None`: any).
    pub rate_hz: Option<f64>,
    /// Input limits `(u_min, u_max)` as deviations from trim.
    pub limits: Option<(Vec<f64>, Vec<f64>)>,
    /// The operating-point input added to every `u`.
    pub u_trim: Option<Vec<f64>>,
    /// What the plant is, compared with the config's `plant.id`.
    pub id: String,
    /// Names of the extra signals.
    pub extra_names: Vec<String>,
}

impl PlantInfo {
    /// A plant of `n` outputs and `m` inputs that takes any clock and rate.
    pub fn new(n: usize, m: usize) -> PlantInfo {
        PlantInfo {
            n,
            m,
            clock: None,
            rate_hz: None,
            limits: None,
            u_trim: None,
            id: String::new(),
            extra_names: Vec::new(),
        }
    }

    /// Sets the plant id.
    pub fn id(mut self, id: impl Into<String>) -> Self {
        self.id = id.into();
        self
    }

    /// Declares input limits (deviations from trim), one pair per input.
    pub fn limits(mut self, u_min: &[f64], u_max: &[f64]) -> Self {
        self.limits = Some((u_min.to_vec(), u_max.to_vec()));
        self
    }

    /// Names the extra signals sent in `Outputs::extra`.
    pub fn extras(mut self, names: &[&str]) -> Self {
        self.extra_names = names.iter().map(|s| s.to_string()).collect();
        self
    }

    /// The handshake offer of this plant for run `run_id`.
    pub fn hello(&self, run_id: RunId) -> Hello {
        let mut hello = Hello {
            protocol_version: PROTOCOL_VERSION,
            n: self.n as u32,
            m: self.m as u32,
            clock_mode: self.clock.map_or(CLOCK_ANY, Clock::code),
            rate_hz: self.rate_hz.unwrap_or(0.0),
            run_id: run_id.0,
            ..Hello::default()
        };
        hello.set_iceoryx2_version();
        hello.set_plant_id(&self.id);
        hello.set_extra_names(self.extra_names.iter().take(MAX_EXTRA).map(String::as_str));
        let m = self.m.min(MAX_INPUT);
        if let Some((lo, hi)) = &self.limits {
            hello.flags |= HELLO_HAS_LIMITS;
            hello.u_min[..m].copy_from_slice(&lo[..m]);
            hello.u_max[..m].copy_from_slice(&hi[..m]);
        }
        if let Some(trim) = &self.u_trim {
            hello.flags |= HELLO_HAS_TRIM;
            hello.u_trim[..m].copy_from_slice(&trim[..m]);
        }
        hello
    }
}

/// The run as the controller's [`HelloAck`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    /// Lockstep or realtime.
    pub clock: Clock,
    /// Ticks per second.
    pub rate_hz: f64,
    /// The period, ns.
    pub period_ns: u64,
    /// How long after its tick a control is on time, ns.
    pub deadline_ns: u64,
    /// Ticks in the run.
    pub steps: u64,
    /// Silence after which the controller counts as gone, ns.
    pub peer_timeout_ns: u64,
}

impl RunParams {
    /// The parameters of an accepted (and checked) ack.
    pub fn from_ack(ack: &HelloAck) -> Option<RunParams> {
        Some(RunParams {
            clock: Clock::from_code(ack.clock_mode)?,
            rate_hz: ack.rate_hz,
            period_ns: ack.period_ns,
            deadline_ns: ack.deadline_ns,
            steps: ack.steps,
            peer_timeout_ns: ack.peer_timeout_ns,
        })
    }

    /// The control period `h = 1 / rate_hz`, s.
    pub fn h(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Whether ticks follow the wall clock.
    pub fn realtime(&self) -> bool {
        self.clock == Clock::Realtime
    }
}

/// What one `advance` gets: the held input and command, the period and the tick.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// The control input, a deviation from trim (within the declared limits).
    pub u: &'a [f64],
    /// The controller's command `s(t_k)`, for models that take it.
    pub s: f64,
    /// The period to advance, s.
    pub h: f64,
    /// The tick being advanced from.
    pub tick: u64,
}

/// What a simulator reports after `reset` and each `advance`. The runner
/// presets `t` (k·h), `u_applied` (the input, clipped to the limits) and
/// zeroes; a simulator writes `x` and whatever else it knows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// Simulation time, s.
    pub t: f64,
    /// The outputs; the first `n` are sent.
    pub x: [f64; MAX_STATE],
    /// The true matched uncertainty if known (logging only).
    pub f: [f64; MAX_INPUT],
    /// The input actually applied over the last period.
    pub u_applied: [f64; MAX_INPUT],
    /// The extra signals' values.
    pub extra: [f64; MAX_EXTRA],
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs {
            t: 0.0,
            x: [0.0; MAX_STATE],
            f: [0.0; MAX_INPUT],
            u_applied: [0.0; MAX_INPUT],
            extra: [0.0; MAX_EXTRA],
        }
    }
}

/// A plant model the SDK can run: say what it is, reset it, advance it.
pub trait Simulator {
    /// What the plant is (asked once, before the handshake).
    fn info(&self) -> PlantInfo;

    /// Puts the plant in its initial state for `run` and writes the outputs
    /// of tick 0 into `out`.
    fn reset(&mut self, run: &RunParams, out: &mut Outputs) -> Result<(), SimError>;

    /// Advances one period with `step.u` (and `step.s`) held, and writes the
    /// outputs of the next tick into `out`.
    fn advance(&mut self, step: &Step<'_>, out: &mut Outputs) -> Result<(), SimError>;
}
