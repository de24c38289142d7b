//! Watching a run's handshake from outside both peers: the plant's offer
//! (its extra signals' names, its limits) as the parent of `mannhil run`
//! records it. Uses the second subscriber slot of `hello`.

use iceoryx2::node::Node;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::ipc;

use super::error::{OpenError, ReceiveError};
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
