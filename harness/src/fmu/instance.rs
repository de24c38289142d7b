//! One Co-Simulation instance of an FMU, over either FMI version: set and get
//! reals and integers, initialise, step. Every call takes caller-owned slices
//! and allocates nothing.

use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS as Cs2};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::fmi3::instance::InstanceCS as Cs3;
use fmi::fmi3::{CoSimulation as _, Fmi3Error, Fmi3Model as _, Fmi3Res, GetSet as _};

use super::describe::{Fmu, Import};
use super::{FmuError, log_capture};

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
    /// `doStep` returned `terminateSimulation = true`.
    Terminate,
}

impl Failure {
    /// The status as the FMI standard names it.
    pub fn name(self) -> &'static str {
        match self {
            Failure::Discard => "Discard",
            Failure::Error => "Error",
            Failure::Fatal => "Fatal",
            Failure::Terminate => "terminateSimulation",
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
        Err(Fmi3Error::Discard) => Err(Failure::Discard),
        Err(Fmi3Error::Fatal) => Err(Failure::Fatal),
        Err(Fmi3Error::Error) => Err(Failure::Error),
    }
}

/// A Co-Simulation instance of either FMI version.
pub enum FmuInstance {
    /// FMI 2.0 (boxed: the binding is a large table of function pointers).
    V2(Box<Cs2>),
    /// FMI 3.0 (boxed likewise).
    V3(Box<Cs3>),
}

impl FmuInstance {
    /// Instantiates the FMU's Co-Simulation interface (logging on, not visible).
    pub fn new(fmu: &Fmu, name: &str) -> Result<FmuInstance, FmuError> {
        fmu.require_cs_binary()?;
        log_capture::install();
        // Paths in the loader's message are named inside the FMU, not in its temporary unpacking.
        let root = format!("{}/", fmu.unpacked().display());
        let setup = |e: fmi::Error| FmuError::Setup {
            origin: fmu.origin,
            path: fmu.path.clone(),
            during: "instantiating the Co-Simulation interface".into(),
            message: with_log(&e.to_string().replace(&root, "")),
        };
        Ok(match &fmu.import {
            Import::V2(i) => FmuInstance::V2(Box::new(
                i.instantiate_cs(name, false, true).map_err(setup)?,
            )),
            Import::V3(i) => FmuInstance::V3(Box::new(
                i.instantiate_cs(name, false, true, false, false, &[])
                    .map_err(setup)?,
            )),
        })
    }

    /// Sets real (Float64) variables.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => from2(i.set_real(vrs, values)),
            FmuInstance::V3(i) => from3(i.set_float64(vrs, values)),
        }
    }

    /// Reads real (Float64) variables into `out`.
    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => from2(i.get_real(vrs, out)),
            FmuInstance::V3(i) => from3(i.get_float64(vrs, out)),
        }
    }

    /// Sets integer (Int32) variables.
    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => from2(i.set_integer(vrs, values)),
            FmuInstance::V3(i) => from3(i.set_int32(vrs, values)),
        }
    }

    /// Enters initialisation mode at `start_time` (no tolerance, no stop time).
    pub fn enter_initialization(&mut self, start_time: f64) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => from2(fmi::traits::FmiInstance::enter_initialization_mode(
                &mut **i, None, start_time, None,
            )),
            FmuInstance::V3(i) => from3(fmi::traits::FmiInstance::enter_initialization_mode(
                &mut **i, None, start_time, None,
            )),
        }
    }

    /// Leaves initialisation mode (FMI 3: into Step Mode, events not used).
    pub fn exit_initialization(&mut self) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => {
                from2(fmi::traits::FmiInstance::exit_initialization_mode(&mut **i))
            }
            FmuInstance::V3(i) => {
                from3(fmi::traits::FmiInstance::exit_initialization_mode(&mut **i))
            }
        }
    }

    /// One communication step `[t, t + h]`.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => from2(i.do_step(t, h, true)),
            FmuInstance::V3(i) => {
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
            FmuInstance::V2(i) => i.get_fmu_state().map(SavedState).map_err(failure2),
            FmuInstance::V3(_) => Err(Failure::Error),
        }
    }

    /// Restores a state this instance saved (FMI 2 only, as [`FmuInstance::save_state`]).
    pub fn restore_state(&mut self, state: &SavedState) -> Result<StepCode, Failure> {
        match self {
            FmuInstance::V2(i) => from2(i.set_fmu_state(&state.0).into()),
            FmuInstance::V3(_) => Err(Failure::Error),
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
