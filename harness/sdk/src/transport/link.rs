//! The machinery both endpoints share: one outbound and one inbound step
//! service, the optional event pair, sequence numbering and the peer watch.

use core::time::Duration;

use iceoryx2::node::Node;
use iceoryx2::prelude::ipc;

use super::error::{OpenError, ReceiveError, SendError};
use super::peer::{PeerStatus, PeerWatch};
use super::services::{
    EventListener, EventNotifier, EventService, StepLoan, StepPublisher, StepService,
    StepSubscriber, Wire, open_event, open_step,
};
use super::wire::{PROTOCOL_VERSION, StepHeader};
use crate::clock::now_ns;

/// How a receiver waits for the next message (`run.wait` in a config; it
/// prints as the config spells it).
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    strum::Display,
    strum::VariantArray,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum WaitMode {
    /// Busy-spin on the subscriber (lowest latency, burns the core).
    #[default]
    Poll,
    /// Block on an iceoryx2 listener that the sender notifies after each
    /// publish (frees the core, costs a cross-core wake-up). Both peers must
    /// use the same mode.
    Event,
}

/// Spins between two clock reads while polling for a message.
const POLLS_PER_CLOCK_READ: u32 = 16;

/// What a publish did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Published {
    /// The sequence number the message was sent with.
    pub seq: u64,
    /// `CLOCK_MONOTONIC` time just before it was sent.
    pub publish_ns: u64,
}

/// Stamps what the link owns in a header `fill` wrote (protocol version,
/// run id, seq) and the publish time, now; returns that time.
pub(crate) fn stamp_header(header: &mut StepHeader, run_id: u64, seq: u64) -> u64 {
    header.protocol_version = PROTOCOL_VERSION;
    header.run_id = run_id;
    header.seq = seq;
    header.publish_ns = now_ns();
    header.publish_ns
}

/// Names of one direction: the step service and its event service.
pub(crate) struct Direction<'a> {
    pub(crate) leaf: &'static str,
    pub(crate) event_leaf: &'static str,
    pub(crate) step: &'a str,
    pub(crate) event: &'a str,
}

/// The event pair of event mode: the notifier the sender rings after each
/// publish and the listener the receiver blocks on.
struct Events {
    notifier: EventNotifier,
    listener: EventListener,
}

impl Events {
    /// Opens the event services of both directions on `node` and the pair's
    /// ports on them; returns the pair and the services, to be kept open.
    fn open(
        node: &Node<ipc::Service>,
        out: &Direction<'_>,
        inbound: &Direction<'_>,
    ) -> Result<(Events, Vec<EventService>), OpenError> {
        let out_events = open_event(node, out.event)?;
        let in_events = open_event(node, inbound.event)?;
        let notifier =
            out_events
                .notifier_builder()
                .create()
                .map_err(|source| OpenError::Notifier {
                    name: out.event.to_owned(),
                    source,
                })?;
        let listener =
            in_events
                .listener_builder()
                .create()
                .map_err(|source| OpenError::Listener {
                    name: inbound.event.to_owned(),
                    source,
                })?;
        Ok((Events { notifier, listener }, vec![out_events, in_events]))
    }
}

/// The publisher on the outbound step service `name` (one sample on loan at
/// a time).
fn create_publisher<T: Wire>(
    service: &StepService<T>,
    name: &str,
) -> Result<StepPublisher<T>, OpenError> {
    service
        .publisher_builder()
        .max_loaned_samples(1)
        .create()
        .map_err(|source| OpenError::Publisher {
            name: name.to_owned(),
            source,
        })
}

/// The subscriber on the inbound step service `name`.
fn create_subscriber<T: Wire>(
    service: &StepService<T>,
    name: &str,
) -> Result<StepSubscriber<T>, OpenError> {
    service
        .subscriber_builder()
        .create()
        .map_err(|source| OpenError::Subscriber {
            name: name.to_owned(),
            source,
        })
}

/// A bidirectional step link sending `Out` and receiving `In`.
pub(crate) struct Link<Out: Wire, In: Wire> {
    /// The sample the next message goes into, loaned after the previous
    /// send so that the loan is not in the next message's span (dropped
    /// before the publisher it came from).
    spare: Option<StepLoan<Out>>,
    run_id: u64,
    next_seq: u64,
    out_leaf: &'static str,
    out_event_leaf: &'static str,
    in_leaf: &'static str,
    in_event_leaf: &'static str,
    publisher: StepPublisher<Out>,
    subscriber: StepSubscriber<In>,
    events: Option<Events>,
    peer: PeerWatch,
    _out_service: StepService<Out>,
    in_service: StepService<In>,
    _event_services: Vec<EventService>,
    node: Node<ipc::Service>,
}

