//! `mannhil fmu linearize`: the nominal `a`, `b`, `b_r` of an FMU at its
//! operating point, from the one-period maps `Φ = ∂x(h)/∂x₀`, `Γ = ∂x(h)/∂(u, s)`
//! of the zero-order-hold discretisation (series.rs turns them into `A`, `B`).
//!
//! Three ways to measure them, chosen by what the FMU supports:
//! - [`Method::StartValues`]: the states take start values. Each perturbed run
//!   is a fresh instance started at `x_op ± δ e_j`, stepped once (start.rs).
//! - [`Method::FmuState`]: the states cannot be set, but FMI 2 get/set FMU
//!   state is declared. Held input steps move x off the operating point; each
//!   excursion is saved and stepped once, mirrored excursions cancel the even terms (restore.rs).
//! - [`Method::Identification`]: neither. One run from the FMU's own start
//!   takes input doublets, and a least-squares fit gives `Φ`, `Γ` (identify.rs).
//!
//! Directional derivatives are not used: for Co-Simulation they give partial
//! derivatives at one communication point (outputs by inputs), not the
//! one-period maps, and `fmi` 0.8 binds none for FMI 3.
//! Every method runs at `δ` and `δ/2`; the largest difference is the error estimate.

mod identify;
mod restore;
mod series;
mod start;

use nalgebra::{DMatrix, DVector};

use super::FmuError;
use super::describe::{FmiVersion, Fmu, Interface};
use super::instance::{Failure, last_log, report_warning};
use super::mapping::{FmuMapping, Resolved};
use super::plant::{SETTING_X0, Saved, Stepper, input_vrs, output_vrs, start_instance};

/// Held-step lengths, in periods, of the excitation that moves x off the operating point.
const HOLDS: [usize; 3] = [1, 10, 100];

/// How the one-period maps were measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Central differences from perturbed start values.
    StartValues,
    /// Central differences around excursions saved with get/set FMU state.
    FmuState,
    /// A least-squares fit to one run with small input doublets.
    Identification,
}

impl Method {
    /// The method as `fmu linearize` names it.
    pub fn name(self) -> &'static str {
        match self {
            Method::StartValues => "start-values",
            Method::FmuState => "fmu-state",
            Method::Identification => "identification",
        }
    }

    /// What it does, in a few words.
    fn what(self) -> &'static str {
        match self {
            Method::StartValues => "central differences from perturbed start values",
            Method::FmuState => "central differences around saved FMU states",
            Method::Identification => "a least-squares fit to small input doublets",
        }
    }
}

/// The linearisation of an FMU at an operating point.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// `A` (n×n).
    pub a: DMatrix<f64>,
    /// `B` (n×m).
    pub b: DMatrix<f64>,
    /// `B_r` (n); zero when no command is mapped.
    pub b_r: Vec<f64>,
    /// How `Φ`, `Γ` were measured.
    pub method: Method,
    /// Why that method: what the FMU supports.
    pub reason: String,
    /// The operating point: `plant.x0` or where the FMU starts.
    pub x_op: Vec<f64>,
    /// The largest difference of any entry of `a`, `b`, `b_r` between `δ` and `δ/2`.
    pub error: f64,
    /// The fit's relative residual (identification and fmu-state; none for start-values).
    pub residual: Option<f64>,
}

impl Linearization {
    /// `# method`, `# error` comment lines, then `a`, `b`, `b_r` as `[plant]` TOML lines.
    pub fn to_toml(&self) -> String {
        let rows = |m: &DMatrix<f64>| {
            let rows: Vec<String> = (0..m.nrows())
                .map(|i| format!("[{}]", join(m.row(i).iter().copied())))
                .collect();
            format!("[{}]", rows.join(", "))
        };
        let residual = (self.residual)
            .map(|r| format!(", relative fit residual {r:.2e}"))
            .unwrap_or_default();
        format!(
            "# method: {}, {}\n# because {}\n# error estimate: max |delta - delta/2| over a, b, b_r = {:.2e}{residual}\na = {}\nb = {}\nb_r = [{}]\n",
            self.method.name(),
            self.method.what(),
            self.reason,
            self.error,
            rows(&self.a),
            rows(&self.b),
            join(self.b_r.iter().copied())
        )
    }
}

