//! The recording pipeline, one stream from the controller to the parent:
//! the controller's end ([`stream`]) sends each tick as a [`record`]; the
//! parent's thread ([`sink`]) writes them to `recording.mcap` ([`mcap`],
//! [`messages`]) and the CSV files ([`files`], [`rows`]) in the time the
//! loops leave it ([`drain_window`]).

pub(super) mod drain_window;
pub(super) mod files;
pub(super) mod mcap;
pub(super) mod messages;
pub(super) mod record;
pub(super) mod rows;
pub(super) mod sink;
pub(super) mod stream;
pub(super) mod writer_cost;
