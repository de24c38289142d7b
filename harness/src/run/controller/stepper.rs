//! One controller step, part by part with a clock read between parts: the
//! control is published before the updates (docs/model.md §2.6). Between the
//! state's receipt and the control's publication nothing runs but the
//! controller's work and `CLOCK_MONOTONIC` reads (a vDSO call, no system
//! call); only a span that passed the stall threshold is read against the
//! usage mark afterwards, so that time the process did not run is told apart
//! from time it spent computing.

use controller::{AdaptiveControl, Controller};
use mannhil_sdk::usage::{Pause, PauseKind, UsageProbe};

use super::receiver::Received;
use crate::clock::now_ns;
use crate::run::error::LoopError;
use crate::run::latency::Row;
use crate::run::offer::InputClamp;
use crate::transport::ControllerEndpoint;
use crate::transport::wire::{ControlMsg, MAX_STATE};

/// How many clock reads the receipt → publish span holds: the receipt, one
/// after each of its four timed parts, and the publication's stamp.
pub const SPAN_CLOCK_READS: u32 = 6;

/// The timings of one step, ns.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepTimes {
    /// When `u_k` was published.
    pub published_ns: u64,
    /// State received → `u_k` published.
    pub compute: u64,
    /// `compute` less the time its thread was measured off the CPU in it (an
    /// upper bound of its CPU time: only a span that reached the stall
    /// threshold is measured).
    pub compute_cpu: u64,
    /// Receipt → the step's start: the state's checks and its command.
    pub receipt_checks: u64,
    /// Hedging and the tracking error (§2.1, §2.5).
    pub hedge_observe: u64,
    /// Memory Read (§2.3).
    pub mem_read: u64,
    /// §2.2, §2.4 and §2.6–2.7: the hidden layer, the output and `u_k`.
    pub forward: u64,
    /// Loaning, filling and stamping the control message.
    pub publish: u64,
    /// Memory Write (§2.8).
    pub mem_write: u64,
    /// The `Ŵ, V̂` updates and the reference model (§2.8).
    pub nn_grad: u64,
    /// State received → all updates done.
    pub step_total: u64,
    /// Wall time from the state's receipt to the step's end that its thread
    /// was measured not on the CPU.
    pub off_cpu: u64,
    /// Why it was off the CPU (the kind of the longer of the two reads).
    pub off_kind: PauseKind,
    /// The kind of the pause that ended with the state's poll, read after
    /// the publish when the receiver left it pending.
    pub gap_kind: Option<PauseKind>,
    /// When the step ended.
    pub end_ns: u64,
}

impl StepTimes {
    /// Wall time from the state's receipt to `u_k`'s publication that the
    /// thread was not on the CPU: the part of this tick's lateness the
    /// controller's compute did not cause.
    pub fn compute_off_cpu(&self) -> Pause {
        Pause {
            ns: self.compute.saturating_sub(self.compute_cpu),
            kind: self.off_kind,
        }
    }

    /// The step's whole time off the CPU as a pause.
    pub fn off_cpu_pause(&self) -> Pause {
        Pause {
            ns: self.off_cpu,
            kind: self.off_kind,
        }
    }

    /// The latency rows this step times, with their values.
    pub fn rows(&self) -> [(Row, u64); 10] {
        [
            (Row::Compute, self.compute),
            (Row::ComputeCpu, self.compute_cpu),
            (Row::ReceiptChecks, self.receipt_checks),
            (Row::HedgeObserve, self.hedge_observe),
            (Row::MemRead, self.mem_read),
            (Row::Forward, self.forward),
            (Row::Publish, self.publish),
            (Row::MemWrite, self.mem_write),
            (Row::NnGrad, self.nn_grad),
            (Row::StepTotal, self.step_total),
        ]
    }
}

/// Off-CPU time of a span of `wall_ns` that ended now, by the usage probe,
/// when the span reached `stall_ns` (else 0: a shorter one hides no stall).
/// The controller's own code never blocks, so a voluntary switch is a stop
/// (`SIGSTOP`) and counts as a pause like any other.
#[inline]
fn off_cpu_if_slow(probe: &mut UsageProbe, wall_ns: u64, stall_ns: u64) -> Pause {
    if wall_ns < stall_ns {
        return Pause::default();
    }
    probe.read().map_or(Pause::default(), |off| Pause {
        ns: off.ns.min(wall_ns),
        kind: off.kind(),
    })
}

