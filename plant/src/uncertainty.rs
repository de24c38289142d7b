//! The matched uncertainty `f_t(x)` and its schedule of abrupt changes (docs/model.md §1).

use crate::PlantError;

/// The shape of the uncertainty, given the current coefficient `C_f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UncertaintyForm {
    /// No uncertainty: `f = 0`.
    Zero,
    /// `f = C_f xᵀx` (example 1).
    Quadratic,
    /// `f = xᵀx + 0.1 C_f` (examples 2–4).
    QuadraticPlusOffset,
}

/// The coefficient `C_f` in force during one phase of the schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Coefficient {
    /// A constant `C_f`.
    Constant(f64),
    /// `C_f = k ‖x‖`, re-evaluated at every state the integrator visits.
    NormScaled(f64),
}

impl Coefficient {
    fn at(self, norm_x: f64) -> f64 {
        match self {
            Coefficient::Constant(c) => c,
            Coefficient::NormScaled(k) => k * norm_x,
        }
    }

    fn scaled(self, factor: f64) -> Coefficient {
        match self {
            Coefficient::Constant(c) => Coefficient::Constant(c * factor),
            Coefficient::NormScaled(k) => Coefficient::NormScaled(k * factor),
        }
    }
}

/// One abrupt change of `C_f`, applied from the first period whose start time
/// `t_k ≥ at` (tolerance `h/2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    /// `C_f ← factor · C_f` at time `at`.
    Scale {
        /// When the change applies, s.
        at: f64,
        /// The multiplier.
        factor: f64,
    },
    /// `C_f ← k ‖x‖` at time `at` (example 4).
    NormScaled {
        /// When the change applies, s.
        at: f64,
        /// The gain on `‖x‖`.
        k: f64,
    },
}

impl Change {
    /// When the change applies, s.
    pub fn at(&self) -> f64 {
        match *self {
            Change::Scale { at, .. } | Change::NormScaled { at, .. } => at,
        }
    }
}

/// `f_t(x)`: a form, an initial `C_f` and the abrupt changes of `C_f` over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    form: UncertaintyForm,
    /// `C_f` of each phase: `phases[0]` before the first change, `phases[i]` after change `i`.
    phases: Vec<Coefficient>,
    /// The start time of phase `i + 1`.
    change_times: Vec<f64>,
}

impl Uncertainty {
    /// Builds an uncertainty from its form, initial `C_f` and changes (sorted by time).
    pub fn new(
        form: UncertaintyForm,
        c_f: f64,
        changes: &[Change],
    ) -> Result<Uncertainty, PlantError> {
        if !c_f.is_finite() {
            return Err(PlantError::NonFinite {
                name: "plant.c_f",
                value: c_f,
            });
        }
        let mut phases = vec![Coefficient::Constant(c_f)];
        let mut change_times = Vec::with_capacity(changes.len());
        for change in changes {
            let previous = *phases.last().expect("phases starts non-empty");
            let next = match *change {
                Change::Scale { factor, .. } => {
                    if !factor.is_finite() {
                        return Err(PlantError::NonFinite {
                            name: "change factor",
                            value: factor,
                        });
                    }
                    previous.scaled(factor)
                }
                Change::NormScaled { k, .. } => {
                    if !k.is_finite() {
                        return Err(PlantError::NonFinite {
                            name: "change gain",
                            value: k,
                        });
                    }
                    Coefficient::NormScaled(k)
                }
            };
            let at = change.at();
            if !at.is_finite() || change_times.last().is_some_and(|&last| at < last) {
                return Err(PlantError::OutOfRange {
                    name: "change time",
                    requirement: "must be finite and sorted",
                    value: at.to_string(),
                });
            }
            phases.push(next);
            change_times.push(at);
        }
        Ok(Uncertainty {
            form,
            phases,
            change_times,
        })
    }

    /// No uncertainty at all (`f = 0`).
    pub fn zero() -> Uncertainty {
        Uncertainty {
            form: UncertaintyForm::Zero,
            phases: vec![Coefficient::Constant(0.0)],
            change_times: Vec::new(),
        }
    }

    /// The paper's examples 1–4 (docs/model.md §1 table), `C_f = 0.1` initially.
    pub fn example(number: u32) -> Result<Uncertainty, PlantError> {
        use Change::{NormScaled, Scale};
        let (form, changes) = match number {
            1 => (
                UncertaintyForm::Quadratic,
                [
                    Scale {
                        at: 5.0,
                        factor: 50.0,
                    },
                    Scale {
                        at: 25.0,
                        factor: 2.0,
                    },
                ],
            ),
            2 => (
                UncertaintyForm::QuadraticPlusOffset,
                [
                    Scale {
                        at: 5.0,
                        factor: 10.0,
                    },
                    Scale {
                        at: 25.0,
                        factor: 2.0,
                    },
                ],
            ),
            3 => (
                UncertaintyForm::QuadraticPlusOffset,
                [
                    Scale {
                        at: 5.0,
                        factor: 100.0,
                    },
                    Scale {
                        at: 25.0,
                        factor: 2.0,
                    },
                ],
            ),
            4 => (
                UncertaintyForm::QuadraticPlusOffset,
                [
                    NormScaled { at: 5.0, k: 1.0 },
                    NormScaled { at: 25.0, k: 10.0 },
                ],
            ),
            other => {
                return Err(PlantError::OutOfRange {
                    name: "plant.example",
                    requirement: "must be 1, 2, 3 or 4",
                    value: other.to_string(),
                });
            }
        };
        Uncertainty::new(form, 0.1, &changes)
    }

    /// The times of the abrupt changes, s.
    pub fn change_times(&self) -> &[f64] {
        &self.change_times
    }

    /// Which phase is in force during the period starting at `t_k` (period `h`).
    pub fn phase_at(&self, t_k: f64, h: f64) -> usize {
        self.change_times
            .iter()
            .take_while(|&&at| t_k >= at - 0.5 * h)
            .count()
    }

    /// `f_t(x)` in phase `phase` (see [`Uncertainty::phase_at`]).
    #[inline]
    pub fn value(&self, phase: usize, x: &[f64]) -> f64 {
        let xtx: f64 = x.iter().map(|v| v * v).sum();
        let c_f = self.phases[phase].at(xtx.sqrt());
        match self.form {
            UncertaintyForm::Zero => 0.0,
            UncertaintyForm::Quadratic => c_f * xtx,
            UncertaintyForm::QuadraticPlusOffset => xtx + 0.1 * c_f,
        }
    }
}