fn join(values: impl Iterator<Item = f64>) -> String {
    values
        .map(|v| format!("{:.9e}", clean(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Rounds values that are zero up to the differencing noise to 0.
fn clean(v: f64) -> f64 {
    if v.abs() < 1e-9 { 0.0 } else { v }
}

/// What a method measured: `x_op`, `E = Φ − I`, `Γ` (columns `u`, then `s`), the fit residual.
struct Maps {
    x_op: Vec<f64>,
    e: DMatrix<f64>,
    gamma: DMatrix<f64>,
    residual: Option<f64>,
}

/// The FMU under a resolved mapping, with the calls every method makes.
struct Probe<'a> {
    fmu: &'a Fmu,
    r: Resolved,
    h: f64,
    /// RK4 sub-steps per period of a Model Exchange FMU.
    substeps: usize,
    /// `u`, then `s`.
    n_in: usize,
    /// What the FMU lacks for start values, for messages.
    lacks: String,
}

impl Probe<'_> {
    fn fail(&self, during: &str, f: Failure) -> FmuError {
        FmuError::Setup {
            origin: self.fmu.origin,
            path: self.fmu.path.clone(),
            during: during.to_string(),
            message: format!("{}: {}", f.name(), last_log()),
        }
    }

    /// Instantiates and initialises the FMU at `x0` with `inputs` (`u`, then `s`).
    fn start(&self, x0: Option<&[f64]>, inputs: &[f64]) -> Result<Stepper, FmuError> {
        start_instance(self.fmu, &self.r, x0, inputs, self.substeps)
    }

    /// Reads the state `x`.
    fn read_x(&self, inst: &mut Stepper) -> Result<DVector<f64>, FmuError> {
        let vrs = output_vrs(&self.r);
        let mut out = vec![0.0; vrs.len()];
        report_warning(
            (inst.inst)
                .get_reals(&vrs, &mut out)
                .map_err(|f| self.fail("reading x", f))?,
        );
        Ok(DVector::from_iterator(
            self.r.states.len(),
            out.into_iter().take(self.r.states.len()),
        ))
    }

    /// Sets `inputs` (`u`, then `s`), steps `[t, t + h]` and reads `x`.
    fn step(&self, inst: &mut Stepper, t: f64, inputs: &[f64]) -> Result<DVector<f64>, FmuError> {
        let (vrs, _) = input_vrs(&self.r);
        report_warning(
            (inst.inst)
                .set_reals(&vrs, inputs)
                .map_err(|f| self.fail("setting u and s", f))?,
        );
        report_warning(
            inst.step(t, self.h)
                .map_err(|e| self.fail(e.call, e.failure))?,
        );
        self.read_x(inst)
    }

    fn save(&self, inst: &mut Stepper) -> Result<Saved, FmuError> {
        inst.save_state()
            .map_err(|f| self.fail("fmi2GetFMUstate", f))
    }

    fn restore(&self, inst: &mut Stepper, state: &Saved) -> Result<(), FmuError> {
        report_warning(
            inst.restore_state(state)
                .map_err(|f| self.fail("fmi2SetFMUstate", f))?,
        );
        Ok(())
    }

    /// The excitation input of index `j` at `amplitude`, the others 0.
    fn pulse(&self, j: usize, amplitude: f64) -> Vec<f64> {
        let mut w = vec![0.0; self.n_in];
        w[j] = amplitude;
        w
    }

    /// Fits `targets ≈ Θ regressors` (samples as columns, each regressor row
    /// scaled to unit peak first); fails naming what the FMU lacks when the
    /// excitation does not reach every direction.
    fn fit(
        &self,
        regressors: &DMatrix<f64>,
        targets: &DMatrix<f64>,
    ) -> Result<(DMatrix<f64>, f64), FmuError> {
        let q = regressors.nrows();
        let scale: Vec<f64> = (0..q).map(|i| regressors.row(i).amax()).collect();
        let scaled = DMatrix::from_fn(q, regressors.ncols(), |i, k| {
            regressors[(i, k)] / scale[i].max(f64::MIN_POSITIVE)
        });
        let svd = scaled.transpose().svd(true, true);
        let rank = svd.rank(1e-9 * svd.singular_values.max());
        if rank < q {
            // The rows past the n states (inputs, a constant) are independent by construction.
            let n = targets.nrows();
            return Err(self.unreachable(rank.saturating_sub(q - n), n));
        }
        let solved = (svd.solve(&targets.transpose(), 0.0)).expect("U and V were computed");
        let theta = DMatrix::from_fn(targets.nrows(), q, |a, i| solved[(i, a)] / scale[i]);
        let norm = targets.norm();
        let residual = if norm > 0.0 {
            (targets - &theta * regressors).norm() / norm
        } else {
            0.0
        };
        Ok((theta, residual))
    }

    /// The error when input steps move x in only `reached` of its `n` directions.
    fn unreachable(&self, reached: usize, n: usize) -> FmuError {
        FmuError::File {
            origin: self.fmu.origin,
            path: self.fmu.path.clone(),
            message: format!(
                "cannot be linearized: {}, and small steps of plant.mapping.inputs and \
                 plant.mapping.command move x in only {reached} of its {n} independent directions \
                 (every state must be reached from the inputs)",
                self.lacks
            ),
        }
    }
}

/// Linearises `fmu` under `mapping` at `x0` (`plant.x0`, else 0 or where the
/// FMU starts) with `u = 0`, `s = 0`, over one period `h` (Model Exchange:
/// `substeps` RK4 steps), perturbing by `delta`.
pub fn linearize(
    fmu: &Fmu,
    mapping: &FmuMapping,
    x0: Option<&[f64]>,
    (h, substeps): (f64, usize),
    delta: f64,
) -> Result<Linearization, FmuError> {
    let r = mapping.resolve(&fmu.description)?;
    let (in_vrs, m) = input_vrs(&r);
    let mut probe = Probe {
        fmu,
        n_in: in_vrs.len(),
        r,
        h,
        substeps,
        lacks: String::new(),
    };
    let (method, reason) = choose(&mut probe, x0)?;
    let measure = |d: f64| match method {
        Method::StartValues => start::maps(&probe, x0, d),
        Method::FmuState => restore::maps(&probe, d),
        Method::Identification => identify::maps(&probe, d),
    };
    let (full, half) = (measure(delta)?, measure(delta / 2.0)?);
    if let Some(x0) = x0.filter(|_| method != Method::StartValues) {
        check_x0(&probe, x0, &full.x_op)?;
    }
    let lin = continuous(&full, h, m, method, reason);
    let other = continuous(&half, h, m, method, String::new());
    let diff = |p: &[f64], q: &[f64]| {
        p.iter()
            .zip(q)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let error = (diff(lin.a.as_slice(), other.a.as_slice()))
        .max(diff(lin.b.as_slice(), other.b.as_slice()))
        .max(diff(&lin.b_r, &other.b_r));
    Ok(Linearization { error, ..lin })
}

/// Picks the method by what the FMU supports, and says why.
fn choose(probe: &mut Probe, x0: Option<&[f64]>) -> Result<(Method, String), FmuError> {
    let (fmu, r) = (probe.fmu, &probe.r);
    probe.lacks =
        "its states have no settable start value (initial=\"calculated\" or no start)".into();
    if r.states_settable {
        let x_op = x0.map_or_else(|| vec![0.0; r.states.len()], <[f64]>::to_vec);
        match probe.start(Some(&x_op), &vec![0.0; probe.n_in]) {
            Ok(_) => return Ok((Method::StartValues, start_values_reason(fmu))),
            Err(FmuError::Setup {
                during, message, ..
            }) if during == SETTING_X0 => {
                probe.lacks = format!(
                    "it refused its states' start values before initialisation ({message})"
                );
            }
            Err(e) => return Err(e),
        }
    }
    let d = &fmu.description;
    Ok(match (d.can_get_set_state, d.version) {
        (true, FmiVersion::V2) => (
            Method::FmuState,
            format!("{}; it declares canGetAndSetFMUstate", probe.lacks),
        ),
        (true, FmiVersion::V3) => (
            Method::Identification,
            format!(
                "{}; it declares canGetAndSetFMUState, but the fmi crate 0.8 does not bind fmi3GetFMUState",
                probe.lacks
            ),
        ),
        (false, _) => (
            Method::Identification,
            format!("{}; it does not declare canGetAndSetFMUstate", probe.lacks),
        ),
    })
}

/// Why start values: the states take them; for Model Exchange, also how it is stepped.
fn start_values_reason(fmu: &Fmu) -> String {
    let mut reason = "the states take start values".to_string();
    if fmu.interface() == Some(Interface::ModelExchange) {
        // setContinuousStates is not used: the mapped x need not be the FMU's continuous states.
        reason += " (Model Exchange: each run is integrated by mannhil's RK4 over one \
                   period, plant.substeps sub-steps; the states are set as start values, \
                   not by setContinuousStates)";
    }
    reason
}

/// With states that cannot be set, `plant.x0` must be where the FMU starts.
fn check_x0(probe: &Probe, x0: &[f64], x_op: &[f64]) -> Result<(), FmuError> {
    let close = x0.len() == x_op.len()
        && x0
            .iter()
            .zip(x_op)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + b.abs()));
    if close {
        return Ok(());
    }
    Err(FmuError::Mapping {
        key: "plant.x0".into(),
        value: format!("{x0:?}"),
        message: format!(
            "linearize cannot start the FMU there: {}, so it linearizes where the FMU starts, \
             x = {x_op:?}; drop plant.x0 or set it to that",
            probe.lacks
        ),
    })
}

/// `A`, `B`, `B_r` from the one-period maps (`m` inputs, then the command if mapped).
fn continuous(maps: &Maps, h: f64, m: usize, method: Method, reason: String) -> Linearization {
    let n = maps.e.nrows();
    let a = series::log_series(&maps.e) / h;
    let psi_inv = (series::psi_series(&(&a * h)))
        .try_inverse()
        .expect("Ψ = I + O(Ah) is invertible for small A h");
    let g = &psi_inv * &maps.gamma / h;
    let b = g.columns(0, m).into_owned();
    let b_r = if g.ncols() > m {
        g.column(m).iter().copied().collect()
    } else {
        vec![0.0; n]
    };
    Linearization {
        a,
        b,
        b_r,
        method,
        reason,
        x_op: maps.x_op.clone(),
        error: 0.0,
        residual: maps.residual,
    }
}
