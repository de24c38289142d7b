//! Any FMU as the plant (`plant.model = "fmu"`): FMI 2.0 and 3.0
//! Co-Simulation FMUs loaded with the `fmi` crate, unpacked into a per-run
//! temporary directory (removed when the plant is dropped), stepped once per
//! control period by the built-in plant process or `simulate`.
//!
//! [`Fmu`] opens and describes an archive, [`FmuMapping`] says which variables
//! are `x`, `u`, `s` and `f`, [`FmuPlant`] runs it, [`linearize`] derives the
//! nominal `a`, `b`, `b_r` by central differences, [`inspect`] prints what a
//! user needs to write the mapping.

mod describe;
mod instance;
mod linearize;
mod log_capture;
mod mapping;
mod plant;

use std::path::PathBuf;

pub use describe::Fmu;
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
    /// The archive itself: missing, not a zip, wrong FMI version, no
    /// Co-Simulation interface, no binary for this platform.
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

/// Prints `mannhil fmu inspect`'s description of an FMU.
pub fn inspect(fmu: &Fmu) -> String {
    use std::fmt::Write as _;
    let d = &fmu.description;
    let mut s = String::new();
    let yes = |b: bool| if b { "yes" } else { "no" };
    let _ = writeln!(s, "{}  ({})", fmu.path.display(), d.model_name);
    let _ = writeln!(s, "  FMI version         {}", d.fmi_version);
    let _ = writeln!(
        s,
        "  kinds               co-simulation: {}, model exchange: {}, scheduled execution: {}",
        d.cs_identifier
            .as_deref()
            .map_or("no".to_string(), |id| format!("yes ({id})")),
        yes(d.model_exchange),
        yes(d.scheduled_execution)
    );
    let opt = |v: Option<f64>| v.map_or("not given".to_string(), |v| format!("{v} s"));
    let _ = writeln!(s, "  default step size   {}", opt(d.default_step));
    let _ = writeln!(s, "  fixed internal step {}", opt(d.fixed_internal_step));
    let _ = writeln!(
        s,
        "  variable step size  {}",
        d.variable_step.map_or("not given", yes)
    );
    let _ = writeln!(
        s,
        "  get/set FMU state   {}   directional derivatives: {}",
        yes(d.can_get_set_state),
        yes(d.directional_derivatives)
    );
    let _ = writeln!(s, "  {} variables:", d.variables.len());
    let _ = writeln!(
        s,
        "    {:<24} {:>5}  {:<11} {:<11} {:<10} {:<8} start",
        "name", "vr", "causality", "variability", "initial", "type"
    );
    for v in &d.variables {
        let _ = writeln!(
            s,
            "    {:<24} {:>5}  {:<11} {:<11} {:<10} {:<8} {}",
            v.name,
            v.vr,
            v.causality,
            v.variability,
            v.initial.as_deref().unwrap_or("-"),
            v.ty.name(d.version),
            v.start.as_deref().unwrap_or("-")
        );
    }
    s
}
