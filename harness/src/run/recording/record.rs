//! The recording stream of a real-time run (docs/files.md `recording.mcap`):
//! the controller publishes one fixed-size [`TickRecord`] per step and per
//! settled miss on the iceoryx2 service `mannhil/<run_id>/ticks`, after the
//! control is out; the parent drains it to disk while the run runs
//! ([`super::sink`]). Every record has a sequence number, so records the
//! parent was too slow for are counted, never hidden.

use std::time::Duration;

use anyhow::Context;
use iceoryx2::node::Node;
use iceoryx2::port::backpressure_strategy::BackpressureStrategy;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::{
    NodeBuilder, NodeName, ServiceName, SignalHandlingMode, ZeroCopySend, ipc,
};
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::rows::TickTiming;
use crate::config::ClockMode;
use crate::run::controller::monitor::{MissCause, MissEvent};
use crate::transport::RunId;
use crate::transport::services::SERVICE_PREFIX;
use crate::transport::wire::{MAX_EXTRA, MAX_INPUT, MAX_STATE};
use mannhil_sdk::usage::PauseKind;

/// Records the parent's subscriber holds: 1.6 s at 10 kHz, against a drain
/// every 10 ms (docs/files.md); about 8 MB of shared memory.
pub const STREAM_BUFFER: usize = 16_384;

/// [`TickRecord::kind`]: a step (trajectory row and timing row).
pub const KIND_STEP: u32 = 0;
/// [`TickRecord::kind`]: a settled miss.
pub const KIND_MISS: u32 = 1;
/// [`TickRecord::kind`]: only the settled round trip (the run's last tick).
pub const KIND_SETTLED: u32 = 2;

/// In lockstep the controller waits this long for the parent to make room
/// before a record is dropped (real time never waits: the record is dropped).
const LOCKSTEP_PATIENCE: Duration = Duration::from_secs(2);

/// One record of the stream; which fields hold data depends on `kind`.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("mannhil::TickRecord")]
#[repr(C)]
pub struct TickRecord {
    /// Per-run sequence number, +1 per record: a gap is records lost.
    pub seq: u64,
    /// [`KIND_STEP`], [`KIND_MISS`] or [`KIND_SETTLED`].
    pub kind: u32,
    /// Valid entries of `x`, `x_ref`.
    pub n: u32,
    /// Valid entries of `u`, `u_ad`.
    pub m: u32,
    /// Miss: the kind of the stall that explains it, as 1 + its index in
    /// [`PauseKind::ALL`]; 0: none does.
    pub stall: u32,
    /// The step's (or the missed) tick.
    pub tick: u64,
    /// Misses the controller has settled so far, this record's included.
    pub misses_total: u64,
    /// The tick whose round trip `rt_ns` is (the previous one).
    pub rt_tick: u64,
    /// That round trip, ns; 0 when none became known with this record.
    pub rt_ns: u32,
    /// Miss: the cause's index in [`MissCause::ALL`].
    pub cause: u32,
    /// Step: time `t_k`, s.
    pub t: f64,
    /// Step: command `s_k`.
    pub s: f64,
    /// Step: true uncertainty `f_t(x_k)`.
    pub f: f64,
    /// Step: plant state.
    pub x: [f64; MAX_STATE],
    /// Step: reference-model state.
    pub x_ref: [f64; MAX_STATE],
    /// Step: control sent.
    pub u: [f64; MAX_INPUT],
    /// Step: its adaptive part.
    pub u_ad: [f64; MAX_INPUT],
    /// Step: its timing row (`round_trip` 0: it becomes known a tick later).
    pub timing: TickTiming,
    /// Miss: lateness, wake lateness, state delivery, compute, max gap (ns).
    pub miss: [u64; 5],
    /// Step: when the controller received the state (`CLOCK_MONOTONIC` of
    /// this host, ns): the phase the parent keeps its writing out of.
    pub received_ns: u64,
    /// Step: valid entries of `extra`.
    pub n_extra: u64,
    /// Step: the plant's extra signals (named in its offer).
    pub extra: [f64; MAX_EXTRA],
}

