//! The built-in plant process: the clock of a real-time run.
//!
//! Each tick it wakes (realtime: on the absolute tick, sleep then spin;
//! lockstep: at once), publishes `x_k`, waits for `u_k` until the deadline,
//! holds the last control on a miss and discards late ones, then integrates
//! one period. It never stalls for the controller in realtime mode.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use plant::Command;

use super::latency::{LatencySet, LatencySummary, Row};
use super::results::{Ending, PlantResult, ProcessInfo};
use super::setup::{ProcessSetup, hello_for, period_ns};
use crate::clock::{now_ns, sleep_until_then_spin};
use crate::config::{ClockMode, ScenarioConfig, StallPolicy};
use crate::fmu::StepFailure;
use crate::plant_sim::PlantSim;
use crate::scenario::Scenario;
use crate::transport::wire::{FLAG_END, MAX_INPUT, MAX_STATE};
use crate::transport::{PlantEndpoint, RunId, SeqTracker, StepHeader};

/// The outcome of the previous tick, as the next state message reports it.
pub const PREV_NONE: u32 = 0;
/// The previous tick's control arrived in time.
pub const PREV_ON_TIME: u32 = 1;
/// The previous tick missed its deadline (the control was held).
pub const PREV_MISSED: u32 = 2;

/// Polls between two peer-liveness checks while waiting in lockstep.
const POLLS_PER_PEER_CHECK: u32 = 4096;

struct Counters {
    misses: u64,
    late_discarded: u64,
    skipped: u64,
    streak: u64,
    max_gap_ns: u64,
    prev_status: u32,
    prev_receive_ns: u64,
    tick_gap_ns: u64,
}

/// Runs the plant side of run `run_id` until the last tick, Ctrl-C (`stop`),
/// an abort, or the controller's end; returns what `plant.json` holds.
pub fn run_plant(
    config: &ScenarioConfig,
    run_id: RunId,
    stop: &AtomicBool,
) -> anyhow::Result<PlantResult> {
    let setup = ProcessSetup::enter(config.run.plant_core, config)?;
    let scenario = Scenario::build(config)?;
    let endpoint = PlantEndpoint::builder(run_id)
        .wait(setup.wait_mode)
        .open_or_create()
        .context("opening the plant's iceoryx2 services")?;
    let model = scenario.plant.model();
    endpoint.send_hello(&hello_for(
        config,
        run_id,
        model.n() as u32,
        model.m() as u32,
    ))?;
    let timeout = Duration::from_secs_f64(config.run.startup_timeout_s);
    let ack = endpoint.wait_hello_ack(timeout)?.with_context(|| {
        format!("no controller answered within {timeout:?} (run.startup_timeout_s)")
    })?;
    if ack.accepted == 0 {
        bail!("the controller refused the run: {}", ack.reason_str());
    }
    let mut process = ProcessInfo::current(config.run.plant_core, &setup.granted);
    let mut result = PlantLoop::new(config, scenario, endpoint).run(stop);
    process.cpu_at_end = crate::realtime::current_cpu();
    if let Ok(r) = &mut result {
        r.process = process;
    }
    result
}

struct PlantLoop<'a> {
    config: &'a ScenarioConfig,
    plant: PlantSim,
    command: Command,
    latency: LatencySet,
    endpoint: PlantEndpoint,
    seq: SeqTracker,
    held_u: [f64; MAX_INPUT],
    c: Counters,
}

