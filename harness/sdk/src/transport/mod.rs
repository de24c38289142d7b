//! The transports between the plant and the controller: iceoryx2 zero-copy
//! shared memory on one host (default), or Zenoh between hosts ([`zenoh`],
//! feature `zenoh`), chosen by [`Transport`].
//!
//! Both processes open the services of one run under `mannhil/<run_id>/`
//! ([`services`]); the plant publishes [`StateMsg`]s and the controller answers
//! each with a [`ControlMsg`], both under a [`StepHeader`] ([`wire`]). A run
//! starts with the [`Hello`] / [`HelloAck`] handshake:
//!
//! 1. both sides call [`cleanup_dead_nodes`], then open their endpoint;
//! 2. the plant sends [`Hello`] and waits for the [`HelloAck`];
//! 3. the controller waits for [`Hello`], checks it, answers;
//! 4. the plant publishes state `k`, the controller answers with control `k`.
//!
//! Samples are loaned and written in place; a receive copies the small
//! struct out. Nothing allocates per step.

mod any;
mod controller;
pub mod decode;
mod endpoint;
mod error;
mod handshake;
mod link;
mod node;
mod observer;
mod peer;
mod plant;
mod seq;
pub mod services;
pub mod wire;
#[cfg(feature = "zenoh")]
pub mod zenoh;

pub use any::Transport;
pub use controller::{ControllerEndpoint, ControllerEndpointBuilder};
pub use decode::{WireError, from_bytes};
pub use error::{CleanupError, OpenError, ReceiveError, SendError};
pub use link::{Published, WaitMode};
pub use observer::{HelloObserver, OfferRelay};
pub use peer::{CleanupReport, PeerStatus, cleanup_dead_nodes};
pub use plant::{PlantEndpoint, PlantEndpointBuilder};
pub use seq::{SeqClass, SeqCounts, SeqTracker};
pub use services::{RunId, ServiceNames};
pub use wire::{ControlMsg, Hello, HelloAck, StateMsg, StepHeader};
