//! [`Method::StartValues`](super::Method::StartValues): each perturbed
//! evaluation is a fresh instance started at `x_op ± δ e_j` (the state
//! variables' start values) with `u_op ± δ e_j` or `s_op ± δ`, stepped once.

use nalgebra::{DMatrix, DVector};

use super::{Maps, Probe};
use crate::fmu::FmuError;

/// One step from `x0` with inputs `inputs` (`u`, then `s`): `x(h)`.
fn step(p: &Probe, x0: &[f64], inputs: &[f64]) -> Result<DVector<f64>, FmuError> {
    let mut inst = p.start(Some(x0), inputs)?;
    p.step(&mut inst, 0.0, inputs)
}

/// `Φ − I` and `Γ` by central differences at `x0` (`plant.x0`, else 0).
pub(super) fn maps(p: &Probe, x0: Option<&[f64]>, delta: f64) -> Result<Maps, FmuError> {
    let n = p.r.states.len();
    let x_op = x0.map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
    let inputs0 = vec![0.0; p.n_in];
    let mut phi = DMatrix::zeros(n, n);
    let mut gamma = DMatrix::zeros(n, p.n_in);
    for j in 0..n {
        let (mut plus, mut minus) = (x_op.clone(), x_op.clone());
        plus[j] += delta;
        minus[j] -= delta;
        let d = step(p, &plus, &inputs0)? - step(p, &minus, &inputs0)?;
        phi.set_column(j, &(d / (2.0 * delta)));
    }
    for j in 0..p.n_in {
        let d = step(p, &x_op, &p.pulse(j, delta))? - step(p, &x_op, &p.pulse(j, -delta))?;
        gamma.set_column(j, &(d / (2.0 * delta)));
    }
    Ok(Maps {
        x_op,
        e: phi - DMatrix::identity(n, n),
        gamma,
        residual: None,
    })
}
