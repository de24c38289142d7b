//! The plain two-layer NN adaptive controller (no memory, `M_r = 0`).

use crate::adaptive::AdaptiveControl;
use crate::core::NnCore;
use crate::design::Design;
use crate::error::ControllerError;
use crate::params::ControllerParams;
use crate::weights::Weights;

/// The NN adaptive controller of the paper's comparison: docs/model.md §2 with `M_r = 0`.
#[derive(Debug, Clone)]
pub struct NnController {
    core: NnCore,
}

impl NnController {
    /// Builds the controller; `params.kind` is ignored and `weights.mu` is kept but unused.
    pub fn new(
        params: &ControllerParams,
        design: Design,
        weights: Weights,
        x_ref0: &[f64],
    ) -> Result<NnController, ControllerError> {
        Ok(NnController {
            core: NnCore::new(params, design, weights, x_ref0)?,
        })
    }
}

impl AdaptiveControl for NnController {
    fn observe(&mut self, x: &[f64], s: f64) {
        self.core.observe(x, s);
    }

    fn memory_read(&mut self) {}

    fn control(&mut self) -> &[f64] {
        self.core.control()
    }

    fn memory_write(&mut self) {}

    fn nn_update(&mut self) {
        self.core.nn_update();
    }

    crate::core::delegate_accessors!();
}
