//! The built-in plant process: the clock of a real-time run, a user of the
//! plant SDK like any external plant ([`process`]).

pub(super) mod process;
