//! The parent process, `mannhil run` itself: it claims the run directory,
//! spawns and watches the two children ([`orchestrator`]), samples their
//! memory ([`resources`]) and merges what they leave into `report.json`
//! ([`report`], or [`recover`] after a crash), with what went wrong as
//! typed [`issues`].

pub(super) mod child_wait;
pub(super) mod directory;
pub(super) mod issues;
pub(super) mod orchestrator;
pub(super) mod plant_command;
pub(super) mod recover;
pub(super) mod report;
pub(super) mod resources;
pub(super) mod stale;
