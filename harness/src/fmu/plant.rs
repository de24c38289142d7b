//! [`FmuPlant`]: an FMU advanced once per control period with `u` and `s`
//! held over the period (Co-Simulation: one `doStep`; Model Exchange: mannhil's
//! RK4, fmu/me.rs), its state read back after each period. After setup,
//! [`FmuPlant::advance`] allocates nothing: value references and values live
//! in buffers sized once.

use plant::LinearModel;

use super::FmuError;
use super::describe::{FmiVersion, Fmu};
use super::instance::{
    Failure, FmuInstance, SavedState, StepCode, last_log, report_warning, with_log,
};
use super::mapping::{FmuMapping, Resolved};
use super::me::{CallFailure, MeIntegrator};

/// A `doStep` (or the get/set around it) that ended the run.
#[derive(Debug, Clone, thiserror::Error)]
#[error("the FMU's {call} at tick {tick} (t = {t} s) returned {status}: {message}")]
pub struct StepFailure {
    /// The tick whose step failed.
    pub tick: u64,
    /// Its time, s.
    pub t: f64,
    /// The FMI call, e.g. `doStep` or `fmi3UpdateDiscreteStates`.
    pub call: &'static str,
    /// `Discard`, `Error`, `Fatal`, `terminateSimulation`, or that events did not settle.
    pub status: &'static str,
    /// The FMU's last log message.
    pub message: String,
}

/// The `during` of the setup error when the FMU refuses the states' start values.
pub(crate) const SETTING_X0: &str = "setting plant.x0 as start values";

/// A saved FMU state and the time event a Model Exchange FMU had announced.
pub(crate) type Saved = (SavedState, Option<f64>);

/// An initialised instance and how it advances one period.
pub(crate) struct Stepper {
    /// The instance, for getting and setting variables.
    pub inst: FmuInstance,
    /// The integrator of a Model Exchange instance.
    me: Option<MeIntegrator>,
}

impl Stepper {
    /// Advances `[t, t + h]` with the inputs set: `doStep`, or mannhil's RK4.
    #[inline]
    pub fn step(&mut self, t: f64, h: f64) -> Result<StepCode, CallFailure> {
        match &mut self.me {
            Some(me) => me.period(&mut self.inst, t, h),
            None => (self.inst.do_step(t, h)).map_err(|failure| CallFailure {
                call: "doStep",
                failure,
            }),
        }
    }

    /// Saves the FMU state, with the time event a Model Exchange FMU announced.
    pub fn save_state(&mut self) -> Result<Saved, Failure> {
        let next = self.me.as_ref().and_then(MeIntegrator::next_event);
        Ok((self.inst.save_state()?, next))
    }

    /// Restores a state [`Stepper::save_state`] saved.
    pub fn restore_state(&mut self, saved: &Saved) -> Result<StepCode, Failure> {
        if let Some(me) = &mut self.me {
            me.set_next_event(saved.1);
        }
        self.inst.restore_state(&saved.0)
    }
}

