//! The one-shot hello / hello-ack exchange that precedes a run.

use core::time::Duration;

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use super::error::{OpenError, ReceiveError, SendError};
use super::services::{HelloService, Wire, open_hello};
use crate::clock::now_ns;

/// How long a handshake wait sleeps between two looks; the handshake is not
/// on the hot path.
const HANDSHAKE_POLL: Duration = Duration::from_micros(200);

/// Sends `Out` on one handshake service and receives `In` on the other.
pub(crate) struct Handshake<Out: Wire, In: Wire> {
    out_leaf: &'static str,
    in_leaf: &'static str,
    publisher: Publisher<ipc::Service, Out, ()>,
    subscriber: Subscriber<ipc::Service, In, ()>,
    _out_service: HelloService<Out>,
    _in_service: HelloService<In>,
}

impl<Out, In> Handshake<Out, In>
where
    Out: Wire,
    In: Wire,
{
    /// Opens `out` (`out_leaf`) for sending and `inbound` (`in_leaf`) for receiving.
    pub(crate) fn open(
        node: &iceoryx2::node::Node<ipc::Service>,
        (out_leaf, out): (&'static str, &str),
        (in_leaf, inbound): (&'static str, &str),
    ) -> Result<Self, OpenError> {
        let out_service = open_hello::<Out>(node, out)?;
        let in_service = open_hello::<In>(node, inbound)?;
        let publisher =
            out_service
                .publisher_builder()
                .create()
                .map_err(|source| OpenError::Publisher {
                    name: out.to_owned(),
                    source,
                })?;
        let subscriber = in_service
            .subscriber_builder()
            .history_request(1)
            .create()
            .map_err(|source| OpenError::Subscriber {
                name: inbound.to_owned(),
                source,
            })?;
        Ok(Self {
            out_leaf,
            in_leaf,
            publisher,
            subscriber,
            _out_service: out_service,
            _in_service: in_service,
        })
    }

    /// Sends `msg`; it stays in the history for a subscriber that comes later.
    pub(crate) fn send(&self, msg: Out) -> Result<(), SendError> {
        let service = self.out_leaf;
        self.publisher
            .send_copy(msg)
            .map(drop)
            .map_err(|source| SendError::Send { service, source })
    }

    /// Waits up to `timeout` for the peer's message, meanwhile delivering our
    /// own history to a peer that subscribes late.
    pub(crate) fn wait(&self, timeout: Duration) -> Result<Option<In>, ReceiveError> {
        let deadline = now_ns().saturating_add(timeout.as_nanos() as u64);
        loop {
            self.publisher
                .update_connections()
                .map_err(|source| ReceiveError::Connections {
                    service: self.out_leaf,
                    source,
                })?;
            let service = self.in_leaf;
            if let Some(sample) = self
                .subscriber
                .receive()
                .map_err(|source| ReceiveError::Receive { service, source })?
            {
                return Ok(Some(*sample.payload()));
            }
            if now_ns() >= deadline {
                return Ok(None);
            }
            std::thread::sleep(HANDSHAKE_POLL);
        }
    }
}
