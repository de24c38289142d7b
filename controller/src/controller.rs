//! [`Controller`]: either adaptive controller, chosen at run time by [`ControllerKind`].

use crate::adaptive::AdaptiveControl;
use crate::design::Design;
use crate::error::ControllerError;
use crate::mann::MannController;
use crate::nn::NnController;
use crate::params::{ControllerKind, ControllerParams};
use crate::weights::Weights;

/// The MANN or the plain NN controller, as selected by `ControllerParams::kind`.
#[derive(Debug, Clone)]
pub enum Controller {
    /// Plain NN controller.
    Nn(NnController),
    /// Memory-augmented NN controller.
    Mann(MannController),
}

impl Controller {
    /// Builds the controller of kind `params.kind` with reference state `x_ref0`,
    /// validating every dimension of `design`, `weights` and `x_ref0`.
    pub fn new(
        params: &ControllerParams,
        design: Design,
        weights: Weights,
        x_ref0: &[f64],
    ) -> Result<Controller, ControllerError> {
        Ok(match params.kind {
            ControllerKind::Nn => {
                Controller::Nn(NnController::new(params, design, weights, x_ref0)?)
            }
            ControllerKind::Mann => {
                Controller::Mann(MannController::new(params, design, weights, x_ref0)?)
            }
        })
    }
}

/// Forwards a call to whichever controller `self` holds.
macro_rules! dispatch {
    ($self:ident, $c:ident => $e:expr) => {
        match $self {
            Controller::Nn($c) => $e,
            Controller::Mann($c) => $e,
        }
    };
}

impl AdaptiveControl for Controller {
    fn hedge(&mut self, u_applied: &[f64]) {
        dispatch!(self, c => c.hedge(u_applied))
    }

    fn observe(&mut self, x: &[f64], s: f64) {
        dispatch!(self, c => c.observe(x, s))
    }

    fn memory_read(&mut self) {
        dispatch!(self, c => c.memory_read())
    }

    fn control(&mut self) -> &[f64] {
        dispatch!(self, c => c.control())
    }

    fn memory_write(&mut self) {
        dispatch!(self, c => c.memory_write())
    }

    fn nn_update(&mut self) {
        dispatch!(self, c => c.nn_update())
    }

    fn step(&mut self, x: &[f64], s: f64) -> &[f64] {
        dispatch!(self, c => c.step(x, s))
    }

    fn u(&self) -> &[f64] {
        dispatch!(self, c => c.u())
    }

    fn u_ad(&self) -> &[f64] {
        dispatch!(self, c => c.u_ad())
    }

    fn x_ref(&self) -> &[f64] {
        dispatch!(self, c => c.x_ref())
    }

    fn weights(&self) -> &Weights {
        dispatch!(self, c => c.weights())
    }

    fn n(&self) -> usize {
        dispatch!(self, c => c.n())
    }

    fn m(&self) -> usize {
        dispatch!(self, c => c.m())
    }

    fn memory_read_output(&self) -> &[f64] {
        dispatch!(self, c => c.memory_read_output())
    }
}
