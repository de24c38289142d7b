//! The built-in plant process: the clock of a real-time run.
//!
//! Each tick it wakes (realtime: on the absolute tick, sleep then spin;
//! lockstep: at once), publishes `x_k`, waits for `u_k` until the deadline,
//! holds the last control on a miss and discards late ones, then integrates
//! one period. It never stalls for the controller in realtime mode.

use std::sync::atomic::{AtomicBool, Ordering};

use plant::Command;

use super::error::{LoopError, Peer};
use super::latency::{LatencySet, LatencySummary, Row};
use super::results::{Ending, PlantResult, ProcessInfo};
use super::setup::{enter_child, hello_for};
use super::timing::{Nanos, RunTiming};
use crate::clock::{now_ns, sleep_until_then_spin, thread_cpu_ns};
use crate::config::{ScenarioConfig, StallPolicy};
use crate::fmu::StepFailure;
use crate::plant_sim::PlantSim;
use crate::scenario::Scenario;
use crate::transport::wire::{
    FLAG_END, MAX_INPUT, MAX_STATE, PREV_MISSED, PREV_NONE, PREV_ON_TIME,
};
use crate::transport::{PlantEndpoint, RunId, SeqTracker, StepHeader, WaitMode};

/// Polls between two peer-liveness checks while waiting in lockstep.
const POLLS_PER_PEER_CHECK: u32 = 4096;
/// The first tick is scheduled this many periods (at least 1 ms each) after
/// the loop starts, so that both sides are spinning when it comes.
const START_PERIODS: u64 = 2;

#[derive(Default)]
struct Counters {
    misses: u64,
    late_discarded: u64,
    skipped: u64,
    streak: u64,
    max_gap_ns: u64,
    prev_status: u32,
    prev_receive_ns: u64,
    tick_gap_ns: u64,
    wake_gap_ns: u64,
    busy_off_cpu_ns: u64,
    /// Ticks were skipped since the last state went out.
    catching_up: bool,
    /// A control came in the last wait.
    control_came: bool,
}

/// Runs the plant side of run `run_id` until the last tick, a signal
/// (`stop`), an abort, or the controller's end. Always returns what
/// `plant.json` holds; a failure is its `ending` and `error`.
pub fn run_plant(config: &ScenarioConfig, run_id: RunId, stop: &AtomicBool) -> PlantResult {
    let core = config.run.plant_core;
    let mut process = ProcessInfo::current(core, &Default::default());
    let mut result = match start(config, run_id, &mut process) {
        Ok(plant_loop) => plant_loop.run(stop),
        Err(e) => PlantResult::failed(e),
    };
    process.cpu_at_end = crate::realtime::current_cpu();
    result.process = process;
    result
}

/// Pins, opens the services and completes the handshake.
fn start(
    config: &ScenarioConfig,
    run_id: RunId,
    process: &mut ProcessInfo,
) -> Result<PlantLoop, LoopError> {
    let (timing, setup) = enter_child(config, config.run.plant_core, process)?;
    let scenario = Scenario::build(config).map_err(LoopError::setup)?;
    let endpoint = PlantEndpoint::builder(run_id)
        .wait(setup.wait_mode)
        .open_or_create()
        .map_err(|e| {
            LoopError::setup(anyhow::anyhow!(
                "opening the plant's iceoryx2 services: {e}"
            ))
        })?;
    let model = scenario.plant.model();
    endpoint.send_hello(&hello_for(
        &timing,
        run_id,
        model.n() as u32,
        model.m() as u32,
    ))?;
    let ack = endpoint
        .wait_hello_ack(timing.startup_timeout.duration())?
        .ok_or_else(|| {
            LoopError::setup(anyhow::anyhow!(
                "no controller answered within {} ms (run.startup_timeout_s)",
                timing.startup_timeout.ms()
            ))
        })?;
    if ack.accepted == 0 {
        return Err(LoopError::Protocol {
            peer: Peer::Controller,
            field: "hello_ack",
            detail: format!("the controller refused the run: {}", ack.reason_str()),
        });
    }
    Ok(PlantLoop::new(timing, scenario, endpoint))
}

struct PlantLoop {
    timing: RunTiming,
    plant: PlantSim,
    command: Command,
    latency: LatencySet,
    endpoint: PlantEndpoint,
    seq: SeqTracker,
    held_u: [f64; MAX_INPUT],
    c: Counters,
}

