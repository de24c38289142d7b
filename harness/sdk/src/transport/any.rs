//! The endpoints' handshake and link over either transport, dispatched by a
//! `match` (no allocation, no dynamic dispatch on the step path).

use core::time::Duration;

use super::decode::Plain;
use super::error::{ReceiveError, SendError};
use super::handshake::Handshake;
use super::link::{Link, Published};
use super::peer::PeerStatus;
use super::services::Wire;
use super::wire::StepHeader;
#[cfg(feature = "zenoh")]
use super::zenoh::{ZHandshake, ZLink};

/// Which transport carries a run's messages.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Transport {
    /// iceoryx2 zero-copy shared memory: both sides on one host (default).
    #[default]
    Iceoryx2,
    /// Zenoh, between hosts; these are this side's session settings. Its
    /// waits always block on Zenoh's channel (the endpoint reports
    /// [`WaitMode::Event`](super::WaitMode::Event)), so that Zenoh's I/O
    /// threads, which share the loop's core, can run.
    #[cfg(feature = "zenoh")]
    Zenoh(super::zenoh::ZenohSettings),
}

/// The environment variable naming the transport of a spawned plant
/// (`iceoryx2` or `zenoh`; the Zenoh settings follow in
/// `MANNHIL_ZENOH_*`, see [`ZenohSettings::to_env`](super::zenoh::ZenohSettings::to_env)).
pub const TRANSPORT_ENV: &str = "MANNHIL_TRANSPORT";

impl Transport {
    /// The transport [`TRANSPORT_ENV`] names (set by `mannhil run` for the
    /// plant command it starts); `None` when unset. An unknown name, or
    /// `zenoh` in a build without it, is an error naming the value.
    pub fn from_env() -> Option<Result<Transport, String>> {
        let name = std::env::var(TRANSPORT_ENV).ok()?;
        Some(match name.as_str() {
            "iceoryx2" => Ok(Transport::Iceoryx2),
            #[cfg(feature = "zenoh")]
            "zenoh" => super::zenoh::ZenohSettings::from_env().map(Transport::Zenoh),
            other => Err(format!(
                "{TRANSPORT_ENV} = {other:?}: not a transport of this build (iceoryx2{})",
                if cfg!(feature = "zenoh") {
                    ", zenoh"
                } else {
                    ""
                }
            )),
        })
    }

    /// The environment a spawned plant needs to open this transport.
    pub fn to_env(&self) -> Vec<(String, String)> {
        let env = vec![(TRANSPORT_ENV.to_string(), self.name().to_string())];
        #[cfg(feature = "zenoh")]
        let env = match self {
            Transport::Zenoh(settings) => env.into_iter().chain(settings.to_env()).collect(),
            Transport::Iceoryx2 => env,
        };
        env
    }

    /// `iceoryx2` or `zenoh`.
    pub fn name(&self) -> &'static str {
        match self {
            Transport::Iceoryx2 => "iceoryx2",
            #[cfg(feature = "zenoh")]
            Transport::Zenoh(_) => "zenoh",
        }
    }
}

/// A handshake pair on either transport.
pub(crate) enum AnyHandshake<Out: Wire + Plain, In: Wire + Plain> {
    Ipc(Handshake<Out, In>),
    #[cfg(feature = "zenoh")]
    Zenoh(ZHandshake<Out, In>),
}

impl<Out: Wire + Plain, In: Wire + Plain> AnyHandshake<Out, In> {
    pub(crate) fn send(&self, msg: Out) -> Result<(), SendError> {
        match self {
            AnyHandshake::Ipc(h) => h.send(msg),
            #[cfg(feature = "zenoh")]
            AnyHandshake::Zenoh(h) => h.send(msg),
        }
    }

    pub(crate) fn wait(&self, timeout: Duration) -> Result<Option<In>, ReceiveError> {
        match self {
            AnyHandshake::Ipc(h) => h.wait(timeout),
            #[cfg(feature = "zenoh")]
            AnyHandshake::Zenoh(h) => h.wait(timeout),
        }
    }
}

/// A step link on either transport. One per endpoint, built once and never
/// moved on the step path, so the variants' sizes do not matter; boxing the
/// iceoryx2 one would only add a pointer chase to every step.
#[allow(clippy::large_enum_variant)]
pub(crate) enum AnyLink<Out: Wire + Plain + Default, In: Wire + Plain> {
    Ipc(Link<Out, In>),
    #[cfg(feature = "zenoh")]
    Zenoh(ZLink<Out, In>),
}

impl<Out: Wire + Plain + Default, In: Wire + Plain> AnyLink<Out, In> {
    pub(crate) fn publish(
        &mut self,
        fill: impl FnOnce(&mut StepHeader, &mut Out),
        stamp: impl FnOnce(&mut Out, u64),
    ) -> Result<Published, SendError> {
        match self {
            AnyLink::Ipc(l) => l.publish(fill, stamp),
            #[cfg(feature = "zenoh")]
            AnyLink::Zenoh(l) => l.publish(fill, stamp),
        }
    }

    pub(crate) fn try_receive(&mut self) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        match self {
            AnyLink::Ipc(l) => l.try_receive(),
            #[cfg(feature = "zenoh")]
            AnyLink::Zenoh(l) => l.try_receive(),
        }
    }

    pub(crate) fn wait(
        &mut self,
        deadline_ns: u64,
    ) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        match self {
            AnyLink::Ipc(l) => l.wait(deadline_ns),
            #[cfg(feature = "zenoh")]
            AnyLink::Zenoh(l) => l.wait(deadline_ns),
        }
    }

    /// Brings the next message's memory into this core's cache (iceoryx2's
    /// loaned sample; Zenoh serialises into a buffer of its own).
    pub(crate) fn warm_spare(&mut self) {
        if let AnyLink::Ipc(l) = self {
            l.warm_spare();
        }
    }

    pub(crate) fn peer_status(&mut self) -> PeerStatus {
        match self {
            AnyLink::Ipc(l) => l.peer_status(),
            #[cfg(feature = "zenoh")]
            AnyLink::Zenoh(l) => l.peer_status(),
        }
    }
}
