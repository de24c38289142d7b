//! One instance of an FMU, Co-Simulation or Model Exchange, over either FMI
//! version: set and get reals and integers, initialise, step (Co-Simulation;
//! the Model Exchange calls are in instance/me.rs). Every call takes
//! caller-owned slices and allocates nothing.

use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS as Cs2, InstanceME as Me2};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::fmi3::instance::{InstanceCS as Cs3, InstanceME as Me3};
use fmi::fmi3::{CoSimulation as _, Fmi3Error, Fmi3Model as _, Fmi3Res, GetSet as _};

use super::describe::{Fmu, Import, Interface};
use super::{FmuError, log_capture};

mod me;

/// How an FMI call went, when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepCode {
    /// `OK`.
    Ok,
    /// `Warning`: logged and counted, the run goes on.
    Warning,
}

/// An FMI call that failed: `Discard`, `Error`, `Fatal`, or an FMI 3 request
/// to terminate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// `Discard`.
    Discard,
    /// `Error`.
    Error,
    /// `Fatal`.
    Fatal,
    /// The FMU set `terminateSimulation` (FMI 3 `doStep`; Model Exchange event handling).
    Terminate,
    /// Model Exchange: the discrete states were still changing after 100 event iterations.
    Unsettled,
}

impl Failure {
    /// The status as the FMI standard names it.
    pub fn name(self) -> &'static str {
        match self {
            Failure::Discard => "Discard",
            Failure::Error => "Error",
            Failure::Fatal => "Fatal",
            Failure::Terminate => "terminateSimulation",
            Failure::Unsettled => "newDiscreteStatesNeeded after 100 event iterations",
        }
    }
}

fn from2(r: Result<Fmi2Res, Fmi2Error>) -> Result<StepCode, Failure> {
    match r {
        Ok(Fmi2Res::Warning) => Ok(StepCode::Warning),
        Ok(_) => Ok(StepCode::Ok),
        Err(e) => Err(failure2(e)),
    }
}

fn failure2(e: Fmi2Error) -> Failure {
    match e {
        Fmi2Error::Discard => Failure::Discard,
        Fmi2Error::Fatal => Failure::Fatal,
        _ => Failure::Error,
    }
}

fn from3(r: Result<Fmi3Res, Fmi3Error>) -> Result<StepCode, Failure> {
    match r {
        Ok(Fmi3Res::Warning) => Ok(StepCode::Warning),
        Ok(Fmi3Res::OK) => Ok(StepCode::Ok),
        Err(e) => Err(failure3(e)),
    }
}

fn failure3(e: Fmi3Error) -> Failure {
    match e {
        Fmi3Error::Discard => Failure::Discard,
        Fmi3Error::Fatal => Failure::Fatal,
        Fmi3Error::Error => Failure::Error,
    }
}

/// An instance of either FMI version and interface.
pub enum FmuInstance {
    /// FMI 2.0 Co-Simulation (boxed: the binding is a large table of function pointers).
    Cs2(Box<Cs2>),
    /// FMI 2.0 Model Exchange (boxed likewise).
    Me2(Box<Me2>),
    /// FMI 3.0 Co-Simulation (boxed likewise).
    Cs3(Box<Cs3>),
    /// FMI 3.0 Model Exchange (boxed likewise).
    Me3(Box<Me3>),
}

/// Calls `$v2` (FMI 2) or `$v3` (FMI 3) on whichever instance `$self` holds,
/// converting the status.
macro_rules! on_any {
    ($self:expr, $i:ident => $v2:expr, $v3:expr) => {
        match $self {
            FmuInstance::Cs2($i) => from2($v2),
            FmuInstance::Me2($i) => from2($v2),
            FmuInstance::Cs3($i) => from3($v3),
            FmuInstance::Me3($i) => from3($v3),
        }
    };
    ($self:expr, $i:ident => $both:expr) => {
        on_any!($self, $i => $both, $both)
    };
}

