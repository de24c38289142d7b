//! The plant integrator: classic RK4 with sub-steps over one control period,
//! input and command held constant (zero-order hold).

use crate::{LinearModel, PlantError, Uncertainty};

/// A plant being simulated: model, uncertainty, state and clock.
///
/// [`Plant::advance`] integrates exactly one control period `h` and allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct Plant {
    model: LinearModel,
    uncertainty: Uncertainty,
    substeps: usize,
    h: f64,
    tick: u64,
    x: Vec<f64>,
    stage: Vec<f64>,
    k: [Vec<f64>; 4],
}

impl Plant {
    /// A plant at rest (`x = 0`, `t = 0`), integrating periods of `h` seconds
    /// with `substeps` RK4 steps each.
    pub fn new(
        model: LinearModel,
        uncertainty: Uncertainty,
        substeps: usize,
        h: f64,
    ) -> Result<Plant, PlantError> {
        if substeps == 0 {
            return Err(PlantError::OutOfRange {
                name: "plant.substeps",
                requirement: "must be >= 1",
                value: "0".into(),
            });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(PlantError::OutOfRange {
                name: "h",
                requirement: "must be finite and > 0",
                value: h.to_string(),
            });
        }
        let n = model.n();
        Ok(Plant {
            model,
            uncertainty,
            substeps,
            h,
            tick: 0,
            x: vec![0.0; n],
            stage: vec![0.0; n],
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        })
    }

    /// Replaces the state (the initial condition `x_0`).
    pub fn set_state(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }

    /// The current state `x_k`.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// The number of periods integrated so far, `k`.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The current time `t_k = k h`, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.h
    }

    /// The control period `h`, s.
    pub fn period(&self) -> f64 {
        self.h
    }

    /// The model.
    pub fn model(&self) -> &LinearModel {
        &self.model
    }

    /// The uncertainty and its schedule.
    pub fn uncertainty(&self) -> &Uncertainty {
        &self.uncertainty
    }

    /// `f_t(x_k)` at the current time and state (what the NN should learn).
    pub fn uncertainty_now(&self) -> f64 {
        let phase = self.uncertainty.phase_at(self.time(), self.h);
        self.uncertainty.value(phase, &self.x)
    }

    /// Integrates one period with `u` (length m) and `s` held constant, then
    /// advances the clock by one tick.
    ///
    /// Panics if `u` does not have length m.
    pub fn advance(&mut self, u: &[f64], s: f64) {
        let (n, m) = (self.x.len(), self.model.m());
        assert_eq!(u.len(), m, "advance: input has the wrong length");
        let phase = self.uncertainty.phase_at(self.time(), self.h);
        let dt = self.h / self.substeps as f64;
        // The paper's B747 (n = 3, m = 1) gets its own copy of the same code
        // with the sizes as constants: its loops unroll and lose their bounds
        // checks. The arithmetic and its order are the same in both.
        match (n, m) {
            (3, 1) => self.integrate(3, 1, phase, u, s, dt),
            (n, m) => self.integrate(n, m, phase, u, s, dt),
        }
        self.tick += 1;
    }

    /// `substeps` RK4 steps of `dt` for a plant of `n` states and `m` inputs.
    #[inline(always)]
    fn integrate(&mut self, n: usize, m: usize, phase: usize, u: &[f64], s: f64, dt: f64) {
        let model = Matrices::of(&self.model, n, m);
        let u = &u[..m];
        let x = &mut self.x[..n];
        let stage = &mut self.stage[..n];
        let [k1, k2, k3, k4] = &mut self.k;
        let (k1, k2, k3, k4) = (&mut k1[..n], &mut k2[..n], &mut k3[..n], &mut k4[..n]);
        let f = |x: &[f64]| self.uncertainty.value(phase, x);
        for _ in 0..self.substeps {
            derivative(&model, f(x), x, u, s, k1);
            axpy_to(stage, x, 0.5 * dt, k1);
            derivative(&model, f(stage), stage, u, s, k2);
            axpy_to(stage, x, 0.5 * dt, k2);
            derivative(&model, f(stage), stage, u, s, k3);
            axpy_to(stage, x, dt, k3);
            derivative(&model, f(stage), stage, u, s, k4);
            for i in 0..n {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
}

/// The model's matrices as column-major slices of exactly their sizes, so a
/// caller with constant sizes has every index checked at compile time.
struct Matrices<'a> {
    /// States.
    n: usize,
    /// `A`, `n × n`.
    a: &'a [f64],
    /// `B`, `n × m`.
    b: &'a [f64],
    /// `B_r`, `n`.
    b_r: &'a [f64],
}

impl<'a> Matrices<'a> {
    #[inline(always)]
    fn of(model: &'a LinearModel, n: usize, m: usize) -> Matrices<'a> {
        Matrices {
            n,
            a: &model.a.as_slice()[..n * n],
            b: &model.b.as_slice()[..n * m],
            b_r: &model.b_r.as_slice()[..n],
        }
    }
}

/// `out = x + c k`.
#[inline(always)]
fn axpy_to(out: &mut [f64], x: &[f64], c: f64, k: &[f64]) {
    for ((o, xi), ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + c * ki;
    }
}

/// docs/model.md §1: `ẋ = A x + B (u + f_t(x)) + B_r s`, the matched uncertainty
/// `f = f_t(x)` entering every input channel.
#[inline(always)]
fn derivative(model: &Matrices<'_>, f: f64, x: &[f64], u: &[f64], s: f64, out: &mut [f64]) {
    let n = model.n;
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = model.b_r[i] * s;
        for (j, xj) in x.iter().enumerate() {
            acc += model.a[j * n + i] * xj;
        }
        for (j, uj) in u.iter().enumerate() {
            acc += model.b[j * n + i] * (uj + f);
        }
        *o = acc;
    }
}
