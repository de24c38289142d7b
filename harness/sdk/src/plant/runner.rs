//! [`PlantRunner`]: opens the plant's endpoint, offers the run, and drives a
//! [`Simulator`] through it.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use super::PlantMonitor;
use super::info::{PlantInfo, RunParams, Simulator};
use super::report::{PlantEnding, PlantReport};
use super::tick::TickLoop;
use crate::transport::{HelloAck, PlantEndpoint, RunId, Transport, WaitMode, cleanup_dead_nodes};

/// What the plant does with a tick it wakes for after its deadline passed
/// (it stalled through the whole deadline); `run.on_stall` in a config.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnStall {
    /// Count a miss, integrate with the held control, publish nothing.
    #[default]
    Skip,
    /// Run the late ticks back to back until on schedule again (each one
    /// still exchanged; its control counts as a miss).
    CatchUp,
}

/// Runs a [`Simulator`] as the plant of one run; built with setters.
#[derive(Debug, Clone)]
pub struct PlantRunner {
    pub(super) run_id: RunId,
    pub(super) wait: WaitMode,
    pub(super) spin_ns: Option<u64>,
    pub(super) on_stall: OnStall,
    pub(super) abort_after_misses: u64,
    pub(super) startup_timeout: Duration,
    pub(super) stop: Arc<AtomicBool>,
    /// `None`: the one the environment names.
    pub(super) transport: Option<Transport>,
}

impl PlantRunner {
    /// A runner for run `run_id`: poll wait, spin through the whole period,
    /// skip stalled ticks, never abort on misses, 10 s to find the controller,
    /// over the transport the environment names (iceoryx2 if none).
    pub fn new(run_id: RunId) -> PlantRunner {
        PlantRunner {
            run_id,
            wait: WaitMode::Poll,
            spin_ns: None,
            on_stall: OnStall::Skip,
            abort_after_misses: 0,
            startup_timeout: Duration::from_secs(10),
            stop: Arc::new(AtomicBool::new(false)),
            transport: None,
        }
    }

    /// The transport to the controller (default: the one the environment
    /// names, [`Transport::from_env`], else iceoryx2).
    pub fn transport(mut self, transport: Transport) -> Self {
        self.transport = Some(transport);
        self
    }

    /// How the plant waits for controls.
    pub fn wait(mut self, mode: WaitMode) -> Self {
        self.wait = mode;
        self
    }

    /// Sleep until this long before each tick, then spin (default: the period).
    pub fn spin_ns(mut self, ns: u64) -> Self {
        self.spin_ns = Some(ns);
        self
    }

    /// What to do with a stalled tick.
    pub fn on_stall(mut self, policy: OnStall) -> Self {
        self.on_stall = policy;
        self
    }

    /// End the run after this many consecutive misses (0 = never).
    pub fn abort_after_misses(mut self, misses: u64) -> Self {
        self.abort_after_misses = misses;
        self
    }

    /// How long to wait for the controller's answer to the offer.
    pub fn startup_timeout(mut self, timeout: Duration) -> Self {
        self.startup_timeout = timeout;
        self
    }

