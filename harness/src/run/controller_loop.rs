//! The controller process: receives `x_k`, runs the adaptive controller's
//! step part by part with a clock read between parts, publishes `u_k` before
//! the updates, and collects every docs/timing.md row, since each state message
//! also reports how the plant fared with the previous control.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use controller::{AdaptiveControl, Controller};

use super::latency::{LatencySet, Row};
use super::monitor::{DeadlineMonitor, MissCause, TickTimes};
use super::plant_loop::PREV_MISSED;
use super::results::{ControllerResult, Ending, ProcessInfo};
use super::setup::{ProcessSetup, check_hello, hello_for, period_ns};
use super::trajectory_buffer::TrajectoryBuffer;
use crate::clock::{calibrate_clock_cost, now_ns, sleep_until_then_spin};
use crate::config::{ClockMode, ScenarioConfig, WaitMode as ConfigWait};
use crate::output::write_json;
use crate::record::{MetricsAccumulator, TickRow};
use crate::scenario::Scenario;
use crate::transport::wire::{FLAG_END, HelloAck, MAX_INPUT, MAX_STATE, StateMsg};
use crate::transport::{ControllerEndpoint, RunId, SeqClass, SeqTracker, StepHeader, WaitMode};

/// How long the controller keeps waiting for the plant's final message after Ctrl-C.
const STOP_GRACE: Duration = Duration::from_millis(500);
/// A plant whose process lives but that sends no state for this many
/// `run.peer_timeout_ms` hangs, and the run stops with an error.
const HANG_PEER_TIMEOUTS: u64 = 10;

/// Runs the controller side of run `run_id`, writing `trajectory.csv`,
/// `metrics.json` and `latency.hlog` into `out` (a live progress line on
/// stderr when `progress`); returns what `controller.json` holds.
pub fn run_controller(
    config: &ScenarioConfig,
    run_id: RunId,
    out: &Path,
    stop: &AtomicBool,
    progress: bool,
) -> anyhow::Result<ControllerResult> {
    let setup = ProcessSetup::enter(config.run.controller_core, config)?;
    let scenario = Scenario::build_for_controller(config)?;
    let (n, m) = (scenario.plant.model().n(), scenario.plant.model().m());
    let mut endpoint = ControllerEndpoint::builder(run_id)
        .wait(setup.wait_mode)
        .open_or_create()
        .context("opening the controller's iceoryx2 services")?;
    let timeout = Duration::from_secs_f64(config.run.startup_timeout_s);
    let hello = endpoint.wait_hello(timeout)?.with_context(|| {
        format!("no plant offered run {run_id} within {timeout:?} (run.startup_timeout_s)")
    })?;
    if let Err(reason) = check_hello(&hello, &hello_for(config, run_id, n as u32, m as u32)) {
        endpoint.send_hello_ack(&HelloAck::reject(&reason))?;
        bail!("refused the plant: {reason}");
    }
    endpoint.send_hello_ack(&HelloAck::accept())?;
    let clock = calibrate_clock_cost();
    let mut run = ControllerLoop::new(config, scenario, n, m, progress);
    let outcome = run.run(&mut endpoint, stop);
    let (ending, error) = match outcome {
        Ok(ending) => (ending, None),
        Err(e) => (Ending::PeerLost, Some(format!("{e:#}"))),
    };
    let mut file =
        std::fs::File::create(out.join("trajectory.csv")).context("creating trajectory.csv")?;
    run.trajectory
        .write_csv(&mut file)
        .context("writing trajectory.csv")?;
    write_json(&out.join("metrics.json"), &run.metrics.finish())?;
    let mut log =
        std::fs::File::create(out.join("latency.hlog")).context("creating latency.hlog")?;
    let elapsed = Duration::from_nanos(run.last_ns.saturating_sub(run.first_ns));
    run.latency.write_interval_log(&mut log, elapsed)?;
    let mut process = ProcessInfo::current(config.run.controller_core, &setup.granted);
    process.cpu_at_end = crate::realtime::current_cpu();
    Ok(ControllerResult {
        process,
        ending,
        steps: run.steps,
        loop_ns: run.last_ns.saturating_sub(run.first_ns),
        deadline: run.monitor.summary(run.overruns, run.late_discarded),
        latency_ns: run.latency.summaries(),
        state_seq: run.seq.counts(),
        max_gap_ns: run.max_gap_ns,
        stalls: run.stalls,
        clock_read_ns: (clock.p50_ns, clock.p99_ns),
        error,
    })
}

