//! The adaptive law's health, recorded off the critical path of the
//! real-time loop (after the control is published and the updates are done)
//! into a preallocated buffer and written as `signals.csv` at the end:
//! `‖Ŵ‖_F`, `‖V̂‖_F`, `e(t)ᵀ P e(t)` and, for the MANN, `‖μ_i‖` and the
//! attention weights `z_i` of the memory locations (the first
//! [`MAX_SIGNAL_LOCATIONS`]).

use std::io::Write;

use controller::{AdaptiveControl, Controller, Design};
use nalgebra::DMatrix;

use crate::config::ScenarioConfig;
use crate::scenario::nominal_model;

/// At most this many rows are kept; longer runs record every k-th tick.
pub const MAX_SIGNAL_ROWS: u64 = 5000;
/// At most this many memory locations get their `‖μ_i‖` and `z_i` recorded
/// (the first ones): a page cannot show more, and a million locations would
/// otherwise need tens of GB.
pub const MAX_SIGNAL_LOCATIONS: usize = 32;

/// A preallocated recorder of the adaptive signals every `stride` ticks.
#[derive(Debug, Clone)]
pub struct SignalRecorder {
    stride: u64,
    n: usize,
    n_s: usize,
    p: DMatrix<f64>,
    values: Vec<f64>,
}

impl SignalRecorder {
    /// A recorder for `controller` run by `config` (its Lyapunov `P` is the
    /// design's), sized for the config's step count; `None` when
    /// `run.record_signals` is off.
    pub fn new(config: &ScenarioConfig, ctrl: &Controller) -> anyhow::Result<Option<Self>> {
        if !config.run.record_signals {
            return Ok(None);
        }
        let model = nominal_model(config)?;
        let (n, _) = (model.n(), model.m());
        let design = Design::new(
            &model.a,
            &model.b,
            &DMatrix::from_column_slice(n, 1, model.b_r.as_slice()),
            config.controller.options.k_v,
            config.controller.options.k_r,
            config.period(),
        )?;
        let n_s = attention(ctrl).len().min(MAX_SIGNAL_LOCATIONS);
        let steps = config.steps().max(1);
        let stride = steps.div_ceil(MAX_SIGNAL_ROWS).max(1);
        let rows = (steps / stride + 2) as usize;
        Ok(Some(SignalRecorder {
            stride,
            n,
            n_s,
            p: design.p,
            values: Vec::with_capacity(rows * Self::width(n_s)),
        }))
    }

    fn width(n_s: usize) -> usize {
        4 + 2 * n_s
    }

    /// Records tick `tick` (time `t`, state `x`, the tick's reference `x_ref`)
    /// if it falls on the stride; never allocates beyond the reservation.
    pub fn record(&mut self, tick: u64, t: f64, ctrl: &Controller, x: &[f64], x_ref: &[f64]) {
        if !tick.is_multiple_of(self.stride)
            || self.values.len() + Self::width(self.n_s) > self.values.capacity()
        {
            return;
        }
        let w = ctrl.weights();
        let mut epe = 0.0;
        for i in 0..self.n {
            for j in 0..self.n {
                epe += (x[i] - x_ref[i]) * self.p[(i, j)] * (x[j] - x_ref[j]);
            }
        }
        self.values
            .extend_from_slice(&[t, w.w.norm(), w.v.norm(), epe]);
        for i in 0..self.n_s {
            self.values.push(w.mu.column(i).norm());
        }
        self.values.extend_from_slice(&attention(ctrl)[..self.n_s]);
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.values.len() / Self::width(self.n_s)
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Writes `signals.csv`: `t,W_norm,V_norm,ePe,mu_norm_0..,z_0..`.
    pub fn write_csv(&self, mut out: impl Write) -> std::io::Result<()> {
        let mut header = String::from("t,W_norm,V_norm,ePe");
        for i in 0..self.n_s {
            header.push_str(&format!(",mu_norm_{i}"));
        }
        for i in 0..self.n_s {
            header.push_str(&format!(",z_{i}"));
        }
        writeln!(out, "{header}")?;
        for row in self.values.chunks_exact(Self::width(self.n_s)) {
            let text: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            writeln!(out, "{}", text.join(","))?;
        }
        out.flush()
    }
}

/// The MANN's attention weights `z`, empty for the plain NN.
fn attention(ctrl: &Controller) -> &[f64] {
    match ctrl {
        Controller::Mann(c) => c.attention(),
        Controller::Nn(_) => &[],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn the_mann_records_one_norm_and_one_weight_per_location_and_e_pe_is_zero_on_track() {
        let mut config = ScenarioConfig::default();
        config.controller.params.n_s = 3;
        config.run.duration_s = 0.01;
        let scenario = Scenario::build(&config).unwrap();
        let mut rec = SignalRecorder::new(&config, &scenario.controller)
            .unwrap()
            .unwrap();
        let x = [0.1, 0.0, 0.0];
        rec.record(0, 0.0, &scenario.controller, &x, &x);
        rec.record(1, 0.001, &scenario.controller, &x, &[0.0; 3]);
        assert_eq!(rec.len(), 2);
        let mut out = Vec::new();
        rec.write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "t,W_norm,V_norm,ePe,mu_norm_0,mu_norm_1,mu_norm_2,z_0,z_1,z_2"
        );
        let row0: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
        let row1: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(row0[3], 0.0, "e = 0 gives eᵀPe = 0");
        assert!(row1[3] > 0.0, "P is positive definite");
        assert!(
            row0[4..7].iter().all(|m| *m > 0.0),
            "μ starts uniform in [0, 1)"
        );
    }

    #[test]
    fn a_huge_memory_records_only_the_first_locations() {
        let mut config = ScenarioConfig::default();
        config.controller.params.n_s = 1000;
        config.run.duration_s = 0.01;
        let scenario = Scenario::build(&config).unwrap();
        let mut rec = SignalRecorder::new(&config, &scenario.controller)
            .unwrap()
            .unwrap();
        rec.record(0, 0.0, &scenario.controller, &[0.0; 3], &[0.0; 3]);
        let mut out = Vec::new();
        rec.write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let columns = text
            .lines()
            .map(|l| l.split(',').count())
            .collect::<Vec<_>>();
        assert_eq!(
            columns,
            vec![4 + 2 * MAX_SIGNAL_LOCATIONS; 2],
            "{text:.200}"
        );
    }

    #[test]
    fn off_records_nothing() {
        let mut config = ScenarioConfig::default();
        config.run.record_signals = false;
        let scenario = Scenario::build(&config).unwrap();
        assert!(
            SignalRecorder::new(&config, &scenario.controller)
                .unwrap()
                .is_none()
        );
    }
}
