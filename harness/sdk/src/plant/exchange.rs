//! One tick's exchange: publish the state, wait for its control until the
//! deadline (discarding late ones, watching that the controller lives), and
//! settle the tick as on time or missed.

use std::sync::atomic::Ordering;

use super::report::PlantEnding;
use super::tick::{Exchange, POLLS_PER_PEER_CHECK, TickLoop, TickPlan};
use crate::clock::now_ns;
use crate::transport::wire::{EndCode, PREV_ON_TIME};
use crate::transport::{ControlMsg, ReceiveError, StepHeader, WaitMode};
use crate::usage::{Pause, PauseKind};

/// How an exchange ends the run: the report's ending and its error.
type Failure = (PlantEnding, String);

/// The state of one wait for a control, carried from poll to poll.
struct Wait {
    /// The seq of the state just published, whose control is awaited.
    seq: u64,
    /// How long the controller may stay silent before it is looked for, ns.
    peer_timeout: u64,
    /// When the loop last looked for the control (`CLOCK_MONOTONIC`, ns).
    last: u64,
    /// Since when the controller has been silent (restarted every
    /// `peer_timeout`).
    silent_since: u64,
    /// Polls made so far (wrapping).
    polls: u32,
}

impl Wait {
    /// Starts the wait for the control answering state `seq` of the tick
    /// that woke at `wake_ns`.
    #[inline]
    fn start(seq: u64, peer_timeout: u64, wake_ns: u64) -> Wait {
        // The wait is timed from the wake-up, so a pause while publishing
        // counts: the publish is a copy of a few hundred bytes into shared
        // memory, two orders of magnitude below a stall.
        let last = wake_ns.min(now_ns());
        let silent_since = now_ns();
        Wait {
            seq,
            peer_timeout,
            last,
            silent_since,
            polls: 0,
        }
    }
}

