//! One error type per transport operation, each wrapping the iceoryx2 error
//! with the service or port it concerns.

use iceoryx2::node::{NodeCreationFailure, NodeListFailure};
use iceoryx2::port::listener::{ListenerCreateError, ListenerWaitError};
use iceoryx2::port::notifier::{NotifierCreateError, NotifierNotifyError};
use iceoryx2::port::publisher::PublisherCreateError;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::port::update_connections::ConnectionFailure;
use iceoryx2::port::{LoanError, ReceiveError as IoxReceiveError, SendError as IoxSendError};
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;
use iceoryx2::service::service_name::ServiceNameError;

/// Failure to open an endpoint.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The iceoryx2 node could not be created.
    #[error("creating the iceoryx2 node failed: {0}")]
    Node(#[source] NodeCreationFailure),
    /// The node name is not a valid iceoryx2 node name.
    #[error("invalid node name {0:?}")]
    NodeName(String),
    /// A service name is not a valid iceoryx2 service name.
    #[error("invalid service name {name:?}: {source}")]
    Name {
        /// The offending name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: ServiceNameError,
    },
    /// A publish-subscribe service could not be opened or created (e.g. a
    /// peer with a different wire type or QoS already created it).
    #[error("opening service {name:?} failed: {source}")]
    Service {
        /// The service name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: PublishSubscribeOpenOrCreateError,
    },
    /// An event service could not be opened or created.
    #[error("opening event service {name:?} failed: {source}")]
    Event {
        /// The service name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: EventOpenOrCreateError,
    },
    /// A publisher could not be created (e.g. a stale publisher of a dead run
    /// still holds the only slot: call `cleanup_dead_nodes` first).
    #[error("creating the publisher of {name:?} failed: {source}")]
    Publisher {
        /// The service name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: PublisherCreateError,
    },
    /// A subscriber could not be created.
    #[error("creating the subscriber of {name:?} failed: {source}")]
    Subscriber {
        /// The service name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: SubscriberCreateError,
    },
    /// A notifier could not be created.
    #[error("creating the notifier of {name:?} failed: {source}")]
    Notifier {
        /// The service name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: NotifierCreateError,
    },
    /// A listener could not be created.
    #[error("creating the listener of {name:?} failed: {source}")]
    Listener {
        /// The service name.
        name: String,
        /// The iceoryx2 error.
        #[source]
        source: ListenerCreateError,
    },
    /// The Zenoh session, a publisher or a subscriber could not be opened.
    #[error("zenoh: {what}: {message}")]
    Zenoh {
        /// What was being opened, e.g. `opening the session`.
        what: String,
        /// Zenoh's error, in words.
        message: String,
    },
}

/// Failure to publish a message.
#[derive(Debug, thiserror::Error)]
pub enum SendError {
    /// Zenoh refused the message.
    #[error("sending on {service} over zenoh failed: {message}")]
    Zenoh {
        /// The service's leaf name.
        service: &'static str,
        /// Zenoh's error, in words.
        message: String,
    },
    /// No sample could be loaned from the publisher's data segment.
    #[error("loaning a sample on {service} failed: {source}")]
    Loan {
        /// The service's leaf name.
        service: &'static str,
        /// The iceoryx2 error.
        #[source]
        source: LoanError,
    },
    /// The loaned sample could not be delivered.
    #[error("sending on {service} failed: {source}")]
    Send {
        /// The service's leaf name.
        service: &'static str,
        /// The iceoryx2 error.
        #[source]
        source: IoxSendError,
    },
    /// The wake-up of the peer's listener failed (event wait mode).
    #[error("notifying {service} failed: {source}")]
    Notify {
        /// The event service's leaf name.
        service: &'static str,
        /// The iceoryx2 error.
        #[source]
        source: NotifierNotifyError,
    },
}

/// Failure to receive a message.
#[derive(Debug, thiserror::Error)]
pub enum ReceiveError {
    /// The subscriber could not take a sample.
    #[error("receiving on {service} failed: {source}")]
    Receive {
        /// The service's leaf name.
        service: &'static str,
        /// The iceoryx2 error.
        #[source]
        source: IoxReceiveError,
    },
    /// The blocking wait of the listener failed (event wait mode).
    #[error("waiting on {service} failed: {source}")]
    Wait {
        /// The event service's leaf name.
        service: &'static str,
        /// The iceoryx2 error.
        #[source]
        source: ListenerWaitError,
    },
    /// Delivering the handshake history to a new subscriber failed.
    #[error("updating the connections of {service} failed: {source}")]
    Connections {
        /// The service's leaf name.
        service: &'static str,
        /// The iceoryx2 error.
        #[source]
        source: ConnectionFailure,
    },
    /// The sender speaks another protocol version.
    #[error("message on {service} has protocol version {got}, expected {expected}")]
    ProtocolVersion {
        /// The service's leaf name.
        service: &'static str,
        /// The version in the message.
        got: u32,
        /// [`PROTOCOL_VERSION`](super::wire::PROTOCOL_VERSION).
        expected: u32,
    },
    /// A network message that is not a header and a message of the service's
    /// type (its length, or a field of it, is wrong).
    #[error("message on {service}: {source}")]
    Malformed {
        /// The service's leaf name.
        service: &'static str,
        /// What is wrong with it.
        #[source]
        source: super::decode::WireError,
    },
    /// Zenoh's receive failed (its session closed).
    #[error("receiving on {service} over zenoh failed: {message}")]
    Zenoh {
        /// The service's leaf name.
        service: &'static str,
        /// Zenoh's error, in words.
        message: String,
    },
}

/// Failure to list or clean up iceoryx2 nodes.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    /// The node list could not be read.
    #[error("listing iceoryx2 nodes failed: {0}")]
    List(#[source] NodeListFailure),
}