/// Runs one step for the state in `r` and publishes `u_k` as soon as it is
/// ready (clamped to the plant's input limits), carrying the previous
/// step's part timings; `x_ref` receives the reference state at the start
/// of the tick. A span of at least `stall_ns` is read against `probe`.
pub fn timed_step(
    controller: &mut Controller,
    endpoint: &mut ControllerEndpoint,
    r: &Received,
    clamp: &InputClamp,
    previous: &StepTimes,
    x_ref: &mut [f64; MAX_STATE],
    (probe, stall_ns, kind_pending): (&mut UsageProbe, u64, bool),
) -> Result<StepTimes, LoopError> {
    let (n, m) = (controller.n(), controller.m());
    let t0 = now_ns();
    controller.hedge(&r.msg.u_applied[..m]);
    x_ref[..n].copy_from_slice(controller.x_ref());
    controller.observe(&r.msg.x[..n], r.s);
    let t1 = now_ns();
    controller.memory_read();
    let t2 = now_ns();
    controller.control();
    let t3 = now_ns();
    let (u, u_ad) = (controller.u(), controller.u_ad());
    let published = endpoint.publish_control(|_, c| {
        fill_control(c, r, previous, clamp, (u, u_ad), &x_ref[..n], m);
    })?;
    let compute = published.publish_ns.saturating_sub(r.received_ns);
    let compute_off = off_cpu_if_slow(probe, compute, stall_ns);
    // A slow compute's read covers the pause before it too.
    let gap_kind = kind_pending.then(|| match compute >= stall_ns {
        true => compute_off.kind,
        false => probe.read().map_or(PauseKind::Untold, |off| off.kind()),
    });
    let t4 = now_ns();
    controller.memory_write();
    let t5 = now_ns();
    controller.nn_update();
    let t6 = now_ns();
    let updates_off = off_cpu_if_slow(probe, t6 - t4, stall_ns);
    Ok(StepTimes {
        published_ns: published.publish_ns,
        compute,
        compute_cpu: compute - compute_off.ns,
        receipt_checks: t0.saturating_sub(r.received_ns),
        hedge_observe: t1 - t0,
        mem_read: t2 - t1,
        forward: t3 - t2,
        publish: published.publish_ns.saturating_sub(t3),
        mem_write: t5 - t4,
        nn_grad: t6 - t5,
        step_total: t6 - r.received_ns,
        off_cpu: compute_off.ns + updates_off.ns,
        off_kind: compute_off.longer(updates_off).kind,
        gap_kind,
        end_ns: t6,
    })
}

/// Fills the control `c` answering the state `r`: its stamps echoed, the
/// previous step's part timings, and the `m` inputs `u` (clamped to the
/// plant's input limits) and `u_ad` with the reference state `x_ref`.
#[inline]
fn fill_control(
    c: &mut ControlMsg,
    r: &Received,
    previous: &StepTimes,
    clamp: &InputClamp,
    (u, u_ad): (&[f64], &[f64]),
    x_ref: &[f64],
    m: usize,
) {
    let n = x_ref.len();
    c.state_seq = r.hdr.seq;
    c.state_publish_ns = r.hdr.publish_ns;
    c.state_receive_ns = r.received_ns;
    c.prev_step_total_ns = previous.step_total;
    c.prev_mem_read_ns = previous.mem_read;
    c.prev_forward_ns = previous.hedge_observe + previous.forward;
    c.prev_mem_write_ns = previous.mem_write;
    c.prev_nn_grad_ns = previous.nn_grad;
    c.n = n as u32;
    c.m = m as u32;
    c.s = r.s;
    c.states_lost = r.states_lost;
    for (i, (wire, &u)) in c.u[..m].iter_mut().zip(u).enumerate() {
        *wire = clamp.apply(i, u);
    }
    c.u_ad[..m].copy_from_slice(u_ad);
    c.x_ref[..n].copy_from_slice(x_ref);
}