impl TickRecord {
    /// A step's timing row as `ticks.csv` holds it (round trip unknown yet).
    pub fn timing_row(&self) -> TickTiming {
        TickTiming {
            round_trip: 0,
            ..self.timing
        }
    }

    /// Stores a timing row.
    pub fn set_timing(&mut self, t: &TickTiming) {
        self.tick = t.tick;
        self.timing = *t;
    }

    /// Stores a settled miss.
    pub fn set_miss(&mut self, e: &MissEvent) {
        self.kind = KIND_MISS;
        self.tick = e.tick;
        self.cause = MissCause::ALL
            .iter()
            .position(|c| *c == e.cause)
            .unwrap_or(0) as u32;
        self.stall = e.stall.map_or(0, |k| {
            1 + PauseKind::ALL.iter().position(|x| *x == k).unwrap_or(0) as u32
        });
        self.miss = [
            e.late_ns,
            e.wake_late_ns,
            e.state_ns,
            e.compute_ns,
            e.max_gap_ns,
        ];
    }

    /// The settled miss a [`KIND_MISS`] record holds.
    pub fn miss_event(&self) -> MissEvent {
        let [late_ns, wake_late_ns, state_ns, compute_ns, max_gap_ns] = self.miss;
        MissEvent {
            tick: self.tick,
            cause: MissCause::ALL[(self.cause as usize).min(MissCause::ALL.len() - 1)],
            stall: (self.stall as usize)
                .checked_sub(1)
                .and_then(|i| PauseKind::ALL.get(i).copied()),
            late_ns,
            wake_late_ns,
            state_ns,
            compute_ns,
            max_gap_ns,
        }
    }
}

/// The stream's service.
pub type TickService = PortFactory<ipc::Service, TickRecord, ()>;
/// The controller's end.
pub type TickPublisher = Publisher<ipc::Service, TickRecord, ()>;
/// The parent's end.
pub type TickSubscriber = Subscriber<ipc::Service, TickRecord, ()>;

/// An iceoryx2 node named `name` for the stream, leaving signals to the harness.
pub fn create_node(name: &str) -> anyhow::Result<Node<ipc::Service>> {
    let node_name = NodeName::new(name).with_context(|| format!("node name {name}"))?;
    NodeBuilder::new()
        .name(&node_name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .with_context(|| format!("creating the iceoryx2 node {name}"))
}

/// `mannhil/<run_id>/ticks`.
pub fn ticks_service_name(run_id: RunId) -> String {
    format!("{SERVICE_PREFIX}/{run_id}/ticks")
}

/// Opens or creates the stream's service on `node`: one publisher, one
/// subscriber with up to [`STREAM_BUFFER`] records, no overflow (a full
/// buffer is the publisher's to handle, see [`open_publisher`]).
pub fn open_ticks_service(node: &Node<ipc::Service>, run_id: RunId) -> anyhow::Result<TickService> {
    let name = ticks_service_name(run_id);
    let service_name = ServiceName::new(&name).with_context(|| format!("service name {name}"))?;
    node.service_builder(&service_name)
        .publish_subscribe::<TickRecord>()
        .subscriber_max_buffer_size(STREAM_BUFFER)
        .enable_safe_overflow(false)
        .history_size(0)
        .max_publishers(1)
        .max_subscribers(1)
        .open_or_create()
        .with_context(|| format!("opening the iceoryx2 service {name}"))
}

/// The controller's publisher: in real time a record the parent has no room
/// for is dropped at once (the loop never waits on the recording; the seq gap
/// counts it); in lockstep the loop waits up to [`LOCKSTEP_PATIENCE`].
pub fn open_publisher(service: &TickService, clock: ClockMode) -> anyhow::Result<TickPublisher> {
    let builder = service.publisher_builder().max_loaned_samples(1);
    let builder = match clock {
        ClockMode::Realtime => builder.backpressure_strategy(BackpressureStrategy::DiscardData),
        ClockMode::Lockstep => builder
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .set_backpressure_handler(|info: &BackpressureInfo| {
                if info.elapsed_time < LOCKSTEP_PATIENCE {
                    BackpressureAction::Retry
                } else {
                    BackpressureAction::DiscardData
                }
            }),
    };
    builder
        .create()
        .context("creating the publisher of the recording stream")
}
