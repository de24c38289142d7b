//! The controller's end of a run: receives states, publishes controls,
//! answers the handshake.

use core::time::Duration;

use super::any::{AnyHandshake, AnyLink, Transport};
use super::endpoint::{Side, open_side};
use super::error::{OpenError, ReceiveError, SendError};
use super::link::{Published, WaitMode};
use super::peer::PeerStatus;
use super::services::RunId;
use super::wire::{ControlMsg, Hello, HelloAck, StateMsg, StepHeader};

/// Configures and opens a [`ControllerEndpoint`].
#[derive(Debug, Clone)]
pub struct ControllerEndpointBuilder {
    run_id: RunId,
    mode: WaitMode,
    transport: Transport,
}

impl ControllerEndpointBuilder {
    /// How [`ControllerEndpoint::wait_state`] waits (default [`WaitMode::Poll`]).
    pub fn wait(mut self, mode: WaitMode) -> Self {
        self.mode = mode;
        self
    }

    /// The transport (default [`Transport::Iceoryx2`]).
    pub fn transport(mut self, transport: Transport) -> Self {
        self.transport = transport;
        self
    }

    /// Creates the node (or Zenoh session) and opens (or creates) all services of the run.
    pub fn open_or_create(self) -> Result<ControllerEndpoint, OpenError> {
        let (hello, link) = open_side(Side::Controller, self.run_id, self.mode, &self.transport)?;
        // Zenoh's I/O threads share the core: its waits always block.
        let mode = match self.transport {
            Transport::Iceoryx2 => self.mode,
            #[cfg(feature = "zenoh")]
            Transport::Zenoh(_) => WaitMode::Event,
        };
        Ok(ControllerEndpoint {
            run_id: self.run_id,
            mode,
            hello,
            link,
        })
    }
}

/// The controller's iceoryx2 node with its subscriber of `state` and
/// publisher of `control` (plus the event pair in [`WaitMode::Event`]).
pub struct ControllerEndpoint {
    run_id: RunId,
    mode: WaitMode,
    hello: AnyHandshake<HelloAck, Hello>,
    link: AnyLink<ControlMsg, StateMsg>,
}

impl ControllerEndpoint {
    /// A builder for the endpoint of run `run_id`.
    pub fn builder(run_id: RunId) -> ControllerEndpointBuilder {
        ControllerEndpointBuilder {
            run_id,
            mode: WaitMode::Poll,
            transport: Transport::Iceoryx2,
        }
    }

    /// The run this endpoint belongs to.
    pub fn run_id(&self) -> RunId {
        self.run_id
    }

    /// The wait mode it was opened with.
    pub fn wait_mode(&self) -> WaitMode {
        self.mode
    }

    /// Waits up to `timeout` for the plant's offer.
    pub fn wait_hello(&self, timeout: Duration) -> Result<Option<Hello>, ReceiveError> {
        self.hello.wait(timeout)
    }

    /// Answers the plant's offer.
    pub fn send_hello_ack(&self, ack: &HelloAck) -> Result<(), SendError> {
        self.hello.send(*ack)
    }

    /// Waits for the next state until the `CLOCK_MONOTONIC` time
    /// `deadline_ns`; `None` if the deadline passed first.
    pub fn wait_state(
        &mut self,
        deadline_ns: u64,
    ) -> Result<Option<(StepHeader, StateMsg)>, ReceiveError> {
        self.link.wait(deadline_ns)
    }

    /// The oldest pending state, copied out, if any.
    pub fn try_receive_state(&mut self) -> Result<Option<(StepHeader, StateMsg)>, ReceiveError> {
        self.link.try_receive()
    }

    /// Loans a control sample and lets `fill` write it in place (zeroed
    /// before). The endpoint sets the header's `protocol_version`, `run_id`,
    /// `seq`, `publish_ns` and the payload's `control_publish_ns`. No allocation.
    pub fn publish_control(
        &mut self,
        fill: impl FnOnce(&mut StepHeader, &mut ControlMsg),
    ) -> Result<Published, SendError> {
        self.link
            .publish(fill, |msg, publish_ns| msg.control_publish_ns = publish_ns)
    }

    /// Writes into the sample loaned for the next control ahead of time, so
    /// that taking it into this core's cache is not in the control's span.
    pub fn warm_control(&mut self) {
        self.link.warm_spare();
    }

    /// What is known about the plant; cheap once it was seen.
    pub fn peer_status(&mut self) -> PeerStatus {
        self.link.peer_status()
    }

    /// Whether the plant is (still) there: not [`PeerStatus::Gone`].
    pub fn peer_alive(&mut self) -> bool {
        self.peer_status() != PeerStatus::Gone
    }
}
