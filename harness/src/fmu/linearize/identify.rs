//! [`Method::Identification`](super::Method::Identification), the fallback
//! when the states can be neither set nor restored: one instance from the
//! FMU's own start (the operating point, u = 0, s = 0) takes, input by input
//! and for each hold length `k`, a doublet `+δ` for `k` periods, `−δ` for `k`,
//! then 0 for `k`. The state is read through the mapped outputs every period,
//! and `Δx_k = (Φ − I)(x_k − x_op) + Γ w_k + c` is fitted by least squares
//! (`c` absorbs a drift when the start is not an equilibrium).

use nalgebra::DMatrix;

use super::{HOLDS, Maps, Probe};
use crate::fmu::FmuError;

/// The excitation: `(input index, amplitude)` per period.
fn excitation(n_in: usize, delta: f64) -> Vec<Option<(usize, f64)>> {
    let mut seq = Vec::new();
    for j in 0..n_in {
        for &hold in &HOLDS {
            seq.extend(std::iter::repeat_n(Some((j, delta)), hold));
            seq.extend(std::iter::repeat_n(Some((j, -delta)), hold));
            seq.extend(std::iter::repeat_n(None, hold));
        }
    }
    seq
}

/// `Φ − I` and `Γ` fitted to one excited run.
pub(super) fn maps(p: &Probe, delta: f64) -> Result<Maps, FmuError> {
    let zeros = vec![0.0; p.n_in];
    let mut inst = p.start(None, &zeros)?;
    let x_op = p.read_x(&mut inst)?;
    let n = x_op.len();
    let seq = excitation(p.n_in, delta);
    let q = n + p.n_in + 1;
    let mut regressors = DMatrix::zeros(q, seq.len());
    let mut targets = DMatrix::zeros(n, seq.len());
    let mut x = x_op.clone();
    for (k, pulse) in seq.iter().enumerate() {
        let w = pulse.map_or_else(|| zeros.clone(), |(j, a)| p.pulse(j, a));
        let next = p.step(&mut inst, k as f64 * p.h, &w)?;
        let mut column = regressors.column_mut(k);
        column.rows_mut(0, n).copy_from(&(&x - &x_op));
        column.rows_mut(n, p.n_in).copy_from_slice(&w);
        column[q - 1] = 1.0;
        targets.set_column(k, &(&next - &x));
        x = next;
    }
    let (theta, residual) = p.fit(&regressors, &targets)?;
    Ok(Maps {
        x_op: x_op.iter().copied().collect(),
        e: theta.columns(0, n).into_owned(),
        gamma: theta.columns(n, p.n_in).into_owned(),
        residual: Some(residual),
    })
}