impl<'a> PlantLoop<'a> {
    fn new(
        config: &'a ScenarioConfig,
        scenario: Scenario,
        endpoint: PlantEndpoint,
    ) -> PlantLoop<'a> {
        PlantLoop {
            config,
            plant: scenario.plant,
            command: scenario.command,
            latency: LatencySet::new(),
            endpoint,
            seq: SeqTracker::new(),
            held_u: [0.0; MAX_INPUT],
            c: Counters {
                misses: 0,
                late_discarded: 0,
                skipped: 0,
                streak: 0,
                max_gap_ns: 0,
                prev_status: PREV_NONE,
                prev_receive_ns: 0,
                tick_gap_ns: 0,
            },
        }
    }

    fn run(mut self, stop: &AtomicBool) -> anyhow::Result<PlantResult> {
        let run = &self.config.run;
        let realtime = run.clock == ClockMode::Realtime;
        let period = period_ns(self.config);
        let deadline_ns = (run.deadline_periods * period as f64) as u64;
        let spin_ns = self.config.spin_ns();
        let steps = self.config.steps();
        let start_ns = now_ns() + 2 * period.max(1_000_000);
        let mut ending = Ending::Complete;
        let mut error = None;
        let mut tick = 0;
        while tick < steps {
            if stop.load(Ordering::Relaxed) {
                ending = Ending::Interrupted;
                break;
            }
            let tick_ns = if realtime {
                start_ns + tick * period
            } else {
                0
            };
            let wake_ns = if realtime {
                sleep_until_then_spin(tick_ns, spin_ns)
            } else {
                now_ns()
            };
            let tick_ns = if realtime { tick_ns } else { wake_ns };
            let passed = realtime && wake_ns >= tick_ns + deadline_ns;
            if passed && run.on_stall == StallPolicy::Skip {
                self.c.skipped += 1;
                self.miss();
                if let Err(e) = self.advance() {
                    (ending, error) = (Ending::PlantFailed, Some(e.to_string()));
                    break;
                }
                tick += 1;
                continue;
            }
            let wait_until = match (realtime, passed) {
                (false, _) => u64::MAX,
                (true, false) => tick_ns + deadline_ns,
                (true, true) => wake_ns + deadline_ns,
            };
            let deadline = if realtime {
                tick_ns + deadline_ns
            } else {
                u64::MAX
            };
            match self.exchange(tick, tick_ns, wake_ns, wait_until, deadline) {
                Ok(Exchange::Continue) => {}
                Ok(Exchange::ControllerEnded) => {
                    ending = Ending::Diverged;
                    break;
                }
                Err(e) => {
                    ending = Ending::PeerLost;
                    error = Some(format!("{e:#}"));
                    break;
                }
            }
            if let Err(e) = self.advance() {
                (ending, error) = (Ending::PlantFailed, Some(e.to_string()));
                break;
            }
            tick += 1;
            if run.abort_after_misses > 0 && self.c.streak >= run.abort_after_misses {
                ending = Ending::Aborted;
                error = Some(format!(
                    "aborted after {} consecutive misses (run.abort_after_misses)",
                    self.c.streak
                ));
                break;
            }
        }
        if ending != Ending::PeerLost {
            self.publish(tick, now_ns(), now_ns(), FLAG_END)?;
        }
        Ok(PlantResult {
            process: ProcessInfo::current(self.config.run.plant_core, &Default::default()),
            ending,
            ticks: tick,
            misses: self.c.misses,
            late_discarded: self.c.late_discarded,
            skipped: self.c.skipped,
            max_gap_ns: self.c.max_gap_ns,
            control_seq: self.seq.counts(),
            error,
            latency_ns: self.plant_rows(),
            fmu_warnings: self.plant.warnings(),
        })
    }

    fn miss(&mut self) {
        self.c.misses += 1;
        self.c.streak += 1;
        self.c.prev_status = PREV_MISSED;
        self.c.prev_receive_ns = 0;
    }

    /// Integrates one period with the held control, timed as `plant_step`.
    fn advance(&mut self) -> Result<(), StepFailure> {
        let t = self.plant.time();
        let s = self.command.value(t);
        let m = self.plant.model().m();
        let u = self.held_u;
        let start = now_ns();
        let result = self.plant.advance(&u[..m], s);
        self.latency.record(Row::PlantStep, now_ns() - start);
        result
    }

    /// The summaries of the rows timed here, for `plant.json`.
    fn plant_rows(&self) -> serde_json::Map<String, serde_json::Value> {
        let summary = LatencySummary::of(self.latency.get(Row::PlantStep));
        let value = serde_json::to_value(summary).expect("plain struct");
        serde_json::Map::from_iter([(Row::PlantStep.name().to_string(), value)])
    }

    fn publish(
        &mut self,
        tick: u64,
        tick_ns: u64,
        wake_ns: u64,
        flags: u32,
    ) -> anyhow::Result<u64> {
        let t = self.plant.time();
        let s = self.command.value(t);
        let f = self.plant.uncertainty_now();
        let (n, m) = (self.plant.model().n(), self.plant.model().m());
        let x = self.plant.state();
        let c = &self.c;
        let published = self.endpoint.publish_state(|hdr: &mut StepHeader, msg| {
            hdr.flags = flags;
            hdr.tick = tick;
            hdr.tick_time_ns = tick_ns;
            msg.t = t;
            msg.s = s;
            msg.n = n as u32;
            msg.m = m as u32;
            msg.x[..n].copy_from_slice(x);
            msg.f[..m].fill(f);
            msg.wake_ns = wake_ns;
            msg.prev_status = c.prev_status;
            msg.prev_control_receive_ns = c.prev_receive_ns;
            msg.max_gap_ns = c.tick_gap_ns;
            msg.misses = c.misses;
            msg.late_discarded = c.late_discarded;
        })?;
        debug_assert!(n <= MAX_STATE);
        Ok(published.seq)
    }

    /// Publishes the state of `tick` and waits for its control until
    /// `wait_until`; it counts as on time if it came by `deadline`.
    fn exchange(
        &mut self,
        tick: u64,
        tick_ns: u64,
        wake_ns: u64,
        wait_until: u64,
        deadline: u64,
    ) -> anyhow::Result<Exchange> {
        let seq = self.publish(tick, tick_ns, wake_ns, 0)?;
        self.c.tick_gap_ns = 0;
        let peer_timeout = (self.config.run.peer_timeout_ms * 1e6) as u64;
        let mut last = now_ns();
        let mut silent_since = last;
        let mut polls = 0u32;
        loop {
            let received = match self.endpoint.wait_mode() {
                crate::transport::WaitMode::Poll => self.endpoint.try_receive_control()?,
                crate::transport::WaitMode::Event => self
                    .endpoint
                    .wait_control(wait_until.min(last + peer_timeout))?,
            };
            let now = now_ns();
            let gap = now - last;
            last = now;
            self.c.tick_gap_ns = self.c.tick_gap_ns.max(gap);
            self.c.max_gap_ns = self.c.max_gap_ns.max(gap);
            if let Some((hdr, control)) = received {
                self.seq.observe(hdr.seq);
                if hdr.is_end() {
                    return Ok(Exchange::ControllerEnded);
                }
                if control.state_seq == seq {
                    let m = self.plant.model().m();
                    self.held_u[..m].copy_from_slice(&control.u[..m]);
                    if now <= deadline {
                        self.c.streak = 0;
                        self.c.prev_status = PREV_ON_TIME;
                        self.c.prev_receive_ns = now;
                    } else {
                        self.miss();
                    }
                    return Ok(Exchange::Continue);
                }
                if control.state_seq < seq {
                    self.c.late_discarded += 1;
                    continue;
                }
                bail!(
                    "protocol violation: control answers state seq {} but the last state sent was {seq}",
                    control.state_seq
                );
            }
            if now >= wait_until {
                self.miss();
                return Ok(Exchange::Continue);
            }
            polls = polls.wrapping_add(1);
            if now - silent_since >= peer_timeout || polls.is_multiple_of(POLLS_PER_PEER_CHECK) {
                if !self.endpoint.peer_alive() {
                    bail!("the controller process is gone (no control for tick {tick})");
                }
                if now - silent_since >= peer_timeout {
                    silent_since = now;
                }
            }
            core::hint::spin_loop();
        }
    }
}

enum Exchange {
    Continue,
    ControllerEnded,
}
