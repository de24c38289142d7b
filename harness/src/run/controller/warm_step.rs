//! Keeping the step warm: a step right after a long wait runs cold, its
//! code, branch history and page mappings gone from the core's caches
//! (`cargo bench -p harness --bench cold_step`: MANN N=4 0.22 µs back to
//! back, 1.2–2.9 µs after 1 ms of spinning, on this VM). So in each wait's
//! slack, shortly before the next state is due, a shadow copy of the
//! controller runs one whole step on the last state, and the controller's
//! own weights are read. Nothing the shadow computes reaches the plant or
//! the real controller.

use controller::{AdaptiveControl, Controller};

use super::receiver::Received;
use crate::clock::now_ns;
use crate::transport::StepHeader;
use crate::transport::wire::StateMsg;

/// How long before the next state is due the warm step starts, on top of
/// twice its typical length, ns.
pub const WARM_LEAD_NS: u64 = 5_000;

/// A shadow of the controller and the last state, stepped in the wait's slack.
pub struct WarmStep {
    shadow: Controller,
    /// The last state's header and message (its `x` as the controller saw
    /// it) and its command.
    last: (StepHeader, StateMsg, f64),
    /// The last warm step's length, ns (0 before the first).
    pub last_ns: u64,
    /// What a warm step takes: follows a shorter one at once and a
    /// longer one at most twice as far per step, so one stall barely moves it.
    typical_ns: u64,
    /// How much longer than twice the typical length the last step took,
    /// ns: time the loop did not run, since the work is the same each time.
    pub excess_ns: u64,
}

impl WarmStep {
    /// A shadow of `controller` as it is now (one clone, at the start).
    pub fn new(controller: &Controller) -> WarmStep {
        WarmStep {
            shadow: controller.clone(),
            last: Default::default(),
            last_ns: 0,
            typical_ns: 0,
            excess_ns: 0,
        }
    }

    /// Keeps `r`'s state, input and command for the next warm step.
    #[inline]
    pub fn remember(&mut self, r: &Received) {
        self.last = (r.hdr, r.msg, r.s);
    }

    /// How long before the next state is due a warm step should start:
    /// [`WARM_LEAD_NS`] and twice the typical step, ns.
    pub fn lead_ns(&self) -> u64 {
        WARM_LEAD_NS + 2 * self.typical_ns
    }

    /// The last state's header and message.
    pub fn last_state(&self) -> (&StepHeader, &StateMsg) {
        (&self.last.0, &self.last.1)
    }

    /// One whole step of the shadow on the last state, in the order the loop
    /// steps (docs/model.md §2), and a read of every weight of `controller`;
    /// its length is kept in [`WarmStep::last_ns`]. A shadow whose control is
    /// no longer finite is cloned from `controller` again.
    #[inline(never)]
    pub fn step(&mut self, controller: &Controller) {
        let t0 = now_ns();
        let (n, m) = (self.shadow.n(), self.shadow.m());
        let (shadow, (_, msg, s)) = (&mut self.shadow, &self.last);
        shadow.hedge(&msg.u_applied[..m]);
        shadow.observe(&msg.x[..n], *s);
        shadow.memory_read();
        shadow.control();
        shadow.memory_write();
        shadow.nn_update();
        if !shadow.u().iter().all(|u| u.is_finite()) {
            // Fed states it does not control, the shadow may drift away;
            // it starts again from the controller (one clone, in the slack).
            *shadow = controller.clone();
        }
        core::hint::black_box(touch(controller));
        self.note_length(now_ns() - t0);
    }

    /// Keeps a step's length `ns`: the last, the typical and the excess.
    fn note_length(&mut self, ns: u64) {
        let typical = self.typical_ns;
        self.excess_ns = if typical == 0 {
            0
        } else {
            ns.saturating_sub(2 * typical)
        };
        self.typical_ns = if typical == 0 {
            ns
        } else {
            ns.min(2 * typical)
        };
        self.last_ns = ns;
    }
}

/// The sum of every weight and of the reference state of `controller`: a
/// read that brings them into the cache.
fn touch(controller: &Controller) -> f64 {
    let w = controller.weights();
    let parts = [
        w.v.as_slice(),
        w.b_v.as_slice(),
        w.w.as_slice(),
        w.b_w.as_slice(),
        w.mu.as_slice(),
        controller.x_ref(),
    ];
    parts.iter().flat_map(|p| p.iter()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ScenarioConfig;
    use crate::run::alloc_count::allocations_in;
    use crate::scenario::Scenario;
    use crate::transport::SeqClass;

    fn received(x: [f64; 3], s: f64) -> Received {
        let mut msg = StateMsg::default();
        (msg.n, msg.m) = (3, 1);
        msg.x[..3].copy_from_slice(&x);
        Received {
            hdr: Default::default(),
            msg,
            received_ns: 0,
            wait_gap: Default::default(),
            class: SeqClass::InOrder,
            s,
            states_lost: 0,
            n_extra: 0,
            warm_step_ns: 0,
        }
    }

    /// A warm step that took far longer than the ones before it did not run
    /// for the excess, and the one long step hardly moves the lead.
    #[test]
    fn one_long_warm_step_is_its_excess_over_twice_the_typical_length() {
        let config = ScenarioConfig::default();
        let mut warm = WarmStep::new(&Scenario::build(&config).unwrap().controller);
        for ns in [6_000, 4_000, 5_000] {
            warm.note_length(ns);
            assert_eq!(warm.excess_ns, 0, "{ns} is within twice the typical");
        }
        assert_eq!(warm.lead_ns(), WARM_LEAD_NS + 10_000, "typical: 5 µs");
        warm.note_length(3_700_000);
        assert_eq!(warm.excess_ns, 3_700_000 - 10_000);
        assert_eq!(warm.lead_ns(), WARM_LEAD_NS + 20_000, "typical: 10 µs");
        warm.note_length(4_000);
        assert_eq!((warm.excess_ns, warm.lead_ns()), (0, WARM_LEAD_NS + 8_000));
    }

    /// A controller stepped with warm steps in between computes bit for bit
    /// what one stepped alone does, and the warm steps allocate nothing.
    #[test]
    fn a_warm_step_changes_nothing_the_controller_computes_and_allocates_nothing() {
        let config = ScenarioConfig::default();
        let mut alone = Scenario::build(&config).unwrap().controller;
        let mut warmed = alone.clone();
        let mut warm = WarmStep::new(&warmed);
        let initial = warmed.weights().clone();
        let mut allocations = 0;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let r = received([0.01 * t.sin(), 0.02 * t.cos(), 0.001 * k as f64], 0.05);
            allocations += allocations_in(|| warm.step(&warmed));
            let u_warmed = warmed.step(&r.msg.x[..3], r.s)[0];
            assert_eq!(
                u_warmed.to_bits(),
                alone.step(&r.msg.x[..3], r.s)[0].to_bits()
            );
            warm.remember(&r);
        }
        assert_eq!(warmed.weights(), alone.weights());
        assert_eq!(allocations, 0, "a warm step allocates nothing");
        assert_ne!(warm.shadow.weights(), &initial, "the shadow did learn");
        assert!(warm.last_ns > 0, "each warm step is timed");
    }
}
