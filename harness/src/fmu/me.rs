//! Model Exchange: mannhil integrates the FMU's continuous states itself,
//! with the built-in plant's scheme (docs/model.md): classic RK4 in
//! `plant.substeps` equal sub-steps of `h / substeps` per control period,
//! input and command held. The FMU gives the derivatives at each stage.
//!
//! Events follow the standard. After initialisation, and at every event,
//! the discrete states are updated until none changes; then Continuous-Time
//! Mode resumes. A time event strictly inside a sub-step splits it there; one
//! within [`SNAP`] sub-steps of a sub-step end is handled at that end, at the
//! event's own time. State events are sign changes of the event indicators
//! between sub-step ends, handled at the end: there is no root finding. Step
//! events come from `completedIntegratorStep`. After setup nothing allocates.

use fmi::EventFlags;

use super::instance::{Failure, FmuInstance, StepCode};

/// How close to a sub-step end, in sub-steps, a time event is handled at that end.
pub const SNAP: f64 = 1e-9;

/// Event iterations at one time instant before mannhil gives up.
const MAX_ITERATIONS: usize = 100;

/// An FMI call in a Model Exchange period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    /// `setTime`.
    SetTime,
    /// `setContinuousStates`.
    SetStates,
    /// `getContinuousStates`.
    GetStates,
    /// FMI 2 `getDerivatives`, FMI 3 `getContinuousStateDerivatives`.
    Derivatives,
    /// `getEventIndicators`.
    EventIndicators,
    /// `completedIntegratorStep`.
    Completed,
    /// `enterEventMode`.
    EnterEventMode,
    /// FMI 2 `newDiscreteStates`, FMI 3 `updateDiscreteStates`.
    UpdateDiscrete,
    /// `enterContinuousTimeMode`.
    EnterContinuous,
}

impl Call {
    /// The function's name in FMI 3 (`v3`) or FMI 2.
    pub fn name(self, v3: bool) -> &'static str {
        match (self, v3) {
            (Call::SetTime, false) => "fmi2SetTime",
            (Call::SetTime, true) => "fmi3SetTime",
            (Call::SetStates, false) => "fmi2SetContinuousStates",
            (Call::SetStates, true) => "fmi3SetContinuousStates",
            (Call::GetStates, false) => "fmi2GetContinuousStates",
            (Call::GetStates, true) => "fmi3GetContinuousStates",
            (Call::Derivatives, false) => "fmi2GetDerivatives",
            (Call::Derivatives, true) => "fmi3GetContinuousStateDerivatives",
            (Call::EventIndicators, false) => "fmi2GetEventIndicators",
            (Call::EventIndicators, true) => "fmi3GetEventIndicators",
            (Call::Completed, false) => "fmi2CompletedIntegratorStep",
            (Call::Completed, true) => "fmi3CompletedIntegratorStep",
            (Call::EnterEventMode, false) => "fmi2EnterEventMode",
            (Call::EnterEventMode, true) => "fmi3EnterEventMode",
            (Call::UpdateDiscrete, false) => "fmi2NewDiscreteStates",
            (Call::UpdateDiscrete, true) => "fmi3UpdateDiscreteStates",
            (Call::EnterContinuous, false) => "fmi2EnterContinuousTimeMode",
            (Call::EnterContinuous, true) => "fmi3EnterContinuousTimeMode",
        }
    }
}

/// A call that failed while the FMU advanced: which call, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CallFailure {
    /// The FMI function, e.g. `fmi3UpdateDiscreteStates`.
    pub call: &'static str,
    /// Its status, or `terminateSimulation`.
    pub failure: Failure,
}

/// `Warning` when either is.
fn worst(a: StepCode, b: StepCode) -> StepCode {
    if a == StepCode::Warning { a } else { b }
}

/// Whether any event indicator changed sign (`z > 0` to `z <= 0` or back).
fn crossed(before: &[f64], after: &[f64]) -> bool {
    (before.iter().zip(after)).any(|(a, b)| (*a > 0.0) != (*b > 0.0))
}

/// `out = x + c k`.
#[inline]
fn axpy_to(out: &mut [f64], x: &[f64], c: f64, k: &[f64]) {
    for ((o, xi), ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + c * ki;
    }
}

