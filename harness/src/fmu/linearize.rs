//! `mannhil fmu linearize`: the nominal `a`, `b`, `b_r` of an FMU at its
//! operating point, by central differences of one communication step.
//!
//! Each perturbed evaluation is a fresh instance started at `x_op ± δ e_j`
//! (the state variables' start values) with `u_op ± δ e_j` or `s_op ± δ`,
//! stepped once over `h`. That gives the one-period maps `Φ = ∂x(h)/∂x₀`,
//! `Γ = ∂x(h)/∂u`, `Γ_r = ∂x(h)/∂s` of the zero-order-hold discretisation;
//! the continuous matrices follow from `A = log(Φ)/h` and
//! `B = (h Ψ)⁻¹ Γ` with `Ψ = Σ (A h)^k/(k+1)!` (both by their series, which
//! converge fast because `A h` is small at control rates). Needs no
//! get/set-state or directional-derivative support, only settable state start values.

use nalgebra::DMatrix;

use super::FmuError;
use super::describe::Fmu;
use super::instance::{Failure, last_log, report_warning};
use super::mapping::{FmuMapping, Resolved};
use super::plant::{input_vrs, output_vrs, start_instance};

/// Terms of the series for `log(Φ)` and `Ψ`.
const SERIES_TERMS: usize = 30;

/// The linearisation of an FMU at an operating point.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// `A` (n×n).
    pub a: DMatrix<f64>,
    /// `B` (n×m).
    pub b: DMatrix<f64>,
    /// `B_r` (n); zero when no command is mapped.
    pub b_r: Vec<f64>,
}

impl Linearization {
    /// `a`, `b`, `b_r` as `[plant]` TOML lines, ready to paste.
    pub fn to_toml(&self) -> String {
        let rows = |m: &DMatrix<f64>| {
            let rows: Vec<String> = (0..m.nrows())
                .map(|i| format!("[{}]", join(m.row(i).iter().copied())))
                .collect();
            format!("[{}]", rows.join(", "))
        };
        format!(
            "a = {}\nb = {}\nb_r = [{}]\n",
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

/// One step from `x0` with inputs `inputs` (`u`, then `s`): `x(h)`.
fn step(fmu: &Fmu, r: &Resolved, x0: &[f64], inputs: &[f64], h: f64) -> Result<Vec<f64>, FmuError> {
    let mut inst = start_instance(fmu, r, Some(x0), inputs)?;
    let fail = |during: &str, f: Failure| FmuError::Setup {
        origin: fmu.origin,
        path: fmu.path.clone(),
        during: during.to_string(),
        message: format!("{}: {}", f.name(), last_log()),
    };
    report_warning(inst.do_step(0.0, h).map_err(|f| fail("doStep", f))?);
    let vrs = output_vrs(r);
    let mut out = vec![0.0; vrs.len()];
    report_warning(
        inst.get_reals(&vrs, &mut out)
            .map_err(|f| fail("reading x", f))?,
    );
    out.truncate(r.states.len());
    Ok(out)
}

/// Linearises `fmu` under `mapping` at `x_op` with `u = 0`, `s = 0`, over
/// one period `h`, perturbing by `delta`.
pub fn linearize(
    fmu: &Fmu,
    mapping: &FmuMapping,
    x_op: &[f64],
    h: f64,
    delta: f64,
) -> Result<Linearization, FmuError> {
    let r = mapping.resolve(&fmu.description)?;
    if !r.states_settable {
        return Err(FmuError::Missing {
            key: "plant.mapping.states with settable start values",
            hint: " to linearize (each perturbed run starts from a chosen state)",
        });
    }
    let n = r.states.len();
    let (in_vrs, m) = input_vrs(&r);
    let n_in = in_vrs.len();
    let inputs0 = vec![0.0; n_in];
    let mut phi = DMatrix::zeros(n, n);
    let mut gamma = DMatrix::zeros(n, n_in);
    for j in 0..n {
        let (mut plus, mut minus) = (x_op.to_vec(), x_op.to_vec());
        plus[j] += delta;
        minus[j] -= delta;
        let d = diff(
            &step(fmu, &r, &plus, &inputs0, h)?,
            &step(fmu, &r, &minus, &inputs0, h)?,
            delta,
        );
        phi.set_column(j, &d);
    }
    for j in 0..n_in {
        let (mut plus, mut minus) = (inputs0.clone(), inputs0.clone());
        plus[j] += delta;
        minus[j] -= delta;
        let d = diff(
            &step(fmu, &r, x_op, &plus, h)?,
            &step(fmu, &r, x_op, &minus, h)?,
            delta,
        );
        gamma.set_column(j, &d);
    }
    let a = log_series(&phi) / h;
    let psi = psi_series(&(&a * h));
    let psi_inv = psi
        .try_inverse()
        .expect("Ψ = I + O(Ah) is invertible for small A h");
    let g = &psi_inv * gamma / h;
    let b = g.columns(0, m).into_owned();
    let b_r = if n_in > m {
        g.column(m).iter().copied().collect()
    } else {
        vec![0.0; n]
    };
    Ok(Linearization { a, b, b_r })
}

fn diff(plus: &[f64], minus: &[f64], delta: f64) -> nalgebra::DVector<f64> {
    nalgebra::DVector::from_iterator(
        plus.len(),
        plus.iter().zip(minus).map(|(p, m)| (p - m) / (2.0 * delta)),
    )
}

/// `log(Φ) = Σ_{k≥1} (-1)^{k+1} (Φ - I)^k / k`.
fn log_series(phi: &DMatrix<f64>) -> DMatrix<f64> {
    let n = phi.nrows();
    let e = phi - DMatrix::identity(n, n);
    let mut term = e.clone();
    let mut sum = DMatrix::zeros(n, n);
    for k in 1..=SERIES_TERMS {
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        sum += &term * (sign / k as f64);
        term = &term * &e;
    }
    sum
}

/// `Ψ = Σ_{k≥0} M^k / (k+1)!` for `M = A h`.
fn psi_series(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let mut term = DMatrix::identity(n, n);
    let mut sum = DMatrix::zeros(n, n);
    let mut fact = 1.0;
    for k in 0..SERIES_TERMS {
        fact *= (k + 1) as f64;
        sum += &term / fact;
        term = &term * m;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `exp(M)` by its Taylor series (small `M`).
    fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
        let n = m.nrows();
        let (mut term, mut sum) = (DMatrix::identity(n, n), DMatrix::identity(n, n));
        for k in 1..40 {
            term = &term * m / k as f64;
            sum += &term;
        }
        sum
    }

    #[test]
    fn the_series_invert_the_zero_order_hold_discretisation() {
        // A singular A (an integrator state), as the B747's is.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, -0.5, 2.0, 0.0, -3.0, -0.7]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.3, -1.2]);
        let h = 1e-3;
        let phi = expm(&(&a * h));
        let gamma = &psi_series(&(&a * h)) * &b * h;
        let a_back = log_series(&phi) / h;
        assert!((&a_back - &a).amax() < 1e-9, "{a_back} vs {a}");
        let b_back = psi_series(&(&a_back * h)).try_inverse().unwrap() * gamma / h;
        assert!((&b_back - &b).amax() < 1e-9, "{b_back} vs {b}");
    }
}
