//! The controller process: the loop ([`process`]) that receives each state
//! ([`receiver`]), steps the controller part by part ([`stepper`]) and
//! publishes the control, then settles and attributes every tick
//! ([`accounting`], [`monitor`], [`pauses`]) and hands its record to the
//! recording stream.

pub(super) mod accounting;
pub(super) mod clock_offset;
pub(super) mod ends;
pub(super) mod latency_batch;
pub(super) mod law_signals;
pub(super) mod monitor;
pub(super) mod observer;
pub(super) mod pauses;
pub(super) mod plant_view;
pub(super) mod probe_cost;
pub(super) mod process;
pub(super) mod receiver;
pub(super) mod stepper;
pub(super) mod warm_step;
