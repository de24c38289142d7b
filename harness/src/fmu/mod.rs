//! Any FMU as the plant (`plant.model = "fmu"`): FMI 2.0 and 3.0 FMUs,
//! unpacked into a per-run temporary directory (removed when the plant is
//! dropped), advanced once per control period by the built-in plant process or
//! `simulate`: Co-Simulation by one `doStep`, Model Exchange by mannhil's own
//! RK4 with event handling (me.rs). mannhil reads the model description
//! itself, tolerantly (`roxmltree`); the `fmi` crate loads and calls the binary.
//!
//! [`Fmu`] opens and describes an archive, [`FmuMapping`] says which variables
//! are `x`, `u`, `s` and `f`, [`FmuPlant`] runs it, [`linearize`] derives the
//! nominal `a`, `b`, `b_r` by what the FMU supports, [`inspect`] prints what a
//! user needs to write the mapping.

mod describe;
mod inspect;
mod instance;
mod linearize;
mod log_capture;
mod mapping;
mod me;
mod plant;

use std::path::PathBuf;

pub use describe::Fmu;
pub use inspect::inspect;
pub use linearize::linearize;
pub use mapping::FmuMapping;
pub use plant::{FmuPlant, StepFailure};

/// Where an FMU's path was given, so that messages name it as the user wrote it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmuOrigin {
    /// The config key `plant.fmu`.
    Config,
    /// A command-line argument, e.g. `mannhil fmu inspect FILE`.
    Argument,
}

impl std::fmt::Display for FmuOrigin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FmuOrigin::Config => "plant.fmu",
            FmuOrigin::Argument => "FMU",
        })
    }
}

/// Why an FMU cannot be used as configured: bad input, reported before any
/// process starts (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The archive itself: missing, not a zip, a malformed model description
    /// (naming element, attribute and value), wrong FMI version, neither a
    /// Co-Simulation nor a Model Exchange interface, no binary for this platform.
    #[error("{origin} {path}: {message}")]
    File {
        /// Where the path was given.
        origin: FmuOrigin,
        /// The FMU file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A mapping key names a variable that is missing or of the wrong kind.
    #[error("{key} = {value:?}: {message}")]
    Mapping {
        /// The dotted key, e.g. `plant.mapping.states[1]`.
        key: String,
        /// The name given.
        value: String,
        /// What is wrong, with the nearest names where the name is unknown.
        message: String,
    },
    /// The mapping and the nominal model disagree in size.
    #[error("{key} must be {expected} to match plant.mapping, got {got}")]
    Dimension {
        /// The dotted key, e.g. `plant.a`.
        key: &'static str,
        /// The shape the mapping implies.
        expected: String,
        /// The shape given.
        got: String,
    },
    /// A required key is missing.
    #[error("{key} is required with plant.model = \"fmu\"{hint}")]
    Missing {
        /// The dotted key.
        key: &'static str,
        /// How to get a value for it.
        hint: &'static str,
    },
    /// The FMU failed while being instantiated or initialised.
    #[error("{origin} {path}: {during} failed: {message}")]
    Setup {
        /// Where the path was given.
        origin: FmuOrigin,
        /// The FMU file.
        path: PathBuf,
        /// The FMI call, e.g. `fmi3EnterInitializationMode`.
        during: String,
        /// The status and the FMU's last log message.
        message: String,
    },
}
