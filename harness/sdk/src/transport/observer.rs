//! Watching a run's handshake from outside both peers: the plant's offer
//! (its extra signals' names, its limits) as the parent of `mannhil run`
//! records it. Uses the second subscriber slot of `hello`. When the plant
//! came over another transport (Zenoh), the controller republishes the offer
//! it accepted on this host's `hello` ([`OfferRelay`]), so that the observer
//! sees it all the same.

use iceoryx2::node::Node;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::ipc;

use super::error::{OpenError, ReceiveError, SendError};
use super::services::{HelloService, RunId, ServiceNames, open_hello};
use super::wire::Hello;

/// A subscriber of a run's `hello` that sees the plant's offer too.
pub struct HelloObserver {
    subscriber: Subscriber<ipc::Service, Hello, ()>,
    _service: HelloService<Hello>,
}

impl HelloObserver {
    /// Opens (or creates) `hello` of `run_id` on `node` and subscribes,
    /// asking for the offer already sent.
    pub fn open(node: &Node<ipc::Service>, run_id: RunId) -> Result<HelloObserver, OpenError> {
        let name = ServiceNames::new(run_id).hello;
        let service = open_hello::<Hello>(node, &name)?;
        let subscriber = service
            .subscriber_builder()
            .history_request(1)
            .create()
            .map_err(|source| OpenError::Subscriber { name, source })?;
        Ok(HelloObserver {
            subscriber,
            _service: service,
        })
    }

    /// The offer, once the plant has sent it.
    pub fn try_receive(&self) -> Result<Option<Hello>, ReceiveError> {
        self.subscriber
            .receive()
            .map(|sample| sample.map(|s| *s.payload()))
            .map_err(|source| ReceiveError::Receive {
                service: "hello",
                source,
            })
    }
}

/// The controller's copy of an offer that came over Zenoh, on this host's
/// `hello` service, for the parent's [`HelloObserver`]; it stays in the
/// service's history while the relay lives.
pub struct OfferRelay {
    publisher: Publisher<ipc::Service, Hello, ()>,
    _service: HelloService<Hello>,
}

impl OfferRelay {
    /// Opens (or creates) `hello` of `run_id` on `node` for publishing.
    pub fn open(node: &Node<ipc::Service>, run_id: RunId) -> Result<OfferRelay, OpenError> {
        let name = ServiceNames::new(run_id).hello;
        let service = open_hello::<Hello>(node, &name)?;
        let publisher = service
            .publisher_builder()
            .create()
            .map_err(|source| OpenError::Publisher { name, source })?;
        Ok(OfferRelay {
            publisher,
            _service: service,
        })
    }

    /// Publishes `offer`.
    pub fn send(&self, offer: &Hello) -> Result<(), SendError> {
        self.publisher
            .send_copy(*offer)
            .map(drop)
            .map_err(|source| SendError::Send {
                service: "hello",
                source,
            })
    }
}