impl TickLoop<'_> {
    /// Publishes the state of the planned tick and waits for its control
    /// until `wait_until`; it counts as on time if it came by `deadline`.
    pub(super) fn exchange(&mut self, plan: TickPlan) -> Result<Exchange, (PlantEnding, String)> {
        let seq = self
            .publish(plan.tick, plan.tick_ns, plan.wake_ns, None)
            .map_err(|e| (PlantEnding::TransportFailed, e))?;
        self.begin_wait();
        let mut wait = Wait::start(seq, self.params.peer_timeout_ns, plan.wake_ns);
        loop {
            let received = self.receive_control(&plan, &wait)?;
            let now = now_ns();
            self.record_gap(&mut wait, now);
            if let Some((hdr, control)) = received {
                if let Some(settled) = self.take_control(&plan, wait.seq, now, &hdr, &control)? {
                    return Ok(settled);
                }
                // A late control (for an earlier state) was discarded.
                continue;
            }
            if now >= plan.wait_until {
                return self.settle_without_control(&plan);
            }
            self.watch_controller(&plan, &mut wait, now)?;
            if self.runner.stop.load(Ordering::Relaxed) {
                return Err((PlantEnding::Interrupted, crate::signals::interrupted()));
            }
            core::hint::spin_loop();
        }
    }

    /// Resets the evidence of the wait to come, now that its state went out.
    #[inline]
    fn begin_wait(&mut self) {
        // The state just sent reported the pauses of the waits since the last
        // control came: after ticks without one (the controller away, its
        // states perhaps lost in the ring) those of all of them.
        if self.c.control_came {
            self.c.tick_gap = Pause::default();
        }
        self.c.control_came = false;
        self.c.catching_up = false;
    }

    /// Looks for the control once: one poll, or in event mode a blocking
    /// wait until the tick's wait ends or the controller is due a look.
    #[inline]
    fn receive_control(
        &mut self,
        plan: &TickPlan,
        wait: &Wait,
    ) -> Result<Option<(StepHeader, ControlMsg)>, Failure> {
        let transport = |e: ReceiveError| (PlantEnding::TransportFailed, e.to_string());
        match self.endpoint.wait_mode() {
            WaitMode::Poll => self.endpoint.try_receive_control().map_err(transport),
            WaitMode::Event => self
                .endpoint
                .wait_control(plan.wait_until.min(wait.last + wait.peer_timeout))
                .map_err(transport),
        }
    }

    /// Keeps the gap since the wait last looked, at `now`, as evidence of a
    /// stall, and makes `now` its last look.
    #[inline]
    fn record_gap(&mut self, wait: &mut Wait, now: u64) {
        // Between two polls the loop either ran or was kept from its
        // CPU; a blocking wait is neither, and is no evidence of a stall
        // (it would excuse every late control over Zenoh).
        // After a blocking wait, a step's time off the CPU cannot be told
        // from the wait's: the usage mark is dropped.
        let gap = match self.endpoint.wait_mode() {
            WaitMode::Poll => now - wait.last,
            WaitMode::Event => {
                self.c.probe.forget();
                0
            }
        };
        if gap > crate::clock::SPIN_GAP_FLOOR_NS {
            self.c.probe.explained(gap);
        }
        wait.last = now;
        self.c.max_gap_ns = self.c.max_gap_ns.max(gap);
        if gap > self.c.tick_gap.ns {
            self.c.tick_gap = self.wait_pause(gap);
        }
    }

    /// A wait's gap of `gap_ns`, with its kind when it reached a stall (read
    /// against the usage mark: one system call, late anyway).
    #[inline]
    fn wait_pause(&mut self, gap_ns: u64) -> Pause {
        if gap_ns < super::tick::STALL_NS {
            return Pause::untold(gap_ns);
        }
        let kind = self
            .c
            .probe
            .read()
            .map_or(PauseKind::Untold, |off| off.kind());
        Pause { ns: gap_ns, kind }
    }

    /// Takes a message received at `now` while waiting for the control of
    /// state `seq`: how it settles the tick, or `None` for a late control,
    /// which is discarded.
    #[inline]
    fn take_control(
        &mut self,
        plan: &TickPlan,
        seq: u64,
        now: u64,
        hdr: &StepHeader,
        control: &ControlMsg,
    ) -> Result<Option<Exchange>, Failure> {
        self.seq.observe(hdr.seq);
        if hdr.is_end() {
            let code = EndCode::from_wire(control.end_code).unwrap_or(EndCode::Failed);
            return Ok(Some(Exchange::ControllerEnded(
                code,
                control.end_text_str().to_owned(),
            )));
        }
        if control.state_seq < seq {
            self.c.late_discarded += 1;
            return Ok(None);
        }
        if control.state_seq > seq {
            let e = format!(
                "control.state_seq = {} answers a state never sent (the last was seq {seq})",
                control.state_seq
            );
            return Err((PlantEnding::ProtocolViolation, e));
        }
        if let Err(e) = control.check(control.n, self.m as u32) {
            return Err((PlantEnding::ProtocolViolation, e.to_string()));
        }
        self.hold_control(plan, now, control);
        Ok(Some(Exchange::Continue))
    }

    /// Holds the tick's control, received at `now`, and settles the tick as
    /// on time if that was by its deadline, else as missed.
    #[inline]
    fn hold_control(&mut self, plan: &TickPlan, now: u64, control: &ControlMsg) {
        self.held_u[..self.m].copy_from_slice(&control.u[..self.m]);
        self.held_s = control.s;
        self.taken.take(plan.tick);
        self.c.control_came = true;
        if now <= plan.deadline {
            self.c.streak = 0;
            self.c.prev_status = PREV_ON_TIME;
            self.c.prev_receive_ns = now;
        } else {
            self.miss();
        }
    }

    /// Settles a tick whose wait ended without its control: a miss, unless
    /// the controller is gone.
    fn settle_without_control(&mut self, plan: &TickPlan) -> Result<Exchange, Failure> {
        // No control this tick: a controller that is gone (its
        // process ended, or over Zenoh its link's lease ran out)
        // ends the run rather than leaving the plant ticking alone.
        if !self.controller_alive() {
            let e = format!(
                "the controller is gone: no control for tick {} and it is no longer seen",
                plan.tick
            );
            return Err((PlantEnding::PeerGone, e));
        }
        self.miss();
        Ok(Exchange::Continue)
    }

    /// Counts one more poll at `now` and, once the controller has been
    /// silent for the peer timeout or every `POLLS_PER_PEER_CHECK` polls,
    /// ends the run if it is gone.
    #[inline]
    fn watch_controller(
        &mut self,
        plan: &TickPlan,
        wait: &mut Wait,
        now: u64,
    ) -> Result<(), Failure> {
        wait.polls = wait.polls.wrapping_add(1);
        let silent_for = now - wait.silent_since;
        if silent_for >= wait.peer_timeout || wait.polls.is_multiple_of(POLLS_PER_PEER_CHECK) {
            if !self.controller_alive() {
                let e = format!(
                    "the controller process is gone: nothing from it for {} ms after tick {}",
                    silent_for / 1_000_000,
                    plan.tick
                );
                return Err((PlantEnding::PeerGone, e));
            }
            if silent_for >= wait.peer_timeout {
                wait.silent_since = now;
            }
        }
        Ok(())
    }
}
