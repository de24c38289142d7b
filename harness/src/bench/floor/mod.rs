//! The transport's floor: what a round trip costs with nothing computed,
//! measured beside each bench run. [`ping_pong`] times the bare iceoryx2
//! and UDP paths, [`run_path`] the run's own path (also `mannhil
//! floor-echo`'s end across hosts); [`rows`] measures the floors around a
//! run and [`choice`] picks the one a ratio divides by.

pub(crate) mod choice;
pub(crate) mod ping_pong;
pub(crate) mod rows;
pub(crate) mod run_path;