impl FmuInstance {
    /// Instantiates the interface the FMU is run through (logging on, not
    /// visible): Co-Simulation when offered, else Model Exchange.
    pub fn new(fmu: &Fmu, name: &str) -> Result<FmuInstance, FmuError> {
        let (interface, _) = fmu.require_binary()?;
        log_capture::install();
        // Paths in the loader's message are named inside the FMU, not in its temporary unpacking.
        let root = format!("{}/", fmu.unpacked().display());
        let setup = |e: fmi::Error| FmuError::Setup {
            origin: fmu.origin,
            path: fmu.path.clone(),
            during: format!("instantiating the {} interface", interface.name()),
            message: with_log(&e.to_string().replace(&root, "")),
        };
        Ok(match (&fmu.import, interface) {
            (Import::V2(i), Interface::CoSimulation) => FmuInstance::Cs2(Box::new(
                i.instantiate_cs(name, false, true).map_err(setup)?,
            )),
            (Import::V2(i), Interface::ModelExchange) => FmuInstance::Me2(Box::new(
                i.instantiate_me(name, false, true).map_err(setup)?,
            )),
            (Import::V3(i), Interface::CoSimulation) => FmuInstance::Cs3(Box::new(
                i.instantiate_cs(name, false, true, false, false, &[])
                    .map_err(setup)?,
            )),
            (Import::V3(i), Interface::ModelExchange) => FmuInstance::Me3(Box::new(
                i.instantiate_me(name, false, true).map_err(setup)?,
            )),
        })
    }

    /// Sets real (Float64) variables.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<StepCode, Failure> {
        on_any!(self, i => i.set_real(vrs, values), i.set_float64(vrs, values))
    }

    /// Reads real (Float64) variables into `out`.
    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<StepCode, Failure> {
        on_any!(self, i => i.get_real(vrs, out), i.get_float64(vrs, out))
    }

    /// Sets integer (Int32) variables.
    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<StepCode, Failure> {
        on_any!(self, i => i.set_integer(vrs, values), i.set_int32(vrs, values))
    }

    /// Enters initialisation mode at `start_time` (no tolerance, no stop time).
    pub fn enter_initialization(&mut self, start_time: f64) -> Result<StepCode, Failure> {
        use fmi::traits::FmiInstance as Fi;
        on_any!(self, i => Fi::enter_initialization_mode(&mut **i, None, start_time, None))
    }

    /// Leaves initialisation mode (Co-Simulation: into Step Mode, FMI 3 events
    /// not used; Model Exchange: into Event Mode).
    pub fn exit_initialization(&mut self) -> Result<StepCode, Failure> {
        use fmi::traits::FmiInstance as Fi;
        on_any!(self, i => Fi::exit_initialization_mode(&mut **i))
    }

    /// One communication step `[t, t + h]` (Co-Simulation; a Model Exchange
    /// instance answers `Error`: mannhil integrates it instead).
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::Cs2(i) => from2(i.do_step(t, h, true)),
            FmuInstance::Me2(_) | FmuInstance::Me3(_) => Err(Failure::Error),
            FmuInstance::Cs3(i) => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
                let code = from3(i.do_step(
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                ))?;
                if terminate {
                    return Err(Failure::Terminate);
                }
                Ok(code)
            }
        }
    }
}

/// A saved FMU state (FMI 2 `fmi2GetFMUstate`), freed with the instance that saved it.
pub struct SavedState(fmi::fmi2::instance::FmuState);

impl FmuInstance {
    /// Saves the FMU state. FMI 2 only: `fmi` 0.8 does not bind `fmi3GetFMUState`,
    /// so an FMI 3 instance answers `Error` (linearize never asks one).
    pub fn save_state(&mut self) -> Result<SavedState, Failure> {
        match self {
            FmuInstance::Cs2(i) => i.get_fmu_state().map(SavedState).map_err(failure2),
            FmuInstance::Me2(i) => i.get_fmu_state().map(SavedState).map_err(failure2),
            FmuInstance::Cs3(_) | FmuInstance::Me3(_) => Err(Failure::Error),
        }
    }

    /// Restores a state this instance saved (FMI 2 only, as [`FmuInstance::save_state`]).
    pub fn restore_state(&mut self, state: &SavedState) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::Cs2(i) => from2(i.set_fmu_state(&state.0).into()),
            FmuInstance::Me2(i) => from2(i.set_fmu_state(&state.0).into()),
            FmuInstance::Cs3(_) | FmuInstance::Me3(_) => Err(Failure::Error),
        }
    }
}

/// `message`, followed by the FMU's last log message when it logged one.
pub fn with_log(message: &str) -> String {
    let last = log_capture::take_last();
    if last.is_empty() {
        format!("{message} (the FMU logged nothing)")
    } else {
        format!("{message}: {last}")
    }
}

/// Prints the FMU's last log message as a warning when `code` is `Warning`
/// (the call went on; nothing else reports it).
pub fn report_warning(code: StepCode) {
    if code == StepCode::Warning {
        eprintln!("fmu warning: {}", last_log());
    }
}

/// Takes the FMU's last log message, or says that it logged nothing.
pub fn last_log() -> String {
    let last = log_capture::take_last();
    if last.is_empty() {
        "(the FMU logged nothing)".to_string()
    } else {
        last
    }
}
