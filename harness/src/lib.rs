//! stub

pub mod clock;
pub mod floor;
pub mod host;
pub mod realtime;
pub mod transport;