/// The integrator of one Model Exchange instance, with its buffers.
pub struct MeIntegrator {
    v3: bool,
    substeps: usize,
    x: Vec<f64>,
    stage: Vec<f64>,
    k: [Vec<f64>; 4],
    z: Vec<f64>,
    z_before: Vec<f64>,
    flags: EventFlags,
    next_event: Option<f64>,
}

impl MeIntegrator {
    /// Takes an instance just out of initialisation (in Event Mode): settles
    /// its discrete states and enters Continuous-Time Mode. `n` continuous
    /// states, `nz` event indicators, `substeps` RK4 steps per period.
    pub fn start(
        inst: &mut FmuInstance,
        v3: bool,
        n: usize,
        nz: usize,
        substeps: usize,
    ) -> Result<(MeIntegrator, StepCode), CallFailure> {
        let mut me = MeIntegrator {
            v3,
            substeps: substeps.max(1),
            x: vec![0.0; n],
            stage: vec![0.0; n],
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            z: vec![0.0; nz],
            z_before: vec![0.0; nz],
            flags: EventFlags::default(),
            next_event: None,
        };
        let code = me.settle(inst)?;
        Ok((me, code))
    }

    /// The next time event the FMU announced, s.
    pub fn next_event(&self) -> Option<f64> {
        self.next_event
    }

    /// Restores the announced time event (after the FMU state was restored).
    pub fn set_next_event(&mut self, next_event: Option<f64>) {
        self.next_event = next_event;
    }

    fn at(&self, call: Call) -> impl Fn(Failure) -> CallFailure + use<> {
        let call = call.name(self.v3);
        move |failure| CallFailure { call, failure }
    }

    /// Updates the discrete states until none changes, enters Continuous-Time
    /// Mode, and reads the continuous states and event indicators.
    fn settle(&mut self, inst: &mut FmuInstance) -> Result<StepCode, CallFailure> {
        let update = self.at(Call::UpdateDiscrete);
        let mut code = StepCode::Ok;
        for _ in 0..MAX_ITERATIONS {
            code = worst(
                code,
                inst.update_discrete_states(&mut self.flags)
                    .map_err(&update)?,
            );
            if self.flags.discrete_states_need_update {
                continue;
            }
            self.next_event = self.flags.next_event_time;
            let enter = inst.enter_continuous_time_mode();
            code = worst(code, enter.map_err(self.at(Call::EnterContinuous))?);
            let states = inst.get_continuous_states(&mut self.x);
            code = worst(code, states.map_err(self.at(Call::GetStates))?);
            let z = inst.get_event_indicators(&mut self.z_before);
            return Ok(worst(code, z.map_err(self.at(Call::EventIndicators))?));
        }
        Err(update(Failure::Unsettled))
    }

    /// Handles an event at `t`: Event Mode, then [`MeIntegrator::settle`].
    fn event(&mut self, inst: &mut FmuInstance, t: f64) -> Result<StepCode, CallFailure> {
        let code = inst.set_time(t).map_err(self.at(Call::SetTime))?;
        let enter = inst
            .enter_event_mode()
            .map_err(self.at(Call::EnterEventMode))?;
        Ok(worst(worst(code, enter), self.settle(inst)?))
    }

    /// Integrates `[t0, t0 + h]` with the inputs the caller set held.
    pub fn period(
        &mut self,
        inst: &mut FmuInstance,
        t0: f64,
        h: f64,
    ) -> Result<StepCode, CallFailure> {
        let dt = h / self.substeps as f64;
        // Read back, so that a restored FMU state or a re-initialisation is followed.
        let mut code =
            (inst.get_continuous_states(&mut self.x)).map_err(self.at(Call::GetStates))?;
        let mut t = t0;
        for i in 1..=self.substeps {
            let end = if i == self.substeps {
                t0 + h
            } else {
                t0 + i as f64 * dt
            };
            let (c, reached) = self.substep(inst, t, end.max(t), dt)?;
            code = worst(code, c);
            t = reached;
        }
        Ok(code)
    }

    /// One sub-step `[start, end]` of nominal length `dt`, split at time
    /// events strictly inside it; returns the time reached.
    fn substep(
        &mut self,
        inst: &mut FmuInstance,
        start: f64,
        end: f64,
        dt: f64,
    ) -> Result<(StepCode, f64), CallFailure> {
        let (mut t, mut code) = (start, StepCode::Ok);
        loop {
            let split = (self.next_event).filter(|&te| te > t && te < end - SNAP * dt);
            let (to, len) = match split {
                Some(te) => (te, te - t),
                // An unsplit sub-step has exactly the built-in plant's length.
                None if t == start => (end, dt),
                None => (end, end - t),
            };
            code = worst(code, self.rk4(inst, t, to, len)?);
            let (c, reached) = self.complete(inst, to, dt)?;
            code = worst(code, c);
            t = reached;
            if split.is_none() {
                return Ok((code, t));
            }
        }
    }

