//! The Model Exchange calls of [`FmuInstance`]: time, continuous states,
//! derivatives, event indicators and the mode changes of event handling.
//! A Co-Simulation instance answers `Error` to each (mannhil never asks one).

use fmi::EventFlags;
use fmi::traits::FmiModelExchange as _;

use super::{Failure, FmuInstance, StepCode, failure2, failure3, from2, from3};

/// Calls `$call` on a Model Exchange instance, converting the status.
macro_rules! on_me {
    ($self:expr, $i:ident => $call:expr) => {
        match $self {
            FmuInstance::Me2($i) => from2($call),
            FmuInstance::Me3($i) => from3($call),
            FmuInstance::Cs2(_) | FmuInstance::Cs3(_) => Err(Failure::Error),
        }
    };
}

impl FmuInstance {
    /// Sets the independent variable (`setTime`).
    #[inline]
    pub fn set_time(&mut self, t: f64) -> Result<StepCode, Failure> {
        on_me!(self, i => i.set_time(t))
    }

    /// Sets the continuous states (`setContinuousStates`).
    #[inline]
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<StepCode, Failure> {
        on_me!(self, i => i.set_continuous_states(x))
    }

    /// Reads the continuous states (`getContinuousStates`).
    #[inline]
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<StepCode, Failure> {
        on_me!(self, i => i.get_continuous_states(x))
    }

    /// Reads the state derivatives (FMI 2 `getDerivatives`, FMI 3 `getContinuousStateDerivatives`).
    #[inline]
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<StepCode, Failure> {
        on_me!(self, i => i.get_continuous_state_derivatives(dx))
    }

    /// Reads the event indicators (`getEventIndicators`); none to read is a no-op.
    #[inline]
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<StepCode, Failure> {
        if z.is_empty() {
            return Ok(StepCode::Ok);
        }
        let computed = match self {
            FmuInstance::Me2(i) => i.get_event_indicators(z).map_err(failure2),
            FmuInstance::Me3(i) => i.get_event_indicators(z).map_err(failure3),
            FmuInstance::Cs2(_) | FmuInstance::Cs3(_) => Err(Failure::Error),
        }?;
        // The fmi crate answers Discard as Ok(false).
        if computed {
            Ok(StepCode::Ok)
        } else {
            Err(Failure::Discard)
        }
    }

    /// Tells the FMU that an integrator step is complete (`completedIntegratorStep`);
    /// returns whether it asks for Event Mode, and `Terminate` when it asks to stop.
    #[inline]
    pub fn completed_integrator_step(&mut self) -> Result<(StepCode, bool), Failure> {
        let (mut enter, mut terminate) = (false, false);
        let code =
            on_me!(self, i => i.completed_integrator_step(true, &mut enter, &mut terminate))?;
        if terminate {
            return Err(Failure::Terminate);
        }
        Ok((code, enter))
    }

    /// Enters Event Mode (`enterEventMode`).
    pub fn enter_event_mode(&mut self) -> Result<StepCode, Failure> {
        on_me!(self, i => i.enter_event_mode())
    }

    /// One event iteration (FMI 2 `newDiscreteStates`, FMI 3
    /// `updateDiscreteStates`); `flags` are reset first, then filled.
    pub fn update_discrete_states(&mut self, flags: &mut EventFlags) -> Result<StepCode, Failure> {
        flags.reset();
        let code = on_me!(self, i => i.update_discrete_states(flags))?;
        if flags.terminate_simulation {
            return Err(Failure::Terminate);
        }
        Ok(code)
    }

    /// Leaves Event Mode for Continuous-Time Mode (`enterContinuousTimeMode`).
    pub fn enter_continuous_time_mode(&mut self) -> Result<StepCode, Failure> {
        on_me!(self, i => i.enter_continuous_time_mode())
    }
}
