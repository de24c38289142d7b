//! [`Method::FmuState`](super::Method::FmuState): the states cannot be set,
//! before initialisation or after it (FMI 2.0 then allows only inputs and
//! tunable parameters), so saved FMU states reach the perturbations instead.
//! From the saved operating point, input `j` held at `±δ` for `k` periods moves x to
//! `x_op ± d`; one more period with zero input from there measures `Φ d`.
//! Mirrored pairs cancel the even terms, as central differences do.

use nalgebra::{DMatrix, DVector};

use super::{HOLDS, Maps, Probe};
use crate::fmu::FmuError;
use crate::fmu::plant::{Saved, Stepper};

/// From `op` (at t = 0): input `j` at `amplitude` for `hold` periods, then
/// one period at zero. Returns x after the hold and after that period.
fn excursion(
    p: &Probe,
    inst: &mut Stepper,
    op: &Saved,
    j: usize,
    amplitude: f64,
    hold: usize,
) -> Result<(DVector<f64>, DVector<f64>), FmuError> {
    p.restore(inst, op)?;
    let w = p.pulse(j, amplitude);
    let mut x = p.read_x(inst)?;
    for k in 0..hold {
        x = p.step(inst, k as f64 * p.h, &w)?;
    }
    let next = p.step(inst, hold as f64 * p.h, &vec![0.0; p.n_in])?;
    Ok((x, next))
}

/// `Φ − I` by a fit over the excursions, `Γ` from the one-period holds.
pub(super) fn maps(p: &Probe, delta: f64) -> Result<Maps, FmuError> {
    let mut inst = p.start(None, &vec![0.0; p.n_in])?;
    let x_op = p.read_x(&mut inst)?;
    let op = p.save(&mut inst)?;
    let n = x_op.len();
    let cols = p.n_in * HOLDS.len();
    let (mut dev, mut moved) = (DMatrix::zeros(n, cols), DMatrix::zeros(n, cols));
    let mut gamma = DMatrix::zeros(n, p.n_in);
    for j in 0..p.n_in {
        for (k, &hold) in HOLDS.iter().enumerate() {
            let (a_plus, b_plus) = excursion(p, &mut inst, &op, j, delta, hold)?;
            let (a_minus, b_minus) = excursion(p, &mut inst, &op, j, -delta, hold)?;
            let d = &a_plus - &a_minus;
            moved.set_column(j * HOLDS.len() + k, &(b_plus - b_minus - &d));
            if hold == 1 {
                gamma.set_column(j, &(&d / (2.0 * delta)));
            }
            dev.set_column(j * HOLDS.len() + k, &d);
        }
    }
    let (e, residual) = p.fit(&dev, &moved)?;
    Ok(Maps {
        x_op: x_op.iter().copied().collect(),
        e,
        gamma,
        residual: Some(residual),
    })
}
