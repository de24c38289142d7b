//! The controller's end of the recording stream: after each step, once the
//! control is out, the settled misses and the step itself go to the parent as
//! [`TickRecord`]s, loaned and written in place. Nothing here allocates, and
//! a record that cannot be sent only leaves a gap in the sequence numbers,
//! which the parent counts; the loop never fails or waits for the recording
//! in real time.

use iceoryx2::node::Node;
use iceoryx2::prelude::ipc;

use super::record::{
    KIND_SETTLED, KIND_STEP, TickPublisher, TickRecord, TickService, create_node, open_publisher,
    open_ticks_service,
};
use super::rows::TickTiming;
use crate::config::ClockMode;
use crate::run::controller::accounting::TickAccounts;
use crate::run::controller::receiver::Received;
use crate::transport::RunId;

/// Misses the controller keeps until it has sent them (its miss log's
/// reservation): a longer burst of unseen ticks leaves its excess out of
/// `misses.csv`, counted as `recording.misses_unrecorded`.
pub const MISS_BATCH: usize = 4096;
/// The misses sent after one step at most (each is a publish of about a µs).
pub const MISSES_PER_STEP: usize = 8;

/// What a step adds to its record beyond the received state.
pub struct StepValues<'a> {
    /// The tick's reference state.
    pub x_ref: &'a [f64],
    /// The control sent.
    pub u: &'a [f64],
    /// Its adaptive part.
    pub u_ad: &'a [f64],
    /// The timing row.
    pub timing: &'a TickTiming,
}

/// The publisher of `mannhil/<run_id>/ticks`, with the round trip that
/// waits for the next record.
pub struct TickStream {
    publisher: TickPublisher,
    _service: TickService,
    offer: Option<crate::transport::OfferRelay>,
    _node: Node<ipc::Service>,
    seq: u64,
    round_trip: Option<(u64, u32)>,
}

impl TickStream {
    /// Opens the stream of run `run_id`; `clock` chooses what a full buffer does.
    pub fn open(run_id: RunId, clock: ClockMode) -> anyhow::Result<TickStream> {
        let node = create_node(&format!("mannhil-controller-rec-{run_id}"))?;
        let service = open_ticks_service(&node, run_id)?;
        let publisher = open_publisher(&service, clock)?;
        Ok(TickStream {
            publisher,
            _service: service,
            offer: None,
            _node: node,
            seq: 0,
            round_trip: None,
        })
    }

    /// Hands the parent the offer of a plant that came over Zenoh (the
    /// parent watches only this host's `hello`), so that its recording names
    /// the extra signals; kept for the run.
    pub fn relay_offer(
        &mut self,
        run_id: RunId,
        offer: &crate::transport::Hello,
    ) -> anyhow::Result<()> {
        let relay = crate::transport::OfferRelay::open(&self._node, run_id)?;
        relay.send(offer)?;
        self.offer = Some(relay);
        Ok(())
    }

    /// Records sent or tried so far.
    pub fn sent(&self) -> u64 {
        self.seq
    }

    /// The round trip of tick `tick` became known; it rides on the next record.
    pub fn round_trip(&mut self, tick: u64, ns: u64) {
        self.round_trip = Some((tick, super::rows::sat32(ns)));
    }

    /// Publishes at most `max` of the misses settled and not yet sent (the
    /// loop passes [`MISSES_PER_STEP`], so that the burst of misses a stall
    /// settles at once is sent over the next ticks instead of delaying the
    /// states queued behind the stall; at the end, all).
    pub fn misses(&mut self, accounts: &mut TickAccounts, max: usize) {
        let total = accounts.misses();
        for event in accounts.drain_miss_log(max) {
            self.publish(|rec| {
                rec.set_miss(&event);
                rec.misses_total = total;
            });
        }
    }