    /// Stop (and send END `interrupted`) when `flag` becomes true.
    pub fn stop_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop = flag;
        self
    }

    /// Stop on SIGINT, SIGTERM or SIGHUP ([`crate::signals`]).
    pub fn stop_on_signals(self) -> Self {
        match crate::signals::stop_flag() {
            Ok(flag) => self.stop_flag(flag),
            Err(e) => {
                eprintln!(
                    "warning: cannot catch SIGINT/SIGTERM ({e}); Ctrl-C ends the plant without END"
                );
                self
            }
        }
    }

    /// Offers the run, waits for the controller's answer, resets `sim` and
    /// runs every tick. Never panics on a peer's behaviour; every failure is
    /// the report's ending and error.
    pub fn run<S: Simulator, M: PlantMonitor>(&self, sim: &mut S, monitor: &mut M) -> PlantReport {
        let info = sim.info();
        let (endpoint, params) = match self.connect(&info) {
            Ok(connected) => connected,
            Err((ending, error)) => return PlantReport::failed(ending, error),
        };
        TickLoop::new(self, endpoint, params, &info).run(sim, monitor)
    }

    /// Opens the plant's endpoint, offers the run and waits for the
    /// controller's answer: the endpoint and the parameters it agreed to.
    fn connect(
        &self,
        info: &PlantInfo,
    ) -> Result<(PlantEndpoint, RunParams), (PlantEnding, String)> {
        let mut endpoint = self.open_endpoint()?;
        let ack = self.offer(&endpoint, info)?;
        let params = agreed_params(&ack, info)?;
        // The controller's control publisher exists before it answers: find
        // it now, so that its vanishing is noticed however fast it answers.
        await_controller_publisher(&mut endpoint);
        Ok((endpoint, params))
    }

    /// Opens (or creates) the plant's services of the run over the chosen
    /// transport, first cleaning up dead iceoryx2 nodes if it is iceoryx2.
    fn open_endpoint(&self) -> Result<PlantEndpoint, (PlantEnding, String)> {
        // iceoryx2's notices (e.g. "no config file") are not the plant's output.
        iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
        let transport = self.chosen_transport()?;
        if transport == Transport::Iceoryx2 {
            cleanup_dead_nodes()
                .map_err(|e| setup(format!("cleaning up dead iceoryx2 nodes: {e}")))?;
        }
        PlantEndpoint::builder(self.run_id)
            .wait(self.wait)
            .transport(transport.clone())
            .open_or_create()
            .map_err(|e| {
                setup(format!(
                    "opening the plant's {} services: {e}",
                    transport.name()
                ))
            })
    }

    /// The transport set on the runner, else the one the environment names,
    /// else iceoryx2.
    fn chosen_transport(&self) -> Result<Transport, (PlantEnding, String)> {
        Ok(match &self.transport {
            Some(t) => t.clone(),
            None => match Transport::from_env() {
                None => Transport::Iceoryx2,
                Some(found) => found.map_err(setup)?,
            },
        })
    }

    /// Offers the run on `endpoint` and waits for the controller's answer,
    /// which must accept it.
    fn offer(
        &self,
        endpoint: &PlantEndpoint,
        info: &PlantInfo,
    ) -> Result<HelloAck, (PlantEnding, String)> {
        let hello = info.hello(self.run_id);
        if let Err(e) = hello.check() {
            return Err(setup(format!("the plant's own offer is invalid: {e}")));
        }
        endpoint
            .send_hello(&hello)
            .map_err(|e| (PlantEnding::TransportFailed, e.to_string()))?;
        let ack = endpoint
            .wait_hello_ack(self.startup_timeout)
            .map_err(|e| (PlantEnding::TransportFailed, e.to_string()))?
            .ok_or_else(|| {
                setup(format!(
                    "no controller answered run {} within {} s",
                    self.run_id,
                    self.startup_timeout.as_secs_f64()
                ))
            })?;
        if ack.accepted == 0 {
            let reason = format!("the controller refused the plant: {}", ack.reason_str());
            return Err((PlantEnding::Refused, reason));
        }
        Ok(ack)
    }
}

/// A failure to set the run up, with its error.
fn setup(e: String) -> (PlantEnding, String) {
    (PlantEnding::SetupFailed, e)
}

/// The run's parameters from the controller's accepting `ack`, which must be
/// valid and agree with the plant's `info`.
fn agreed_params(ack: &HelloAck, info: &PlantInfo) -> Result<RunParams, (PlantEnding, String)> {
    let violation = |e: String| (PlantEnding::ProtocolViolation, e);
    ack.check().map_err(|e| violation(e.to_string()))?;
    if (ack.n as usize, ack.m as usize) != (info.n, info.m) {
        return Err(violation(format!(
            "HelloAck says n = {}, m = {} but the plant offered n = {}, m = {}",
            ack.n, ack.m, info.n, info.m
        )));
    }
    RunParams::from_ack(ack).ok_or_else(|| violation("HelloAck.clock_mode".into()))
}

/// Waits up to a second for `endpoint` to see the controller's publisher.
fn await_controller_publisher(endpoint: &mut PlantEndpoint) {
    let found_by = crate::clock::now_ns() + 1_000_000_000;
    while endpoint.peer_status() == crate::transport::PeerStatus::NotSeen
        && crate::clock::now_ns() < found_by
    {
        std::thread::sleep(Duration::from_millis(1));
    }
}
