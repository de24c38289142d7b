//! The controller's side of the wait: receiving each state, timing the wait
//! for pauses in which the process did not run, watching the plant's
//! liveness, and checking every state against the run.

use std::sync::atomic::AtomicBool;

use super::pauses::Pauses;
use super::warm_step::WarmStep;
use crate::clock::{MARK_SLACK_NS, SPIN_GAP_FLOOR_NS, now_ns, sleep_until_then_spin};
use crate::config::ClockMode;
use crate::run::error::{LoopError, Peer};
use crate::run::timing::RunTiming;
use crate::transport::wire::StateMsg;
use crate::transport::{ControllerEndpoint, SeqClass, SeqTracker, StepHeader, WaitMode};
use mannhil_sdk::usage::{Pause, PauseKind, UsageProbe};

/// How long the controller keeps waiting for the plant's final message after a signal.
const STOP_GRACE_NS: u64 = 500_000_000;

mod wait_times;
use wait_times::WaitTimes;

/// One state as received, checked against the run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Received {
    /// Its header.
    pub hdr: StepHeader,
    /// Its payload.
    pub msg: StateMsg,
    /// When the controller had it (the one clock read of its receipt).
    pub received_ns: u64,
    /// How long the controller did not run while the state waited for it
    /// (from its publication to its receipt), in this wait or an earlier one,
    /// and why; noted after the control is out
    /// ([`StateReceiver::note_wait_gap`]).
    pub wait_gap: Pause,
    /// How its sequence number continued the previous one.
    pub class: SeqClass,
    /// The command `s(t_k)` for it (the controller's; set after receipt).
    pub s: f64,
    /// States lost in the ring so far (gaps in `seq`).
    pub states_lost: u64,
    /// Valid entries of `msg.extra` (the handshake's).
    pub n_extra: usize,
    /// The warm step run in this wait's slack, ns (0: none ran).
    pub warm_step_ns: u64,
}

/// The controller's warm step for a wait: its shadow, and the controller
/// whose weights it reads.
pub type Warm<'a> = Option<(&'a mut WarmStep, &'a controller::Controller)>;

/// Receives the states of one run.
pub struct StateReceiver {
    timing: RunTiming,
    seq: SeqTracker,
    dims: (usize, usize),
    n_extra: usize,
    next_tick_ns: Option<u64>,
    /// The longest pause seen in any wait, ns.
    pub max_gap_ns: u64,
    /// Waits interrupted by a pause of at least the stall threshold.
    pub stalls: u64,
    /// The controller's recent pauses of at least the stall threshold: its
    /// waits' and (noted by the loop) its steps' time off the CPU.
    pub pauses: Pauses,
    /// The usage mark taken in each wait's slack, read after slow work.
    pub probe: UsageProbe,
    /// A pause ended with the poll that brought the state: its kind is read
    /// after the control is out, never inside the span.
    pub kind_pending: bool,
}

impl StateReceiver {
    /// A receiver for states of `n` states and `m` inputs.
    pub fn new(timing: RunTiming, n: usize, m: usize) -> StateReceiver {
        StateReceiver {
            timing,
            seq: SeqTracker::new(),
            dims: (n, m),
            n_extra: 0,
            next_tick_ns: None,
            max_gap_ns: 0,
            stalls: 0,
            pauses: Pauses::new(timing.stall.0),
            probe: UsageProbe::new(),
            kind_pending: false,
        }
    }

    /// From now on expects states of `n` outputs, `m` inputs and `n_extra`
    /// extra signals (the handshake's).
    pub fn expect(&mut self, n: usize, m: usize, n_extra: u32) {
        self.dims = (n, m);
        self.n_extra = (n_extra as usize).min(crate::transport::wire::MAX_EXTRA);
    }

    /// The sequence counts so far.
    pub fn seq_counts(&self) -> crate::transport::SeqCounts {
        self.seq.counts()
    }