/// Instantiates and initialises one instance: parameters, then (when given)
/// the initial state as the state variables' start values, then inputs.
/// A Model Exchange instance then settles its events and integrates with
/// `substeps` RK4 steps per period.
pub(crate) fn start_instance(
    fmu: &Fmu,
    r: &Resolved,
    x0: Option<&[f64]>,
    inputs: &[f64],
    substeps: usize,
) -> Result<Stepper, FmuError> {
    let mut inst = FmuInstance::new(fmu, "mannhil-plant")?;
    let setup = |during: &str, f: Failure| FmuError::Setup {
        origin: fmu.origin,
        path: fmu.path.clone(),
        during: during.to_string(),
        message: with_log(f.name()),
    };
    let (vrs, vals): (Vec<u32>, Vec<f64>) = r.real_params.iter().copied().unzip();
    report_warning(
        inst.set_reals(&vrs, &vals)
            .map_err(|f| setup("setting the real parameters", f))?,
    );
    let (vrs, vals): (Vec<u32>, Vec<i32>) = r.int_params.iter().copied().unzip();
    report_warning(
        inst.set_integers(&vrs, &vals)
            .map_err(|f| setup("setting the integer parameters", f))?,
    );
    if let Some(x0) = x0 {
        if !r.states_settable {
            return Err(FmuError::Missing {
                key: "plant.mapping.states with start values",
                hint: " to set plant.x0 (a state variable has no settable start; drop plant.x0)",
            });
        }
        report_warning(
            inst.set_reals(&r.states, x0)
                .map_err(|f| setup(SETTING_X0, f))?,
        );
    }
    report_warning(
        inst.enter_initialization(0.0)
            .map_err(|f| setup("entering initialisation mode", f))?,
    );
    let (vrs, _) = input_vrs(r);
    report_warning(
        inst.set_reals(&vrs, inputs)
            .map_err(|f| setup("setting the inputs", f))?,
    );
    report_warning(
        inst.exit_initialization()
            .map_err(|f| setup("leaving initialisation mode", f))?,
    );
    if matches!(inst, FmuInstance::Cs2(_) | FmuInstance::Cs3(_)) {
        return Ok(Stepper { inst, me: None });
    }
    start_integrator(fmu, inst, substeps)
}

/// A Model Exchange instance just initialised: its events settled, in
/// Continuous-Time Mode, with the integrator that advances it.
fn start_integrator(
    fmu: &Fmu,
    mut inst: FmuInstance,
    substeps: usize,
) -> Result<Stepper, FmuError> {
    let d = &fmu.description;
    let v3 = d.version == FmiVersion::V3;
    let (n, nz) = (d.continuous_states, d.event_indicators);
    let started = MeIntegrator::start(&mut inst, v3, n, nz, substeps);
    let (me, code) = started.map_err(|e| FmuError::Setup {
        origin: fmu.origin,
        path: fmu.path.clone(),
        during: format!("{} after initialisation", e.call),
        message: with_log(e.failure.name()),
    })?;
    report_warning(code);
    Ok(Stepper { inst, me: Some(me) })
}

/// The value references written every step: `u`, then `s` when mapped.
pub(crate) fn input_vrs(r: &Resolved) -> (Vec<u32>, usize) {
    let mut vrs = r.inputs.clone();
    vrs.extend(r.command);
    let m = r.inputs.len();
    (vrs, m)
}

/// The value references read every step: `x`, then `f` when mapped.
pub(crate) fn output_vrs(r: &Resolved) -> Vec<u32> {
    let mut vrs = r.states.clone();
    vrs.extend(r.uncertainty);
    vrs
}

/// An FMU as the plant of a closed loop.
pub struct FmuPlant {
    instance: Stepper,
    fmu: Fmu,
    nominal: LinearModel,
    change_times: Vec<f64>,
    write_vrs: Vec<u32>,
    write: Vec<f64>,
    read_vrs: Vec<u32>,
    read: Vec<f64>,
    n: usize,
    m: usize,
    has_f: bool,
    h: f64,
    tick: u64,
    warnings: u64,
}

