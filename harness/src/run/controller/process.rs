//! The controller process: receives `x_k` ([`StateReceiver`]), runs the
//! adaptive controller's step part by part and publishes `u_k` before the
//! updates ([`timed_step`]), settles every tick met or missed
//! ([`TickAccounts`]) and records every docs/timing.md row ([`Recorder`]),
//! since each state message also reports how the plant fared with the
//! previous control.

use controller::{AdaptiveControl, Controller};
use mannhil_sdk::usage::Pause;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use super::accounting::TickAccounts;
use super::ends::{plant_end, send_end};
use super::latency_batch::BatchedLatency;
use super::law_signals::SignalRecorder;
use super::monitor::{DeadlineMonitor, TickTimes};
use super::observer::{Progress, Recorder, StepObserver, StepRecord};
use super::plant_view::PlantView;
use super::receiver::{Received, StateReceiver};
use super::stepper::{StepTimes, timed_step};
use super::warm_step::WarmStep;
use crate::config::{ScenarioConfig, TransportKind};
use crate::record::MetricsAccumulator;
use crate::run::error::LoopError;
use crate::run::offer::{InputClamp, PlantOffer};
use crate::run::recording::rows::{TickTiming, sat32};
use crate::run::recording::stream::{MISS_BATCH, MISSES_PER_STEP, StepValues, TickStream};
use crate::run::results::{ControllerResult, Ending, ProcessInfo};
use crate::run::timing::RunTiming;
use crate::scenario::Scenario;
use crate::transport::wire::{EndCode, FLAG_END, MAX_STATE};
use crate::transport::{ControllerEndpoint, RunId};

mod finish;
mod start;
use start::start;

/// Runs the controller side of run `run_id`, writing `metrics.json`,
/// `latency.hlog` and `signals.csv` into `out` and streaming every tick to the
/// parent's recording (`run.record`) (a live progress line on
/// stderr when `progress`). Always returns what `controller.json` holds; a
/// failure is its `ending` and `error`.
pub fn run_controller(
    config: &ScenarioConfig,
    run_id: RunId,
    out: &Path,
    stop: &AtomicBool,
    progress: bool,
) -> ControllerResult {
    let core = config.run.controller_core;
    let mut process = ProcessInfo::current(core, &Default::default());
    let mut result = match start(config, run_id, &mut process) {
        Ok((mut endpoint, mut run)) => {
            let progress = progress.then(|| Progress::new(run.timing.steps, 1_000));
            let outcome = run.run(&mut endpoint, stop, progress);
            send_end(&mut endpoint, &outcome);
            let mut result = run.finish(outcome);
            if let Err(e) = run.write_files(out) {
                result.error.get_or_insert_with(|| format!("{e:#}"));
            }
            result
        }
        Err(e) => ControllerResult::failed(e),
    };
    process.cpu_at_end = crate::realtime::current_cpu();
    result.process = process;
    result
}

/// The controller's loop state between two states.
struct ControllerLoop {
    timing: RunTiming,
    controller: Controller,
    /// The shadow stepped in each wait's slack (realtime poll, `run.warm_step`).
    warm: Option<WarmStep>,
    receiver: StateReceiver,
    /// The state being stepped, as received (written in place by the receiver).
    state: Received,
    view: PlantView,
    offer: PlantOffer,
    clamp: InputClamp,
    /// Controls the plant says it never saw (its latest `controls_lost`).
    controls_lost: u64,
    accounts: TickAccounts,
    recorder: Recorder,
    stream: Option<TickStream>,
    signals: Option<SignalRecorder>,
    previous: StepTimes,
    /// The previous tick's instrumentation after its step, ns: settling,
    /// histograms, metrics, signals and the hand-off to the recording.
    instrumentation_ns: u64,
    steps: u64,
    overruns: u64,
    first_ns: u64,
    last_ns: u64,
    /// What carries the states and controls.
    transport: TransportKind,
}