    /// Waits for the next state after a step that ended at `step_end` (ns;
    /// 0 before the first) and writes it into `into` in place (no copy on
    /// the way to the step); `false` after a signal and its grace period. In
    /// realtime poll mode it sleeps through most of the period first, and
    /// marks the usage probe while the next tick is still far enough away;
    /// with `warm`, a warm step runs shortly before the state is due.
    pub fn receive(
        &mut self,
        endpoint: &mut ControllerEndpoint,
        (step_end, ticks_done): (u64, u64),
        stop: &AtomicBool,
        mut warm: Warm<'_>,
        into: &mut Received,
    ) -> Result<bool, LoopError> {
        let peer_timeout = self.timing.peer_timeout.0;
        let mut last = self.note_since_step(step_end);
        if let Some(woke_ns) = self.sleep_before_tick() {
            last = woke_ns;
        }
        if self.mark_if_slack() {
            last = now_ns();
        }
        let mut wait = WaitTimes::new(now_ns());
        let mut warm_window = self.warm_window(warm.as_ref().map(|w| &*w.0), wait.started);
        let mut warm_step_ns = 0;
        loop {
            let received = match endpoint.wait_mode() {
                WaitMode::Poll => endpoint.try_receive_state()?,
                WaitMode::Event => endpoint.wait_state(last + peer_timeout.min(STOP_GRACE_NS))?,
            };
            let mut now = now_ns();
            let gap = now - last;
            last = now;
            if endpoint.wait_mode() == WaitMode::Poll {
                self.note_poll_gap(now, gap, received.is_some(), &mut wait);
            }
            if received.is_none() && now >= warm_window.0 {
                let due = now < warm_window.1;
                warm_window = (u64::MAX, 0);
                if let Some((shadow, controller)) = warm.as_mut().filter(|_| due) {
                    last = self.warm_step(shadow, controller, endpoint, &mut wait);
                    warm_step_ns = shadow.last_ns;
                    now = now_ns();
                }
            }
            if let Some((hdr, msg)) = received {
                let class = self.check(&hdr, &msg, endpoint.run_id().0)?;
                *into = Received {
                    hdr,
                    msg,
                    received_ns: now,
                    wait_gap: Pause::default(),
                    class,
                    s: 0.0,
                    states_lost: self.seq.counts().lost,
                    n_extra: self.n_extra,
                    warm_step_ns,
                };
                return Ok(true);
            }
            wait.check_silence(endpoint, now, peer_timeout, ticks_done)?;
            if wait.stop_over(stop, now) {
                return Ok(false);
            }
            core::hint::spin_loop();
        }
    }

    /// Notes the time since the step that ended at `step_end` (ns; 0
    /// before the first) that the controller did not run, and returns the
    /// time now. Only a stretch that reached the stall threshold can hide
    /// a stall: only then is the usage probe read (a system call).
    #[inline]
    fn note_since_step(&mut self, step_end: u64) -> u64 {
        let now = now_ns();
        if step_end > 0 && now - step_end >= self.timing.stall.0 {
            // Recording the step is the loop's own work, which never blocks;
            // the rest of the time it did not run.
            if let Some(off) = self.probe.read() {
                let ns = off.ns.min(now - step_end);
                self.pauses.note(now, Pause { ns, ..off.pause() });
            }
        }
        now
    }

    /// When this wait, started at `started`, may run its warm step: from its
    /// lead ([`WarmStep::lead_ns`]) before the next tick until that tick (a
    /// wait that a pause carried past it skips it); never without `warm`,
    /// without a next tick or without that slack. `(u64::MAX, 0)`: never.
    #[inline]
    fn warm_window(&self, warm: Option<&WarmStep>, started: u64) -> (u64, u64) {
        let (Some(shadow), Some(next)) = (warm, self.next_tick_ns) else {
            return (u64::MAX, 0);
        };
        let at = next.saturating_sub(shadow.lead_ns());
        if at > started {
            (at, next)
        } else {
            (u64::MAX, 0)
        }
    }