    /// Publishes step `r` with `v`; `misses_total` as [`TickAccounts::misses`].
    pub fn step(&mut self, r: &Received, v: &StepValues<'_>, misses_total: u64) {
        let (n, m) = (v.x_ref.len(), v.u.len());
        self.publish(|rec| {
            rec.kind = KIND_STEP;
            rec.n = n as u32;
            rec.m = m as u32;
            rec.misses_total = misses_total;
            rec.set_timing(v.timing);
            rec.t = r.msg.t;
            rec.s = r.s;
            rec.received_ns = r.received_ns;
            rec.f = r.msg.f[0];
            rec.x[..n].copy_from_slice(&r.msg.x[..n]);
            rec.x_ref[..n].copy_from_slice(v.x_ref);
            rec.u[..m].copy_from_slice(v.u);
            rec.u_ad[..m].copy_from_slice(v.u_ad);
            rec.n_extra = r.n_extra as u64;
            rec.extra = r.msg.extra;
        });
    }

    /// At the run's end: the last settled round trip, if no record took it.
    pub fn settled(&mut self, misses_total: u64) {
        if self.round_trip.is_some() {
            self.publish(|rec| {
                rec.kind = KIND_SETTLED;
                rec.misses_total = misses_total;
            });
        }
    }

    /// Loans, fills (zeroed first, then seq and round trip) and sends one
    /// record; any failure only skips its sequence number.
    fn publish(&mut self, fill: impl FnOnce(&mut TickRecord)) {
        let seq = self.seq;
        self.seq += 1;
        let Ok(sample) = self.publisher.loan_uninit() else {
            return;
        };
        let mut sample = sample.write_payload(TickRecord::default());
        let rec = sample.payload_mut();
        fill(rec);
        rec.seq = seq;
        if let Some((tick, ns)) = self.round_trip.take() {
            rec.rt_tick = tick;
            rec.rt_ns = ns;
        }
        let _ = sample.send();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::alloc_count::allocations_in;
    use crate::run::controller::monitor::DeadlineMonitor;
    use crate::run::recording::record::{KIND_STEP, STREAM_BUFFER};
    use crate::transport::SeqClass;

    #[test]
    fn publishing_allocates_only_the_loan_and_a_full_buffer_only_skips_seqs() {
        let run_id = RunId::generate();
        let node = create_node(&format!("mannhil-test-rec-{run_id}")).unwrap();
        let service = open_ticks_service(&node, run_id).unwrap();
        let subscriber = service
            .subscriber_builder()
            .buffer_size(STREAM_BUFFER)
            .create()
            .unwrap();
        let mut stream = TickStream::open(run_id, ClockMode::Realtime).unwrap();
        let mut accounts = TickAccounts::new(DeadlineMonitor::new(1, 1).with_miss_log(MISS_BATCH));
        let r = Received {
            hdr: Default::default(),
            msg: Default::default(),
            received_ns: 0,
            wait_gap: Default::default(),
            class: SeqClass::InOrder,
            s: 0.0,
            states_lost: 0,
            n_extra: 0,
            warm_step_ns: 0,
        };
        let timing = TickTiming::default();
        let (x_ref, u) = ([0.5; 3], [0.25]);
        let values = StepValues {
            x_ref: &x_ref,
            u: &u,
            u_ad: &u,
            timing: &timing,
        };
        stream.step(&r, &values, 0);
        let allocations = allocations_in(|| {
            for tick in 1..2 * STREAM_BUFFER as u64 {
                stream.round_trip(tick - 1, 1000);
                stream.misses(&mut accounts, usize::MAX);
                stream.step(&r, &values, 0);
            }
        });
        // iceoryx2 0.10's `loan_uninit` boxes one `Rc` per loan (as the sdk's
        // transport test states); the stream itself allocates nothing.
        assert_eq!(
            allocations,
            2 * STREAM_BUFFER - 1,
            "allocations beyond one per loan"
        );
        let mut received = 0;
        while let Ok(Some(sample)) = subscriber.receive() {
            assert_eq!(sample.payload().kind, KIND_STEP);
            assert_eq!(sample.payload().x_ref[..3], x_ref);
            received += 1;
        }
        assert_eq!(received, STREAM_BUFFER, "a full buffer drops, never blocks");
        assert_eq!(stream.sent(), 2 * STREAM_BUFFER as u64);
    }
}