impl FmuPlant {
    /// Opens nothing itself: takes an opened `fmu`, checks `mapping` against
    /// it and `nominal` (the controller's model) against the mapping, and
    /// initialises one instance at `x0` (the FMU's own start values when absent).
    /// A Model Exchange FMU is integrated with `substeps` RK4 steps per period `h`.
    /// When the controller `integrates` e_I, the mapping may leave out the
    /// model's state 0 (a physical plant has none): `x0[0]` is then e_I's.
    pub fn new(
        fmu: Fmu,
        mapping: &FmuMapping,
        nominal: LinearModel,
        x0: Option<&[f64]>,
        (h, substeps): (f64, usize),
        integrates: bool,
    ) -> Result<FmuPlant, FmuError> {
        let r = mapping.resolve(&fmu.description)?;
        let (n, m) = (r.states.len(), r.inputs.len());
        // The controller integrating e_I, the FMU may leave state 0 out.
        let integrated = usize::from(integrates && nominal.n() == n + 1);
        check_dims(&nominal, n + integrated, m)?;
        if let Some(x0) = x0.filter(|x0| x0.len() != n + integrated) {
            return Err(FmuError::Dimension {
                key: "plant.x0",
                expected: format!("{} entries", n + integrated),
                got: format!("{} entries", x0.len()),
            });
        }
        let x0 = x0.map(|x0| &x0[integrated..]);
        let (write_vrs, _) = input_vrs(&r);
        let write = vec![0.0; write_vrs.len()];
        let instance = start_instance(&fmu, &r, x0, &write, substeps)?;
        let read_vrs = output_vrs(&r);
        let mut plant = FmuPlant {
            instance,
            fmu,
            nominal,
            change_times: mapping.change_times_s.clone(),
            read: vec![0.0; read_vrs.len()],
            read_vrs,
            write,
            write_vrs,
            n,
            m,
            has_f: r.uncertainty.is_some(),
            h,
            tick: 0,
            warnings: 0,
        };
        plant
            .read_outputs("getting the initial state")
            .map_err(|e| FmuError::Setup {
                origin: plant.fmu.origin,
                path: plant.fmu.path.clone(),
                during: e.call.to_string(),
                message: format!("{}: {}", e.status, e.message),
            })?;
        Ok(plant)
    }

    /// The step failure of `call`, at the current tick.
    fn fail(&self, call: &'static str, f: Failure) -> StepFailure {
        StepFailure {
            tick: self.tick,
            t: self.time(),
            call,
            status: f.name(),
            message: last_log(),
        }
    }

    fn count(&mut self, code: StepCode) {
        if code == StepCode::Warning {
            self.warnings += 1;
            report_warning(code);
        }
    }

    fn read_outputs(&mut self, call: &'static str) -> Result<(), StepFailure> {
        let code = (self.instance.inst)
            .get_reals(&self.read_vrs, &mut self.read)
            .map_err(|f| self.fail(call, f))?;
        self.count(code);
        Ok(())
    }

    /// Sets `u` (length m) and `s`, steps one period, reads the state back.
    pub fn advance(&mut self, u: &[f64], s: f64) -> Result<(), StepFailure> {
        self.write[..self.m].copy_from_slice(u);
        if let Some(slot) = self.write.get_mut(self.m) {
            *slot = s;
        }
        let code = (self.instance.inst)
            .set_reals(&self.write_vrs, &self.write)
            .map_err(|f| self.fail("setting u and s", f))?;
        self.count(code);
        let code = (self.instance)
            .step(self.time(), self.h)
            .map_err(|e| self.fail(e.call, e.failure))?;
        self.count(code);
        self.read_outputs("reading x after the step")?;
        self.tick += 1;
        Ok(())
    }

    /// The current state `x_k`.
    pub fn state(&self) -> &[f64] {
        &self.read[..self.n]
    }

    /// `f` as the FMU reports it (0 when not mapped).
    pub fn uncertainty_now(&self) -> f64 {
        if self.has_f { self.read[self.n] } else { 0.0 }
    }

    /// `t_k = k h`, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.h
    }

    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.h
    }

    /// The nominal model the controller is designed for.
    pub fn nominal(&self) -> &LinearModel {
        &self.nominal
    }

    /// `plant.mapping.change_times_s`.
    pub fn change_times(&self) -> &[f64] {
        &self.change_times
    }

    /// FMI calls that returned `Warning` so far.
    pub fn warnings(&self) -> u64 {
        self.warnings
    }
}

/// Checks `a` (n×n), `b` (n×m) and `b_r` (n) against the mapping's n and m.
fn check_dims(nominal: &LinearModel, n: usize, m: usize) -> Result<(), FmuError> {
    let shape = |r: usize, c: usize| format!("{r}x{c}");
    if nominal.a.nrows() != n {
        return Err(FmuError::Dimension {
            key: "plant.a",
            expected: shape(n, n),
            got: shape(nominal.a.nrows(), nominal.a.ncols()),
        });
    }
    if nominal.b.ncols() != m {
        return Err(FmuError::Dimension {
            key: "plant.b",
            expected: shape(n, m),
            got: shape(nominal.b.nrows(), nominal.b.ncols()),
        });
    }
    Ok(())
}