    /// Marks the usage probe when the next tick is at least
    /// [`MARK_SLACK_NS`] away, else drops its mark; whether it marked.
    #[inline]
    fn mark_if_slack(&mut self) -> bool {
        match self.next_tick_ns {
            Some(next) if next.saturating_sub(now_ns()) >= MARK_SLACK_NS => {
                self.probe.mark();
                true
            }
            _ => {
                self.probe.forget();
                false
            }
        }
    }

    /// After the control is out: how long the controller did not run while
    /// the state `r` waited for it, into `r.wait_gap`, with `kind`, the kind
    /// of the pause that ended with its poll when that was left pending
    /// (read after the publish too).
    pub fn note_wait_gap(&mut self, r: &mut Received, kind: Option<PauseKind>) {
        if let Some(kind) = kind {
            self.kind_pending = false;
            self.pauses.tell_last(kind);
        }
        r.wait_gap = self.pauses.within(r.hdr.publish_ns, r.received_ns);
    }

    /// Sleeps until shortly (`timing.spin`) before the next tick when one is
    /// expected and not yet that close, noting the sleep's pauses; when it
    /// woke, if it slept.
    #[inline]
    fn sleep_before_tick(&mut self) -> Option<u64> {
        let next_tick = self.next_tick_ns?;
        let wake = next_tick.saturating_sub(self.timing.spin.0);
        if now_ns() < wake {
            let woke = sleep_until_then_spin(wake, 0);
            // An oversleep: the sleep's own switch hides why it was late.
            self.pauses.note(woke.at_ns, Pause::untold(woke.max_gap_ns));
            return Some(woke.at_ns);
        }
        None
    }

    /// Runs the warm step: the shadow's step, the last payload's checks and a
    /// blank next control; returns when the step ended (what follows it is
    /// timed like any gap between polls).
    fn warm_step(
        &mut self,
        shadow: &mut WarmStep,
        controller: &controller::Controller,
        endpoint: &mut ControllerEndpoint,
        wait: &mut WaitTimes,
    ) -> u64 {
        shadow.step(controller);
        let step_end = now_ns();
        self.note_warm_step(step_end, (shadow.last_ns, shadow.excess_ns), wait);
        let (hdr, msg) = shadow.last_state();
        let _ = core::hint::black_box(self.check_payload(hdr, msg));
        endpoint.warm_control();
        step_end
    }

    /// A warm step of `ns` that ended at `now` is the loop's own work.
    /// One that reached the stall threshold did not run for the larger of
    /// its `excess` over its typical length (the same work each time) and
    /// the time the usage mark saw it off the CPU: a pause, like a gap
    /// between polls.
    #[inline]
    fn note_warm_step(&mut self, now: u64, (ns, excess): (u64, u64), wait: &mut WaitTimes) {
        if ns < self.timing.stall.0 {
            return;
        }
        let off = self.probe.read();
        let kind = off.map_or(PauseKind::Untold, |off| off.kind());
        let pause = off.map_or(0, |off| off.ns).max(excess).min(ns);
        self.max_gap_ns = self.max_gap_ns.max(pause);
        if pause >= self.timing.stall.0 {
            self.stalls += 1;
        }
        self.pauses.note(now, Pause { ns: pause, kind });
        wait.skip_pause(now, pause);
    }

    /// Notes the `gap` between two polls that ended at `now`: the longest
    /// so far, and a stall when it reaches the stall threshold.
    #[inline]
    fn note_poll_gap(&mut self, now: u64, gap: u64, with_state: bool, wait: &mut WaitTimes) {
        self.max_gap_ns = self.max_gap_ns.max(gap);
        if gap > SPIN_GAP_FLOOR_NS {
            self.probe.explained(gap);
        }
        if gap >= self.timing.stall.0 {
            // Time this process did not run is not the plant's silence
            // (a SIGSTOP or a host stall of the controller itself).
            self.stalls += 1;
            // Why it did not run: one system call, after the pause, unless
            // the state came with this poll (then after the publish).
            self.kind_pending = with_state;
            let kind = match with_state {
                true => PauseKind::Untold,
                false => self
                    .probe
                    .read()
                    .map_or(PauseKind::Untold, |off| off.kind()),
            };
            self.pauses.note(now, Pause { ns: gap, kind });
            wait.skip_pause(now, gap);
        }
    }

