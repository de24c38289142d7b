//! The plant's end of a run: publishes states, receives controls, offers the
//! handshake.

use core::time::Duration;

use super::any::{AnyHandshake, AnyLink, Transport};
use super::endpoint::{Side, open_side};
use super::error::{OpenError, ReceiveError, SendError};
use super::link::{Published, WaitMode};
use super::peer::PeerStatus;
use super::services::RunId;
use super::wire::{ControlMsg, Hello, HelloAck, StateMsg, StepHeader};

/// Configures and opens a [`PlantEndpoint`].
#[derive(Debug, Clone)]
pub struct PlantEndpointBuilder {
    run_id: RunId,
    mode: WaitMode,
    transport: Transport,
}

impl PlantEndpointBuilder {
    /// How [`PlantEndpoint::wait_control`] waits (default [`WaitMode::Poll`]).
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
    pub fn open_or_create(self) -> Result<PlantEndpoint, OpenError> {
        let (hello, link) = open_side(Side::Plant, self.run_id, self.mode, &self.transport)?;
        // Zenoh's I/O threads share the core: its waits always block.
        let mode = match self.transport {
            Transport::Iceoryx2 => self.mode,
            #[cfg(feature = "zenoh")]
            Transport::Zenoh(_) => WaitMode::Event,
        };
        Ok(PlantEndpoint {
            run_id: self.run_id,
            mode,
            hello,
            link,
        })
    }
}

/// The plant's iceoryx2 node with its publisher of `state` and subscriber of
/// `control` (plus the event pair in [`WaitMode::Event`]).
pub struct PlantEndpoint {
    run_id: RunId,
    mode: WaitMode,
    hello: AnyHandshake<Hello, HelloAck>,
    link: AnyLink<StateMsg, ControlMsg>,
}

impl PlantEndpoint {
    /// A builder for the endpoint of run `run_id`.
    pub fn builder(run_id: RunId) -> PlantEndpointBuilder {
        PlantEndpointBuilder {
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

    /// Offers the run to the controller.
    pub fn send_hello(&self, hello: &Hello) -> Result<(), SendError> {
        self.hello.send(*hello)
    }

    /// Waits up to `timeout` for the controller's answer to [`send_hello`](Self::send_hello).
    pub fn wait_hello_ack(&self, timeout: Duration) -> Result<Option<HelloAck>, ReceiveError> {
        self.hello.wait(timeout)
    }

    /// Loans a state sample and lets `fill` write it in place (zeroed before).
    /// `fill` sets `tick`, `tick_time_ns` and `flags`; the endpoint sets
    /// `protocol_version`, `run_id`, `seq` and `publish_ns`. No allocation.
    pub fn publish_state(
        &mut self,
        fill: impl FnOnce(&mut StepHeader, &mut StateMsg),
    ) -> Result<Published, SendError> {
        self.link.publish(fill, |_, _| {})
    }

    /// The oldest pending control, copied out, if any.
    pub fn try_receive_control(
        &mut self,
    ) -> Result<Option<(StepHeader, ControlMsg)>, ReceiveError> {
        self.link.try_receive()
    }

    /// Waits for the next control until the `CLOCK_MONOTONIC` time
    /// `deadline_ns`; `None` if the deadline passed first.
    pub fn wait_control(
        &mut self,
        deadline_ns: u64,
    ) -> Result<Option<(StepHeader, ControlMsg)>, ReceiveError> {
        self.link.wait(deadline_ns)
    }

    /// What is known about the controller; cheap once it was seen.
    pub fn peer_status(&mut self) -> PeerStatus {
        self.link.peer_status()
    }

    /// Whether the controller is (still) there: not [`PeerStatus::Gone`].
    pub fn peer_alive(&mut self) -> bool {
        self.peer_status() != PeerStatus::Gone
    }
}
