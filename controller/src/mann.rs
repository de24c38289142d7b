//! The memory-augmented NN (MANN) adaptive controller.

use crate::adaptive::AdaptiveControl;
use crate::core::NnCore;
use crate::design::Design;
use crate::error::ControllerError;
use crate::memory::{self, WriteGains};
use crate::params::ControllerParams;
use crate::weights::Weights;

/// The paper's MANN controller: the NN of docs/model.md §2 plus the external memory `μ`.
#[derive(Debug, Clone)]
pub struct MannController {
    core: NnCore,
    gains: WriteGains,
    /// Attention weights `z` (length `n_s`).
    z: Vec<f64>,
}

impl MannController {
    /// Builds the controller (`params.n_s ≥ 1`); `params.kind` is ignored.
    pub fn new(
        params: &ControllerParams,
        design: Design,
        weights: Weights,
        x_ref0: &[f64],
    ) -> Result<MannController, ControllerError> {
        if params.n_s == 0 {
            return Err(ControllerError::InvalidCount {
                name: "n_s",
                value: 0,
            });
        }
        let core = NnCore::new(params, design, weights, x_ref0)?;
        Ok(MannController {
            gains: WriteGains {
                h: core.design.h,
                c_w: params.c_w,
                w_q: params.w_q,
            },
            core,
            z: vec![0.0; params.n_s],
        })
    }

    /// The last attention weights `z = softmax(μᵀ a)` (length `n_s`).
    pub fn attention(&self) -> &[f64] {
        &self.z
    }
}

impl AdaptiveControl for MannController {
    fn observe(&mut self, x: &[f64], s: f64) {
        self.core.observe(x, s);
    }

    fn memory_read(&mut self) {
        // docs/model.md §2.3 (paper eq. memop "Memory Read", query q = a, keys k_i = μ_i).
        let core = &mut self.core;
        memory::read(
            core.weights.mu.as_slice(),
            &core.a,
            &mut self.z,
            &mut core.m_r,
        );
    }

    fn control(&mut self) -> &[f64] {
        self.core.control()
    }

    fn memory_write(&mut self) {
        // docs/model.md §2.8 Memory Write (paper eq. memop "Memory Write", write vector a).
        let core = &mut self.core;
        memory::write(
            core.weights.mu.as_mut_slice(),
            &self.z,
            &core.a,
            &core.r,
            self.gains,
        );
    }

    fn nn_update(&mut self) {
        self.core.nn_update();
    }

    crate::core::delegate_accessors!();
}