    /// Checks a state against the run: its run id; its sequence number, which
    /// counts up by 1 per state (a duplicate or an older one is a violation;
    /// a gap is too in lockstep, where nothing can be dropped, while in real
    /// time the ring may overflow) and never exceeds its tick; its dimensions
    /// and its values (all finite). END states carry no payload to check.
    fn check(
        &mut self,
        hdr: &StepHeader,
        msg: &StateMsg,
        run_id: u64,
    ) -> Result<SeqClass, LoopError> {
        if hdr.run_id != run_id {
            let detail = format!(
                "a state of run {:016x} (header run_id) on the services of run {run_id:016x}",
                hdr.run_id
            );
            return Err(violation("header.run_id", detail));
        }
        let class = self.check_seq(hdr)?;
        if !hdr.is_end() {
            self.check_payload(hdr, msg)?;
        }
        if self.timing.realtime() && self.timing.wait == WaitMode::Poll {
            self.next_tick_ns = Some(hdr.tick_time_ns + self.timing.period.0);
        }
        Ok(class)
    }

    /// Observes the state's sequence number and checks it: it counts up by 1
    /// per state (a gap only in real time) and never exceeds its tick; how it
    /// continued the previous one.
    fn check_seq(&mut self, hdr: &StepHeader) -> Result<SeqClass, LoopError> {
        let expected = self.seq.expected();
        let class = self.seq.observe(hdr.seq);
        let lockstep = self.timing.clock == ClockMode::Lockstep;
        let broken = match class {
            SeqClass::InOrder => None,
            SeqClass::Lost(_) if !lockstep => None,
            SeqClass::Lost(_) => Some("a jump (lockstep drops nothing)"),
            SeqClass::Duplicate => Some("a duplicate"),
            SeqClass::Stale => Some("older than the previous state"),
        };
        if let Some(what) = broken {
            let detail = format!("seq {} where seq {expected} was next: {what}", hdr.seq);
            return Err(violation("header.seq", detail));
        }
        // An END carries the number of ticks run, which is one less than the
        // states sent when the plant stopped inside a tick.
        if hdr.seq > hdr.tick && !hdr.is_end() {
            let detail = format!(
                "seq {} for tick {}: more states than ticks",
                hdr.seq, hdr.tick
            );
            return Err(violation("header.seq", detail));
        }
        Ok(class)
    }

    fn check_payload(&self, hdr: &StepHeader, msg: &StateMsg) -> Result<(), LoopError> {
        let (n, m) = self.dims;
        if msg.n as usize != n || msg.m as usize != m {
            return Err(LoopError::Protocol {
                peer: Peer::Plant,
                field: "state.n/state.m",
                detail: format!(
                    "n = {}, m = {} but the handshake agreed n = {n}, m = {m}",
                    msg.n, msg.m
                ),
            });
        }
        let non_finite = |field: String, value: f64| LoopError::NonFinite {
            tick: hdr.tick,
            field,
            value,
        };
        let arrays: [(&str, &[f64]); 4] = [
            ("t", core::slice::from_ref(&msg.t)),
            ("x", &msg.x[..n]),
            ("u_applied", &msg.u_applied[..m]),
            ("extra", &msg.extra[..self.n_extra]),
        ];
        for (name, values) in arrays {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(non_finite(format!("{name}[{i}]"), values[i]));
            }
        }
        Ok(())
    }
}

/// A protocol violation by the plant in the state's `field`.
fn violation(field: &'static str, detail: String) -> LoopError {
    LoopError::Protocol {
        peer: Peer::Plant,
        field,
        detail,
    }
}