    /// After an integrator step ending at `t`: `completedIntegratorStep`, the
    /// event indicators, and any step, state or time event; returns the time reached.
    fn complete(
        &mut self,
        inst: &mut FmuInstance,
        t: f64,
        dt: f64,
    ) -> Result<(StepCode, f64), CallFailure> {
        let mut code = inst.set_time(t).map_err(self.at(Call::SetTime))?;
        let set = inst.set_continuous_states(&self.x);
        code = worst(code, set.map_err(self.at(Call::SetStates))?);
        let (c, step_event) =
            (inst.completed_integrator_step()).map_err(self.at(Call::Completed))?;
        code = worst(code, c);
        let z = inst.get_event_indicators(&mut self.z);
        code = worst(code, z.map_err(self.at(Call::EventIndicators))?);
        let time_event = (self.next_event).filter(|&te| te <= t + SNAP * dt);
        if step_event || time_event.is_some() || crossed(&self.z_before, &self.z) {
            // The FMU is told the event's own time, so that it sees its time event reached.
            let at = time_event.map_or(t, |te| te.max(t));
            return Ok((worst(code, self.event(inst, at)?), at));
        }
        std::mem::swap(&mut self.z, &mut self.z_before);
        Ok((code, t))
    }

    /// One classic RK4 step of length `len` from `t0` to `t1` (the stage times).
    #[inline]
    fn rk4(
        &mut self,
        inst: &mut FmuInstance,
        t0: f64,
        t1: f64,
        len: f64,
    ) -> Result<StepCode, CallFailure> {
        let [k1, k2, k3, k4] = &mut self.k;
        let (x, stage) = (&mut self.x, &mut self.stage);
        let (mid, v3) = (t0 + 0.5 * len, self.v3);
        let d = |inst: &mut FmuInstance, t: f64, state: &[f64], out: &mut [f64]| {
            derivatives(inst, v3, t, state, out)
        };
        let mut code = d(inst, t0, x, k1)?;
        axpy_to(stage, x, 0.5 * len, k1);
        code = worst(code, d(inst, mid, stage, k2)?);
        axpy_to(stage, x, 0.5 * len, k2);
        code = worst(code, d(inst, mid, stage, k3)?);
        axpy_to(stage, x, len, k3);
        code = worst(code, d(inst, t1, stage, k4)?);
        for i in 0..x.len() {
            x[i] += len / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        Ok(code)
    }
}

/// The derivatives at time `t` and continuous states `state`, into `out`.
#[inline]
fn derivatives(
    inst: &mut FmuInstance,
    v3: bool,
    t: f64,
    state: &[f64],
    out: &mut [f64],
) -> Result<StepCode, CallFailure> {
    let fail = |call: Call| {
        move |failure| CallFailure {
            call: call.name(v3),
            failure,
        }
    };
    let a = inst.set_time(t).map_err(fail(Call::SetTime))?;
    let b = inst
        .set_continuous_states(state)
        .map_err(fail(Call::SetStates))?;
    let c = inst.get_derivatives(out).map_err(fail(Call::Derivatives))?;
    Ok(worst(worst(a, b), c))
}

#[cfg(test)]
mod tests {
    use super::{Call, crossed};

    #[test]
    fn a_sign_change_either_way_is_a_state_event_and_zero_counts_as_not_positive() {
        assert!(crossed(&[1.0, 2.0], &[1.0, -2.0]));
        assert!(crossed(&[-1.0], &[0.5]));
        assert!(crossed(&[1.0], &[0.0]));
        assert!(!crossed(&[0.0], &[-1.0]));
        assert!(!crossed(&[], &[]));
    }

    #[test]
    fn calls_are_named_as_each_version_spells_them() {
        assert_eq!(Call::Derivatives.name(false), "fmi2GetDerivatives");
        assert_eq!(
            Call::Derivatives.name(true),
            "fmi3GetContinuousStateDerivatives"
        );
        assert_eq!(Call::UpdateDiscrete.name(false), "fmi2NewDiscreteStates");
    }
}