struct ControllerLoop<'a> {
    config: &'a ScenarioConfig,
    controller: Controller,
    n: usize,
    m: usize,
    latency: LatencySet,
    monitor: DeadlineMonitor,
    metrics: MetricsAccumulator,
    trajectory: TrajectoryBuffer,
    seq: SeqTracker,
    pending: Option<TickTimes>,
    steps: u64,
    overruns: u64,
    late_discarded: u64,
    plant_misses: u64,
    max_gap_ns: u64,
    stalls: u64,
    stall_ns: u64,
    budget_ns: u64,
    prev_parts: [u64; 5],
    realtime_poll: bool,
    period_ns: u64,
    spin_ns: u64,
    next_tick_ns: Option<u64>,
    step_end_ns: u64,
    first_ns: u64,
    last_ns: u64,
    progress: Option<String>,
}

impl<'a> ControllerLoop<'a> {
    fn new(
        config: &'a ScenarioConfig,
        scenario: Scenario,
        n: usize,
        m: usize,
        progress: bool,
    ) -> ControllerLoop<'a> {
        let period = period_ns(config);
        let steps = config.steps() as usize;
        ControllerLoop {
            config,
            controller: scenario.controller,
            n,
            m,
            latency: LatencySet::new(),
            monitor: DeadlineMonitor::new(
                (config.run.deadline_periods * period as f64) as u64,
                (config.run.stall_us * 1e3) as u64,
            ),
            metrics: MetricsAccumulator::new(
                config.plant.output_index,
                scenario.plant.change_times(),
                config.period(),
            ),
            trajectory: TrajectoryBuffer::with_capacity(n, m, steps + 1),
            seq: SeqTracker::new(),
            pending: None,
            steps: 0,
            overruns: 0,
            late_discarded: 0,
            plant_misses: 0,
            max_gap_ns: 0,
            stalls: 0,
            stall_ns: (config.run.stall_us * 1e3) as u64,
            budget_ns: (config.run.budget_periods * period as f64) as u64,
            prev_parts: [0; 5],
            realtime_poll: config.run.clock == ClockMode::Realtime
                && config.run.wait == ConfigWait::Poll,
            period_ns: period,
            spin_ns: config.spin_ns(),
            next_tick_ns: None,
            step_end_ns: 0,
            first_ns: 0,
            last_ns: 0,
            progress: progress.then(|| String::with_capacity(256)),
        }
    }

    /// Waits for the next state; `None` after Ctrl-C and the grace period.
    fn receive(
        &mut self,
        endpoint: &mut ControllerEndpoint,
        stop: &AtomicBool,
    ) -> anyhow::Result<Option<(StepHeader, StateMsg, u64, u64)>> {
        let peer_timeout = (self.config.run.peer_timeout_ms * 1e6) as u64;
        // Time away since the last step ended counts as a gap, unless it was
        // the voluntary sleep below.
        let mut last = if self.step_end_ns == 0 {
            now_ns()
        } else {
            self.step_end_ns
        };
        if let Some(next_tick) = self.next_tick_ns {
            // Sleep through most of the period, then spin: a SCHED_FIFO spinner
            // that never sleeps is throttled by the kernel (RT throttling).
            let wake = next_tick.saturating_sub(self.spin_ns);
            if now_ns() < wake {
                last = sleep_until_then_spin(wake, 0);
            }
        }
        let started = now_ns();
        let mut silent_since = started;
        let mut wait_gap = (0u64, 0u64);
        let mut stop_seen: Option<u64> = None;
        loop {
            let received = match endpoint.wait_mode() {
                WaitMode::Poll => endpoint.try_receive_state()?,
                WaitMode::Event => {
                    endpoint.wait_state(last + peer_timeout.min(STOP_GRACE.as_nanos() as u64))?
                }
            };
            let now = now_ns();
            let gap = now - last;
            last = now;
            if endpoint.wait_mode() == WaitMode::Poll {
                self.max_gap_ns = self.max_gap_ns.max(gap);
                if gap >= self.stall_ns {
                    self.stalls += 1;
                }
                if gap > wait_gap.0 {
                    wait_gap = (gap, now);
                }
            }
            if let Some((hdr, msg)) = received {
                let gap = if wait_gap.1 >= hdr.tick_time_ns {
                    wait_gap.0
                } else {
                    0
                };
                return Ok(Some((hdr, msg, now, gap)));
            }
            if now - silent_since >= peer_timeout {
                if !endpoint.peer_alive() {
                    bail!(
                        "the plant process is gone: no state for {} ms after tick {}",
                        self.config.run.peer_timeout_ms,
                        self.steps
                    );
                }
                if now - started >= HANG_PEER_TIMEOUTS * peer_timeout {
                    bail!(
                        "the plant hangs: its process lives but sent no state for {} ms after tick {}",
                        (now - started) / 1_000_000,
                        self.steps
                    );
                }
                silent_since = now;
            }
            if stop.load(Ordering::Relaxed) {
                let seen = *stop_seen.get_or_insert(now);
                if now - seen >= STOP_GRACE.as_nanos() as u64 {
                    return Ok(None);
                }
            }
            core::hint::spin_loop();
        }
    }

    fn run(
        &mut self,
        endpoint: &mut ControllerEndpoint,
        stop: &AtomicBool,
    ) -> anyhow::Result<Ending> {
        let mut x_ref = [0.0; MAX_STATE];
        let mut next_progress = 0;
        loop {
            let Some((hdr, msg, received_ns, wait_gap)) = self.receive(endpoint, stop)? else {
                return Ok(Ending::Interrupted);
            };
            if self.first_ns == 0 {
                self.first_ns = received_ns;
            }
            self.last_ns = received_ns;
            let class = self.check_header(&hdr, endpoint.run_id())?;
            let own_gap = wait_gap.max(self.prev_parts[0]);
            self.settle_previous(&hdr, &msg, class, own_gap);
            if hdr.is_end() {
                return Ok(if hdr.tick >= self.config.steps() {
                    Ending::Complete
                } else {
                    Ending::Interrupted
                });
            }
            if msg.n as usize != self.n || msg.m as usize != self.m {
                bail!(
                    "the plant sent a state of n = {}, m = {} but the handshake agreed n = {}, m = {}",
                    msg.n,
                    msg.m,
                    self.n,
                    self.m
                );
            }
            let x = &msg.x[..self.n];
            if let Some(bad) = x.iter().chain([&msg.s, &msg.t]).find(|v| !v.is_finite()) {
                bail!(
                    "the plant sent a non-finite value ({bad}) in the state of tick {}",
                    hdr.tick
                );
            }
            self.latency.record(
                Row::WakeJitter,
                msg.wake_ns.saturating_sub(hdr.tick_time_ns),
            );
            self.latency
                .record(Row::StateOneWay, received_ns.saturating_sub(hdr.publish_ns));
            x_ref[..self.n].copy_from_slice(self.controller.x_ref());
            let t0 = now_ns();
            self.controller.observe(x, msg.s);
            let t1 = now_ns();
            self.controller.memory_read();
            let t2 = now_ns();
            self.controller.control();
            let t3 = now_ns();
            let (u, u_ad) = (self.controller.u(), self.controller.u_ad());
            let parts = self.prev_parts;
            let (n, m) = (self.n, self.m);
            let published = endpoint.publish_control(|_, c| {
                c.state_seq = hdr.seq;
                c.state_publish_ns = hdr.publish_ns;
                c.state_receive_ns = received_ns;
                [
                    c.prev_step_total_ns,
                    c.prev_mem_read_ns,
                    c.prev_forward_ns,
                    c.prev_mem_write_ns,
                    c.prev_nn_grad_ns,
                ] = parts;
                c.n = n as u32;
                c.m = m as u32;
                c.u[..m].copy_from_slice(u);
                c.u_ad[..m].copy_from_slice(u_ad);
                c.x_ref[..n].copy_from_slice(&x_ref[..n]);
            })?;
            let t4 = now_ns();
            self.controller.memory_write();
            let t5 = now_ns();
            self.controller.nn_update();
            let t6 = now_ns();
            self.step_end_ns = t6;
            let step_total = t6 - received_ns;
            self.prev_parts = [step_total, t2 - t1, (t1 - t0) + (t3 - t2), t5 - t4, t6 - t5];
            self.latency.record(
                Row::Compute,
                published.publish_ns.saturating_sub(received_ns),
            );
            self.latency.record(Row::MemRead, t2 - t1);
            self.latency.record(Row::Forward, (t1 - t0) + (t3 - t2));
            self.latency.record(Row::MemWrite, t5 - t4);
            self.latency.record(Row::NnGrad, t6 - t5);
            self.latency.record(Row::StepTotal, step_total);
            if step_total > self.budget_ns {
                self.overruns += 1;
            }
            if self.realtime_poll {
                self.next_tick_ns = Some(hdr.tick_time_ns + self.period_ns);
            }
            self.pending = Some(TickTimes {
                tick: hdr.tick,
                tick_ns: hdr.tick_time_ns,
                wake_ns: msg.wake_ns,
                state_published_ns: hdr.publish_ns,
                state_received_ns: received_ns,
                control_published_ns: published.publish_ns,
                max_gap_ns: wait_gap,
            });
            let mut u_row = [0.0; MAX_INPUT];
            let mut u_ad_row = [0.0; MAX_INPUT];
            u_row[..m].copy_from_slice(self.controller.u());
            u_ad_row[..m].copy_from_slice(self.controller.u_ad());
            let row = TickRow {
                t: msg.t,
                x,
                x_ref: &x_ref[..n],
                s: msg.s,
                u: &u_row[..m],
                u_ad: &u_ad_row[..m],
                f: msg.f[0],
            };
            self.trajectory.push(&row);
            self.steps += 1;
            if !self.metrics.observe(msg.t, x, &x_ref[..n], msg.s) {
                endpoint.publish_control(|h, _| h.flags = FLAG_END)?;
                return Ok(Ending::Diverged);
            }
            if self.steps >= next_progress {
                next_progress = self.steps + self.config.run.rate_hz as u64;
                self.print_progress();
            }
        }
    }

    /// Checks a state's header against the run: its run id, and its sequence
    /// number, which counts up by 1 per state (a duplicate or an older one is
    /// a protocol violation; a gap is too in lockstep, where nothing can be
    /// dropped, while in real time the ring may overflow) and never exceeds
    /// its tick (one state per tick at most).
    fn check_header(&mut self, hdr: &StepHeader, run_id: RunId) -> anyhow::Result<SeqClass> {
        if hdr.run_id != run_id.0 {
            bail!(
                "the plant sent a state of run {} (header run_id) on the services of run {run_id}",
                RunId(hdr.run_id)
            );
        }
        let expected = self.seq.expected();
        let class = self.seq.observe(hdr.seq);
        let lockstep = self.config.run.clock == ClockMode::Lockstep;
        let broken = match class {
            SeqClass::InOrder => None,
            SeqClass::Lost(_) if !lockstep => None,
            SeqClass::Lost(_) => Some("a jump (lockstep drops nothing)"),
            SeqClass::Duplicate => Some("a duplicate"),
            SeqClass::Stale => Some("older than the previous state"),
        };
        if let Some(what) = broken {
            bail!(
                "the plant sent state seq {} where seq {expected} was next: {what}",
                hdr.seq
            );
        }
        if hdr.seq > hdr.tick {
            bail!(
                "the plant sent state seq {} for tick {}: more states than ticks",
                hdr.seq,
                hdr.tick
            );
        }
        Ok(class)
    }

    /// Settles the previous tick with what the plant reports in `msg` (its
    /// cumulative miss count and the outcome of tick `hdr.tick − 1`), and
    /// counts the misses of ticks the controller never saw.
    /// `own_gap` is the longest time the controller itself was away: its wait
    /// gap before this state or its previous step's total.
    fn settle_previous(&mut self, hdr: &StepHeader, msg: &StateMsg, class: SeqClass, own_gap: u64) {
        self.late_discarded = msg.late_discarded;
        let mut delta = msg.misses.saturating_sub(self.plant_misses);
        self.plant_misses = msg.misses;
        let mut first_unseen = 0;
        if let Some(mut prev) = self.pending.take() {
            prev.max_gap_ns = prev.max_gap_ns.max(msg.max_gap_ns);
            let between = hdr.tick.saturating_sub(prev.tick + 1);
            let prev_missed = if between == 0 {
                msg.prev_status == PREV_MISSED
            } else {
                delta > between
            };
            if prev_missed {
                self.monitor.missed(&prev, None);
                delta -= 1;
            } else {
                self.monitor.on_time();
                if between == 0 {
                    self.latency.record(
                        Row::RoundTrip,
                        msg.prev_control_receive_ns
                            .saturating_sub(prev.state_published_ns),
                    );
                }
            }
            first_unseen = prev.tick + 1;
        }
        // The unseen ticks are states lost in the ring (the seq jumped) and
        // ticks the plant skipped (the tick jumped further). Lost states: the
        // controller or the plant was away, their gaps tell. Skipped ticks:
        // the plant woke at least a deadline late, kept from its CPU that long.
        let lost = match class {
            SeqClass::Lost(k) => k.min(delta),
            _ => 0,
        };
        let skipped = delta - lost;
        let deadline = self.monitor.deadline_ns();
        if lost > 0 {
            let plant_stalled = if skipped > 0 { deadline } else { 0 };
            let evidence = msg.max_gap_ns.max(own_gap).max(plant_stalled);
            self.monitor
                .unseen(first_unseen, lost, MissCause::NoControl, evidence);
        }
        if skipped > 0 {
            self.monitor.unseen(
                first_unseen + lost,
                skipped,
                MissCause::PlantWokeLate,
                deadline,
            );
        }
    }

    fn print_progress(&mut self) {
        let Some(line) = self.progress.as_mut() else {
            return;
        };
        line.clear();
        let elapsed = (self.last_ns - self.first_ns).max(1) as f64 / 1e9;
        let _ = write!(
            line,
            "\r  {} / {} steps  {:.0} steps/s  misses {}  compute p99 {} ns  round trip p99 {} ns   ",
            self.steps,
            self.config.steps(),
            self.steps as f64 / elapsed,
            self.monitor.misses(),
            self.latency.get(Row::Compute).value_at_quantile(0.99),
            self.latency.get(Row::RoundTrip).value_at_quantile(0.99),
        );
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(line.as_bytes());
        let _ = err.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::plant_loop::PREV_ON_TIME;

    const MS: u64 = 1_000_000;

    fn seen(l: &mut ControllerLoop<'_>, tick: u64, gap: u64) {
        l.pending = Some(TickTimes {
            tick,
            tick_ns: tick * MS,
            wake_ns: tick * MS + 1_000,
            state_published_ns: tick * MS + 2_000,
            state_received_ns: tick * MS + 3_000,
            control_published_ns: tick * MS + 4_000,
            max_gap_ns: gap,
        });
    }

    fn state(tick: u64, seq: u64, misses: u64, prev_status: u32) -> (StepHeader, StateMsg) {
        let hdr = StepHeader {
            tick,
            seq,
            tick_time_ns: tick * MS,
            ..StepHeader::default()
        };
        let msg = StateMsg {
            misses,
            prev_status,
            prev_control_receive_ns: (tick - 1) * MS + 5_000,
            ..StateMsg::default()
        };
        (hdr, msg)
    }

    /// Feeds the state message of (`tick`, `seq`) to the loop as `run` does.
    fn settle(
        l: &mut ControllerLoop<'_>,
        tick: u64,
        seq: u64,
        misses: u64,
        prev: u32,
        own_gap: u64,
    ) {
        let (hdr, msg) = state(tick, seq, misses, prev);
        let class = l.seq.observe(seq);
        l.settle_previous(&hdr, &msg, class, own_gap);
    }

    #[test]
    fn every_tick_is_met_or_missed_and_unseen_ticks_are_split_by_why() {
        let config = ScenarioConfig::default();
        let scenario = Scenario::build(&config).unwrap();
        let mut l = ControllerLoop::new(&config, scenario, 3, 1, false);
        // Ticks 0..=1 seen and on time.
        l.seq.observe(0);
        seen(&mut l, 0, 0);
        settle(&mut l, 1, 1, 0, PREV_ON_TIME, 0);
        seen(&mut l, 1, 0);
        // Tick 1 missed; tick 2 next.
        settle(&mut l, 2, 2, 1, PREV_MISSED, 0);
        seen(&mut l, 2, 0);
        // States of ticks 3..=5 lost in the ring while the controller was away 5 ms.
        settle(&mut l, 6, 6, 5, PREV_MISSED, 5 * MS);
        seen(&mut l, 6, 0);
        // The plant skipped ticks 7 and 8 (no state published: the seq goes on).
        settle(&mut l, 9, 7, 7, PREV_MISSED, 0);
        seen(&mut l, 9, 0);
        let s = l.monitor.summary(0, 0);
        assert_eq!(s.met, 2, "ticks 0 and 6 met their deadlines: {s:?}");
        assert_eq!(s.misses, 7, "{s:?}");
        assert_eq!(s.by_cause["no_control"], 3, "the three lost states");
        assert_eq!(s.by_cause["plant_woke_late"], 2, "the two skipped ticks");
        assert_eq!(
            s.unexplained, 2,
            "ticks 1 and 2 missed with no stall in sight: {s:?}"
        );
        assert_eq!(
            l.latency.get(Row::RoundTrip).len(),
            1,
            "only tick 0 has a known round trip"
        );
    }
}