/// One tick's schedule: when it was due, when the plant woke, and until when
/// it waits for the control and still counts it as on time.
#[derive(Clone, Copy)]
struct TickPlan {
    tick: u64,
    tick_ns: u64,
    wake_ns: u64,
    wait_until: u64,
    deadline: u64,
}

impl PlantLoop {
    fn new(timing: RunTiming, scenario: Scenario, endpoint: PlantEndpoint) -> PlantLoop {
        PlantLoop {
            timing,
            plant: scenario.plant,
            command: scenario.command,
            latency: LatencySet::new(),
            endpoint,
            seq: SeqTracker::new(),
            held_u: [0.0; MAX_INPUT],
            c: Counters {
                prev_status: PREV_NONE,
                ..Counters::default()
            },
        }
    }

    fn run(mut self, stop: &AtomicBool) -> PlantResult {
        let t = self.timing;
        let start_ns = now_ns() + START_PERIODS * t.period.0.max(1_000_000);
        let (mut ending, mut error) = (Ending::Complete, None);
        let mut tick = 0;
        while tick < t.steps {
            if stop.load(Ordering::Relaxed) {
                ending = Ending::Interrupted;
                break;
            }
            let plan = self.wake(tick, Nanos(start_ns));
            if plan.wake_ns >= plan.tick_ns + t.deadline.0
                && t.realtime()
                && t.on_stall == StallPolicy::Skip
            {
                self.c.skipped += 1;
                self.c.catching_up = true;
                self.miss();
            } else {
                match self.exchange(plan) {
                    Ok(Exchange::Continue) => {}
                    Ok(Exchange::ControllerEnded) => {
                        ending = Ending::Diverged;
                        break;
                    }
                    Err(e) => {
                        ending = e.ending();
                        error = Some(e.to_string());
                        break;
                    }
                }
            }
            if let Err(e) = self.advance() {
                (ending, error) = (Ending::PlantFailed, Some(e.to_string()));
                break;
            }
            tick += 1;
            if t.abort_after_misses > 0 && self.c.streak >= t.abort_after_misses {
                ending = Ending::Aborted;
                error = Some(format!(
                    "aborted after {} consecutive misses (run.abort_after_misses)",
                    self.c.streak
                ));
                break;
            }
        }
        if !matches!(ending, Ending::PeerLost | Ending::TransportFailed)
            && let Err(e) = self.publish(tick, now_ns(), now_ns(), FLAG_END)
        {
            error.get_or_insert_with(|| format!("sending the final END failed: {e}"));
        }
        PlantResult {
            process: ProcessInfo::current(0, &Default::default()),
            ending,
            ticks: tick,
            misses: self.c.misses,
            late_discarded: self.c.late_discarded,
            skipped: self.c.skipped,
            max_gap_ns: self.c.max_gap_ns,
            control_seq: self.seq.counts(),
            error,
            plant_step: Some(LatencySummary::of(self.latency.get(Row::PlantStep))),
            fmu_warnings: self.plant.warnings(),
        }
    }

    /// Waits for `tick` (realtime: its absolute time, sleeping then spinning;
    /// lockstep: not at all) and plans its exchange.
    fn wake(&mut self, tick: u64, start: Nanos) -> TickPlan {
        let t = self.timing;
        if !t.realtime() {
            let now = now_ns();
            self.c.wake_gap_ns = 0;
            return TickPlan {
                tick,
                tick_ns: now,
                wake_ns: now,
                wait_until: u64::MAX,
                deadline: u64::MAX,
            };
        }
        let tick_ns = t.tick_time(start, tick).0;
        let wake = sleep_until_then_spin(tick_ns, t.spin.0);
        let gap = wake.max_gap_ns.max(self.c.busy_off_cpu_ns);
        // While catching up after skipped ticks, the pause that made the plant
        // late was seen by an earlier wake-up or step of the catch-up: the
        // next state carries the longest, not the last.
        self.c.wake_gap_ns = if self.c.catching_up {
            self.c.wake_gap_ns.max(gap)
        } else {
            gap
        };
        self.c.max_gap_ns = self.c.max_gap_ns.max(wake.max_gap_ns);
        let passed = wake.at_ns >= tick_ns + t.deadline.0;
        TickPlan {
            tick,
            tick_ns,
            wake_ns: wake.at_ns,
            wait_until: if passed { wake.at_ns } else { tick_ns } + t.deadline.0,
            deadline: tick_ns + t.deadline.0,
        }
    }

