//! One tick's exchange: publish the state, wait for its control until the
//! deadline (discarding late ones, watching that the controller lives), and
//! settle the tick as on time or missed.

use std::sync::atomic::Ordering;

use super::report::PlantEnding;
use super::tick::{Exchange, POLLS_PER_PEER_CHECK, TickLoop, TickPlan};
use crate::clock::now_ns;
use crate::transport::WaitMode;
use crate::transport::wire::{EndCode, PREV_ON_TIME};

impl TickLoop<'_> {
    /// Publishes the state of the planned tick and waits for its control
    /// until `wait_until`; it counts as on time if it came by `deadline`.
    pub(super) fn exchange(&mut self, plan: TickPlan) -> Result<Exchange, (PlantEnding, String)> {
        let seq = self
            .publish(plan.tick, plan.tick_ns, plan.wake_ns, None)
            .map_err(|e| (PlantEnding::TransportFailed, e))?;
        // The state just sent reported the pauses of the waits since the last
        // control came: after ticks without one (the controller away, its
        // states perhaps lost in the ring) those of all of them.
        if self.c.control_came {
            self.c.tick_gap_ns = 0;
        }
        self.c.control_came = false;
        self.c.catching_up = false;
        let peer_timeout = self.params.peer_timeout_ns;
        // The wait is timed from the wake-up, so a pause while publishing
        // counts: the publish is a copy of a few hundred bytes into shared
        // memory, two orders of magnitude below a stall.
        let mut last = plan.wake_ns.min(now_ns());
        let mut silent_since = now_ns();
        let mut polls = 0u32;
        let transport =
            |e: crate::transport::ReceiveError| (PlantEnding::TransportFailed, e.to_string());
        loop {
            let received = match self.endpoint.wait_mode() {
                WaitMode::Poll => self.endpoint.try_receive_control().map_err(transport)?,
                WaitMode::Event => self
                    .endpoint
                    .wait_control(plan.wait_until.min(last + peer_timeout))
                    .map_err(transport)?,
            };
            let now = now_ns();
            // Between two polls the loop either ran or was kept from its
            // CPU; a blocking wait is neither, and is no evidence of a stall
            // (it would excuse every late control over Zenoh).
            let gap = match self.endpoint.wait_mode() {
                WaitMode::Poll => now - last,
                WaitMode::Event => 0,
            };
            last = now;
            self.c.tick_gap_ns = self.c.tick_gap_ns.max(gap);
            self.c.max_gap_ns = self.c.max_gap_ns.max(gap);
            if let Some((hdr, control)) = received {
                self.seq.observe(hdr.seq);
                if hdr.is_end() {
                    let code = EndCode::from_wire(control.end_code).unwrap_or(EndCode::Failed);
                    return Ok(Exchange::ControllerEnded(
                        code,
                        control.end_text_str().to_owned(),
                    ));
                }
                if control.state_seq < seq {
                    self.c.late_discarded += 1;
                    continue;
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
                self.held_u[..self.m].copy_from_slice(&control.u[..self.m]);
                self.held_s = control.s;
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
                return Ok(Exchange::Continue);
            }
            polls = polls.wrapping_add(1);
            if now - silent_since >= peer_timeout || polls.is_multiple_of(POLLS_PER_PEER_CHECK) {
                if !self.controller_alive() {
                    let e = format!(
                        "the controller process is gone: nothing from it for {} ms after tick {}",
                        (now - silent_since) / 1_000_000,
                        plan.tick
                    );
                    return Err((PlantEnding::PeerGone, e));
                }
                if now - silent_since >= peer_timeout {
                    silent_since = now;
                }
            }
            if self.runner.stop.load(Ordering::Relaxed) {
                return Err((PlantEnding::Interrupted, crate::signals::interrupted()));
            }
            core::hint::spin_loop();
        }
    }
}