/// What the controller's start learned before its loop: everything the
/// loop is built from, so that it is built complete.
struct LoopParts {
    timing: RunTiming,
    scenario: Scenario,
    output_index: usize,
    signals: Option<SignalRecorder>,
    view: PlantView,
    offer: PlantOffer,
    stream: Option<TickStream>,
    transport: TransportKind,
}

impl ControllerLoop {
    fn new(parts: LoopParts) -> ControllerLoop {
        let LoopParts {
            timing,
            scenario,
            output_index,
            signals,
            view,
            offer,
            stream,
            transport,
        } = parts;
        let (n, m) = (scenario.plant.model().n(), scenario.plant.model().m());
        let change_times = scenario.plant.change_times();
        let h = timing.period.0 as f64 / 1e9;
        let warm_step =
            timing.warm_step && timing.realtime() && timing.wait == crate::config::WaitMode::Poll;
        let mut receiver = StateReceiver::new(timing, n, m);
        receiver.expect(view.plant_outputs(), m, offer.extra_names.len() as u32);
        ControllerLoop {
            timing,
            warm: warm_step.then(|| WarmStep::new(&scenario.controller)),
            controller: scenario.controller,
            receiver,
            state: Received::default(),
            view,
            clamp: offer.clamp(),
            offer,
            controls_lost: 0,
            accounts: TickAccounts::new(
                DeadlineMonitor::new(timing.deadline.0, timing.stall.0)
                    .with_period(timing.period.0)
                    .with_miss_log(MISS_BATCH),
            )
            .with_steps(timing.steps)
            .over_network(transport != TransportKind::Iceoryx2),
            recorder: Recorder {
                latency: BatchedLatency::default(),
                metrics: MetricsAccumulator::for_run(
                    output_index,
                    change_times,
                    &scenario.command,
                    h,
                )
                .with_u_ad_limit(scenario.u_ad_limit),
                diverged: false,
            },
            stream,
            signals,
            previous: StepTimes::default(),
            instrumentation_ns: 0,
            steps: 0,
            overruns: 0,
            first_ns: 0,
            last_ns: 0,
            transport,
        }
    }

    /// Both processes read one clock (iceoryx2: one host), so one-way
    /// latencies are exact; else they are corrected by the offset estimate.
    fn one_clock(&self) -> bool {
        self.transport == TransportKind::Iceoryx2
    }

    fn run(
        &mut self,
        endpoint: &mut ControllerEndpoint,
        stop: &AtomicBool,
        mut progress: Option<Progress>,
    ) -> Result<Ending, LoopError> {
        let mut x_ref = [0.0; MAX_STATE];
        loop {
            let step_end = self.previous.end_ns;
            let warm = self.warm.as_mut().map(|w| (w, &self.controller));
            let ticks = (step_end, self.steps);
            // The state is written into `self.state` and read there until
            // the control is out: no copy inside the span.
            let received = self
                .receiver
                .receive(endpoint, ticks, stop, warm, &mut self.state);
            if let Err(e) = &received {
                self.account_silence(e);
            }
            if !received? {
                return Ok(Ending::Interrupted);
            }
            self.view.read(&mut self.state);
            if self.state.hdr.is_end() {
                let r = self.state;
                self.controls_lost = r.msg.controls_lost;
                self.settle_previous(&r);
                return self.plant_ended(&r);
            }
            let times = timed_step(
                &mut self.controller,
                endpoint,
                &self.state,
                &self.clamp,
                &self.previous,
                &mut x_ref,
                (
                    &mut self.receiver.probe,
                    self.timing.stall.0,
                    self.receiver.kind_pending,
                ),
            )?;
            let mut r = self.state;
            self.controls_lost = r.msg.controls_lost;
            self.receiver.note_wait_gap(&mut r, times.gap_kind);
            // The previous tick is settled after this one's control is out.
            self.settle_previous(&r);
            if let Some(w) = self.warm.as_mut() {
                w.remember(&r);
            }
            self.record_step(&r, &times, &x_ref);
            if self.recorder.diverged {
                return self.end_diverged(endpoint, r.hdr.tick);
            }
            if let Some(p) = progress.as_mut() {
                self.show_progress(p);
            }
        }
    }