    fn miss(&mut self) {
        self.c.misses += 1;
        self.c.streak += 1;
        self.c.prev_status = PREV_MISSED;
        self.c.prev_receive_ns = 0;
    }

    /// Integrates one period with the held control, timed as `plant_step`;
    /// the step's wall time off the CPU is kept as evidence for a late wake-up
    /// (a plant busy with its own step is not stalled, one kept from its CPU is).
    fn advance(&mut self) -> Result<(), StepFailure> {
        let t = self.plant.time();
        let s = self.command.value(t);
        let m = self.plant.model().m();
        let u = self.held_u;
        let (start, cpu0) = (now_ns(), thread_cpu_ns());
        let result = self.plant.advance(&u[..m], s);
        let (wall, cpu) = (now_ns() - start, thread_cpu_ns() - cpu0);
        self.c.busy_off_cpu_ns = wall.saturating_sub(cpu);
        self.latency.record(Row::PlantStep, wall);
        result
    }

    fn publish(
        &mut self,
        tick: u64,
        tick_ns: u64,
        wake_ns: u64,
        flags: u32,
    ) -> Result<u64, LoopError> {
        let t = self.plant.time();
        let s = self.command.value(t);
        let f = self.plant.uncertainty_now();
        let (n, m) = (self.plant.model().n(), self.plant.model().m());
        debug_assert!(n <= MAX_STATE);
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
            msg.wake_gap_us = u32::try_from(c.wake_gap_ns / 1_000).unwrap_or(u32::MAX);
        })?;
        Ok(published.seq)
    }

    /// Publishes the state of the planned tick and waits for its control
    /// until `wait_until`; it counts as on time if it came by `deadline`.
    fn exchange(&mut self, plan: TickPlan) -> Result<Exchange, LoopError> {
        let seq = self.publish(plan.tick, plan.tick_ns, plan.wake_ns, 0)?;
        // The state just sent reported the pauses of the waits since the last
        // control came: after ticks without one (the controller away, its
        // states perhaps lost in the ring) those of all of them.
        if self.c.control_came {
            self.c.tick_gap_ns = 0;
        }
        self.c.control_came = false;
        self.c.catching_up = false;
        let peer_timeout = self.timing.peer_timeout.0;
        // The wait is timed from the wake-up, so a pause while publishing
        // counts: the publish is a copy of a few hundred bytes into shared
        // memory, two orders of magnitude below the stall threshold.
        let mut last = plan.wake_ns.min(now_ns());
        let mut silent_since = now_ns();
        let mut polls = 0u32;
        loop {
            let received = match self.endpoint.wait_mode() {
                WaitMode::Poll => self.endpoint.try_receive_control()?,
                WaitMode::Event => self
                    .endpoint
                    .wait_control(plan.wait_until.min(last + peer_timeout))?,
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
                if control.state_seq < seq {
                    self.c.late_discarded += 1;
                    continue;
                }
                if control.state_seq > seq {
                    return Err(LoopError::Protocol {
                        peer: Peer::Controller,
                        field: "control.state_seq",
                        detail: format!(
                            "answers state seq {} but the last state sent was {seq}",
                            control.state_seq
                        ),
                    });
                }
                let m = self.plant.model().m();
                self.held_u[..m].copy_from_slice(&control.u[..m]);
                self.c.control_came = true;
                if now <= plan.deadline {
                    self.c.streak = 0;
                    self.c.prev_status = PREV_ON_TIME;
                    self.c.prev_receive_ns = now;
                } else {
                    self.miss();
                }
                return Ok(Exchange::Continue);
            }
            if now >= plan.wait_until {
                self.miss();
                return Ok(Exchange::Continue);
            }
            polls = polls.wrapping_add(1);
            if now - silent_since >= peer_timeout || polls.is_multiple_of(POLLS_PER_PEER_CHECK) {
                if !self.endpoint.peer_alive() {
                    return Err(LoopError::PeerGone {
                        peer: Peer::Controller,
                        tick: plan.tick,
                        silent_ms: (now - silent_since) as f64 / 1e6,
                    });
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
