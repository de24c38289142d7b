//! The Zenoh transport: the same `repr(C)` messages as the iceoryx2 one,
//! each a Zenoh payload of `StepHeader` bytes then message bytes, under the
//! key space `mannhil/<run_id>/…`, for a plant and a controller on
//! different hosts (docs/protocol.md §8).
//!
//! Nothing listens unless asked: multicast and gossip scouting are off, and
//! a session listens and connects only on the endpoints of its
//! [`ZenohSettings`]. A peer's liveliness token tells its presence; a lease
//! of [`ZenohSettings::lease_ms`] bounds how long a dead link goes unseen.
//!
//! Zenoh moves bytes on its own I/O threads, which start pinned to the core
//! of the thread that opens the session; the receiving thread therefore
//! blocks on Zenoh's channel (never spins), so those threads get the core.

mod handshake;
pub(crate) mod link;
pub mod serve;
mod settings;

pub(crate) use handshake::ZHandshake;
pub(crate) use link::ZLink;
pub use settings::{TlsSettings, ZenohMode, ZenohSettings};

use zenoh::{Session, Wait};

use super::error::OpenError;

/// Opens a Zenoh session with `settings`.
pub(crate) fn open_session(settings: &ZenohSettings) -> Result<Session, OpenError> {
    let config = settings.session_config()?;
    zenoh::open(config).wait().map_err(|e| OpenError::Zenoh {
        what: format!(
            "opening the session (listen {:?}, connect {:?})",
            settings.listen, settings.connect
        ),
        message: e.to_string(),
    })
}

/// `OpenError::Zenoh` for a failed declaration of `what`.
pub(crate) fn declare_error(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> OpenError {
    let what = what.into();
    move |e| OpenError::Zenoh {
        what,
        message: e.to_string(),
    }
}