    /// Notes `r`'s receipt as the loop's first and last, and settles the
    /// tick held for the plant's verdict with it, recording its round trip.
    #[inline]
    fn settle_previous(&mut self, r: &Received) {
        if self.first_ns == 0 {
            self.first_ns = r.received_ns;
        }
        let own_gap = self.own_pause_since_last(r);
        self.last_ns = r.received_ns;
        if let Some(round_trip) = self.accounts.settle(r, own_gap) {
            self.recorder.on_round_trip(round_trip);
            if let Some(stream) = self.stream.as_mut() {
                stream.round_trip(r.hdr.tick.saturating_sub(1), round_trip.total_ns);
            }
        }
    }

    /// The plant's END `r`: every miss so far goes to the recording, a plant
    /// that diverged marks the metrics, and the END says how the run ended.
    fn plant_ended(&mut self, r: &Received) -> Result<Ending, LoopError> {
        if let Some(stream) = self.stream.as_mut() {
            stream.misses(&mut self.accounts, usize::MAX);
            stream.settled(self.accounts.misses());
        }
        let end = plant_end(r, self.timing.steps);
        if let Err(LoopError::PlantEnded {
            code: EndCode::Diverged,
            text,
            ..
        }) = &end
        {
            let why = format!("the plant: {text}");
            self.recorder.metrics.mark_diverged(r.msg.t, why);
        }
        end
    }

    /// Notes the step's pause, holds its tick, records its rows and logs
    /// the tick; the step becomes the previous one.
    #[inline]
    fn record_step(&mut self, r: &Received, times: &StepTimes, x_ref: &[f64; MAX_STATE]) {
        self.receiver
            .pauses
            .note(times.end_ns, times.off_cpu_pause());
        self.account_step(r, times);
        let n = self.controller.n();
        self.recorder.on_step(&StepRecord {
            received: r,
            times,
            x_ref: &x_ref[..n],
            u_ad: self.controller.u_ad(),
            clock_offset_ns: if self.one_clock() {
                Some(0.0)
            } else {
                self.accounts.offset.current_ns()
            },
        });
        self.log_tick(r, times, &x_ref[..n]);
        self.previous = *times;
        self.steps += 1;
        self.instrumentation_ns = mannhil_sdk::clock::now_ns().saturating_sub(times.end_ns);
    }

    /// Ends a closed loop that diverged at `tick`: an END control telling
    /// the plant why.
    fn end_diverged(
        &mut self,
        endpoint: &mut ControllerEndpoint,
        tick: u64,
    ) -> Result<Ending, LoopError> {
        let why = self.recorder.metrics.finish().diverged_reason;
        let text = format!(
            "the closed loop diverged at tick {tick}: {}",
            why.unwrap_or_default()
        );
        endpoint.publish_control(|h, c| {
            h.flags = FLAG_END;
            c.set_end(EndCode::Diverged, &text);
        })?;
        Ok(Ending::Diverged)
    }

    /// Updates the live progress line `p` with the steps, time, misses and
    /// latencies so far.
    #[inline]
    fn show_progress(&mut self, p: &mut Progress) {
        let elapsed = self.last_ns - self.first_ns;
        p.update(
            self.steps,
            elapsed,
            self.accounts.misses(),
            self.recorder.latency.flushed(),
        );
    }