impl<Out, In> Link<Out, In>
where
    Out: Wire + Default,
    In: Wire,
{
    /// Opens both directions on `node`.
    pub(crate) fn open(
        node: Node<ipc::Service>,
        run_id: u64,
        mode: WaitMode,
        out: Direction<'_>,
        inbound: Direction<'_>,
    ) -> Result<Self, OpenError> {
        let out_service = open_step::<Out>(&node, out.step)?;
        let in_service = open_step::<In>(&node, inbound.step)?;
        let publisher = create_publisher(&out_service, out.step)?;
        let subscriber = create_subscriber(&in_service, inbound.step)?;
        let (events, event_services) = match mode {
            WaitMode::Poll => (None, Vec::new()),
            WaitMode::Event => {
                let (events, services) = Events::open(&node, &out, &inbound)?;
                (Some(events), services)
            }
        };
        Ok(Self {
            spare: None,
            run_id,
            next_seq: 0,
            out_leaf: out.leaf,
            out_event_leaf: out.event_leaf,
            in_leaf: inbound.leaf,
            in_event_leaf: inbound.event_leaf,
            publisher,
            subscriber,
            events,
            peer: PeerWatch::new(*node.id()),
            _out_service: out_service,
            in_service,
            _event_services: event_services,
            node,
        })
    }

    /// Takes the sample loaned after the previous send (or loans one), lets
    /// `fill` write header and payload in place, stamps the header
    /// (`protocol_version`, `run_id`, `seq`, `publish_ns`) and
    /// `stamp(payload, publish_ns)`, sends, in event mode notifies, and
    /// loans the next message's sample.
    pub(crate) fn publish(
        &mut self,
        fill: impl FnOnce(&mut StepHeader, &mut Out),
        stamp: impl FnOnce(&mut Out, u64),
    ) -> Result<Published, SendError> {
        let service = self.out_leaf;
        let mut sample = match self.spare.take() {
            Some(sample) => sample,
            None => self
                .publisher
                .loan_uninit()
                .map_err(|source| SendError::Loan { service, source })?,
        };
        let seq = self.next_seq;
        let mut header = StepHeader {
            protocol_version: PROTOCOL_VERSION,
            run_id: self.run_id,
            seq,
            ..StepHeader::default()
        };
        let payload = sample.payload_mut().write(Out::default());
        fill(&mut header, payload);
        let publish_ns = stamp_header(&mut header, self.run_id, seq);
        stamp(payload, publish_ns);
        *sample.user_header_mut() = header;
        // SAFETY: the payload was fully written by `write` above.
        let sample = unsafe { sample.assume_init() };
        sample
            .send()
            .map_err(|source| SendError::Send { service, source })?;
        self.next_seq += 1;
        if let Some(events) = &self.events {
            events
                .notifier
                .notify()
                .map_err(|source| SendError::Notify {
                    service: self.out_event_leaf,
                    source,
                })?;
        }
        // A failed loan here is retried, and reported, by the next publish.
        self.spare = self.publisher.loan_uninit().ok();
        Ok(Published { seq, publish_ns })
    }

    /// Writes a default message into the sample loaned for the next send (a
    /// no-op without one): its cache lines come to this core, written,
    /// before the message is due. The next publish overwrites all of it.
    pub(crate) fn warm_spare(&mut self) {
        if let Some(sample) = self.spare.as_mut() {
            let payload = sample.payload_mut().write(Out::default());
            core::hint::black_box(payload);
            *sample.user_header_mut() = StepHeader::default();
        }
    }

    /// Takes the oldest pending message, if any, and copies it out.
    pub(crate) fn try_receive(&mut self) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        let service = self.in_leaf;
        let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|source| ReceiveError::Receive { service, source })?
        else {
            return Ok(None);
        };
        let header = *sample.user_header();
        if header.protocol_version != PROTOCOL_VERSION {
            return Err(ReceiveError::ProtocolVersion {
                service,
                got: header.protocol_version,
                expected: PROTOCOL_VERSION,
            });
        }
        Ok(Some((header, *sample.payload())))
    }

    /// Waits for the next message until the `CLOCK_MONOTONIC` time
    /// `deadline_ns`; `None` when the deadline passed first.
    pub(crate) fn wait(
        &mut self,
        deadline_ns: u64,
    ) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        if self.events.is_none() {
            return self.spin(deadline_ns);
        }
        loop {
            if let Some(msg) = self.try_receive()? {
                return Ok(Some(msg));
            }
            let now = now_ns();
            if now >= deadline_ns {
                return Ok(None);
            }
            let service = self.in_event_leaf;
            if let Some(events) = &self.events {
                events
                    .listener
                    .timed_wait(|_| {}, Duration::from_nanos(deadline_ns - now))
                    .map_err(|source| ReceiveError::Wait { service, source })?;
            }
        }
    }

    fn spin(&mut self, deadline_ns: u64) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        loop {
            for _ in 0..POLLS_PER_CLOCK_READ {
                if let Some(msg) = self.try_receive()? {
                    return Ok(Some(msg));
                }
                core::hint::spin_loop();
            }
            if now_ns() >= deadline_ns {
                return self.try_receive();
            }
        }
    }

    /// The peer's status; about a microsecond once the peer was seen.
    pub(crate) fn peer_status(&mut self) -> PeerStatus {
        self.peer.status(&self.in_service, self.node.config())
    }
}