    /// A plant across a network may still be ticking when its messages
    /// stop (a pulled cable): the ticks due while it was silent, until the
    /// run gave up on it, are the network's misses, and every miss so far
    /// goes to the recording. On one host a silent plant stopped ticking.
    fn account_silence(&mut self, error: &LoopError) {
        if let (
            false,
            LoopError::PeerGone { silent_ms, .. } | LoopError::PeerHung { silent_ms, .. },
        ) = (self.one_clock(), error)
        {
            let silent_ns = (silent_ms * 1e6) as u64;
            self.accounts
                .silent(silent_ns, self.timing.period.0, self.timing.steps);
        }
        if let Some(stream) = self.stream.as_mut() {
            stream.misses(&mut self.accounts, usize::MAX);
            stream.settled(self.accounts.misses());
        }
    }

    /// How long the controller did not run since it received the previous
    /// state, as evidence for the states lost in the ring meanwhile: only
    /// when that pause outlasted the previous step's own CPU time and that
    /// fit the deadline, since a controller computing for 20 ms loses those
    /// states however it is scheduled.
    fn own_pause_since_last(&self, r: &Received) -> Pause {
        let pause = self.receiver.pauses.within(self.last_ns, r.received_ns);
        let step_cpu = self
            .previous
            .step_total
            .saturating_sub(self.previous.off_cpu);
        let fits = step_cpu < self.timing.deadline.0;
        if fits && pause.ns >= step_cpu {
            pause
        } else {
            Pause::default()
        }
    }

    /// Holds the tick for the plant's verdict, with every pause of this tick
    /// in which a process did not run as its stall evidence.
    fn account_step(&mut self, r: &Received, times: &StepTimes) {
        if times.step_total > self.timing.budget.0 {
            self.overruns += 1;
        }
        let own = times.compute_off_cpu();
        let own = Pause {
            ns: r.wait_gap.ns + own.ns,
            kind: r.wait_gap.longer(own).kind,
        };
        self.accounts.hold(TickTimes {
            tick: r.hdr.tick,
            tick_ns: r.hdr.tick_time_ns,
            wake_ns: r.msg.wake_ns,
            state_published_ns: r.hdr.publish_ns,
            state_received_ns: r.received_ns,
            control_published_ns: times.published_ns,
            compute_cpu_ns: times.compute_cpu,
            max_gap: own.longer(r.msg.wake_gap()),
            plant_step_ns: u64::from(r.msg.prev_step_ns),
        });
    }

    /// The adaptive law's signals into their preallocated buffer, then the
    /// tick's settled misses and its step (trajectory and timing rows, with
    /// the cost of the records before it) to the recording stream.
    fn log_tick(&mut self, r: &Received, times: &StepTimes, x_ref: &[f64]) {
        let mut timing = TickTiming {
            tick: r.hdr.tick,
            round_trip: 0,
            compute: sat32(times.compute),
            step_total: sat32(times.step_total),
            receipt_checks: sat32(times.receipt_checks),
            hedge_observe: sat32(times.hedge_observe),
            mem_read: sat32(times.mem_read),
            forward: sat32(times.forward),
            publish: sat32(times.publish),
            mem_write: sat32(times.mem_write),
            nn_grad: sat32(times.nn_grad),
            wait_gap: sat32(r.wait_gap.ns),
            probe: 0,
            signals: 0,
        };
        let t7 = mannhil_sdk::clock::now_ns();
        if let Some(rec) = self.signals.as_mut() {
            let n = x_ref.len();
            rec.record(r.hdr.tick, r.msg.t, &self.controller, &r.msg.x[..n], x_ref);
        }
        timing.probe = sat32(self.instrumentation_ns);
        timing.signals = sat32(mannhil_sdk::clock::now_ns() - t7);
        if let Some(stream) = self.stream.as_mut() {
            stream.misses(&mut self.accounts, MISSES_PER_STEP);
            let values = StepValues {
                x_ref,
                u: self.controller.u(),
                u_ad: self.controller.u_ad(),
                timing: &timing,
            };
            stream.step(r, &values, self.accounts.misses());
        }
    }
}
