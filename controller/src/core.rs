//! The NN part shared by both controllers: docs/model.md §2 steps 1–2 and 4–8 (all but the memory).

use crate::design::Design;
use crate::error::ControllerError;
use crate::params::{ControllerParams, WRegressor};
use crate::validate::{check_design, check_params};
use crate::weights::Weights;

/// State and preallocated scratch of the two-layer NN adaptive controller.
///
/// Matrices are nalgebra column-major, read through `as_slice()`: column `j`
/// of `V̂` (`n × N`) is `v[j n .. (j+1) n]`, column `k` of `Ŵ` (`N × m`) is
/// `w[k N .. (k+1) N]`. No method after `new` allocates.
#[derive(Debug, Clone)]
pub(crate) struct NnCore {
    pub(crate) design: Design,
    /// `K` row-major (`m × n`), so each `u_bl` component is a contiguous dot product.
    k_rows: Vec<f64>,
    /// `Φ` row-major (`n × n`), for the same reason.
    phi_rows: Vec<f64>,
    /// `Γ_u` row-major (`n × m`), when the reference model is hedged.
    gamma_u_rows: Option<Vec<f64>>,
    pub(crate) weights: Weights,
    /// The gains and options it was built with (docs/model.md §2).
    gains: ControllerParams,
    /// `u_min`, or −∞ without a clamp.
    u_lo: f64,
    /// `u_max`, or +∞ without a clamp.
    u_hi: f64,
    /// `x_ref` (start-of-tick value until `nn_update`).
    pub(crate) x_ref: Vec<f64>,
    /// `x_k` held for the tick.
    pub(crate) x: Vec<f64>,
    /// `s_k` held for the tick.
    s: f64,
    /// `e = x_k − x_ref`.
    e: Vec<f64>,
    /// `‖e‖₂`.
    e_norm: f64,
    /// Pre-activation `p = V̂ᵀ x + b̂_v`.
    p: Vec<f64>,
    /// Hidden output `a = σ(p)`, also the memory's query and write vector.
    pub(crate) a: Vec<f64>,
    /// Memory Read output `M_r` (stays 0 for the plain NN).
    pub(crate) m_r: Vec<f64>,
    /// `a + M_r`, the vector the output layer multiplies.
    a_m: Vec<f64>,
    /// `σ'` diagonal `a ⊙ (1 − a)`.
    d: Vec<f64>,
    /// `r = Ŵ q_μᵀ` with the start-of-tick `Ŵ` (used by the `V̂` update and Memory Write).
    pub(crate) r: Vec<f64>,
    /// `g = r ⊙ a ⊙ (1 − a)`, the back-propagated error of the hidden layer.
    g: Vec<f64>,
    /// `u_ad`.
    pub(crate) u_ad: Vec<f64>,
    /// `u` (clamped).
    pub(crate) u: Vec<f64>,
    /// `u_cmd = u_bl + u_ad + v`, before the clamp (what hedging compares the applied input with).
    u_cmd: Vec<f64>,
    /// `q_μ = eᵀ P B`.
    q: Vec<f64>,
    /// Scratch for `Φ x_ref + Γ s`, swapped with `x_ref` afterwards.
    tmp: Vec<f64>,
}

impl NnCore {
    /// Validates all dimensions and gains and preallocates every buffer.
    pub(crate) fn new(
        params: &ControllerParams,
        design: Design,
        weights: Weights,
        x_ref0: &[f64],
    ) -> Result<NnCore, ControllerError> {
        let n = design.n();
        let m = design.m();
        let nh = params.n_hidden;
        check_design(&design)?;
        check_params(params)?;
        if x_ref0.len() != n {
            return Err(ControllerError::Dimension {
                what: "x_ref0",
                expected: format!("length {n}"),
                got: format!("length {}", x_ref0.len()),
            });
        }
        weights.check(n, m, nh, params.n_s)?;
        Ok(NnCore {
            k_rows: design.k.transpose().as_slice().to_vec(),
            phi_rows: design.phi.transpose().as_slice().to_vec(),
            gamma_u_rows: params
                .hedge
                .then(|| design.gamma_u.transpose().as_slice().to_vec()),
            design,
            weights,
            gains: params.clone(),
            u_lo: params.u_min.unwrap_or(f64::NEG_INFINITY),
            u_hi: params.u_max.unwrap_or(f64::INFINITY),
            x_ref: x_ref0.to_vec(),
            x: vec![0.0; n],
            s: 0.0,
            e: vec![0.0; n],
            e_norm: 0.0,
            p: vec![0.0; nh],
            a: vec![0.0; nh],
            m_r: vec![0.0; nh],
            a_m: vec![0.0; nh],
            d: vec![0.0; nh],
            r: vec![0.0; nh],
            g: vec![0.0; nh],
            u_ad: vec![0.0; m],
            u: vec![0.0; m],
            u_cmd: vec![0.0; m],
            q: vec![0.0; m],
            tmp: vec![0.0; n],
        })
    }

    /// docs/model.md §2.9, pseudo-control hedging (not in the paper): the
    /// reference model of the last period takes the input the plant actually
    /// applied, `x_ref += Γ_u (u_applied − u_cmd)`, the exact zero-order hold
    /// of `ẋ_ref = A_ref x_ref + B_r s + B (u_applied − u_cmd)`. A no-op
    /// unless hedging is on.
    pub(crate) fn hedge(&mut self, u_applied: &[f64]) {
        let Some(gamma_u) = &self.gamma_u_rows else {
            return;
        };
        let m = self.u_cmd.len();
        assert_eq!(u_applied.len(), m, "hedge: input has the wrong length");
        for (x_ref, row) in self.x_ref.iter_mut().zip(gamma_u.chunks_exact(m)) {
            for ((g, applied), cmd) in row.iter().zip(u_applied).zip(&self.u_cmd) {
                *x_ref += g * (applied - cmd);
            }
        }
    }

    /// docs/model.md §2 steps 1–2.
    pub(crate) fn observe(&mut self, x: &[f64], s: f64) {
        let n = self.x.len();
        assert_eq!(x.len(), n, "observe: state has the wrong length");
        self.x.copy_from_slice(x);
        self.s = s;
        // docs/model.md §2.1: e = x_k − x_ref (paper: e = x − x_ref).
        let mut e2 = 0.0;
        for ((e, xi), xr) in self.e.iter_mut().zip(x).zip(&self.x_ref) {
            *e = xi - xr;
            e2 += *e * *e;
        }
        self.e_norm = e2.sqrt();
        // docs/model.md §2.2: p = V̂ᵀ x_k + b̂_v, a = σ(p) (paper eq. writevec, x̃ = x).
        let columns = self.weights.v.as_slice().chunks_exact(n);
        let outs = self.p.iter_mut().zip(self.a.iter_mut());
        for ((col, bv), (p, a)) in columns.zip(self.weights.b_v.iter()).zip(outs) {
            *p = dot(col, x) + bv;
            *a = 1.0 / (1.0 + (-*p).exp());
        }
    }

    /// docs/model.md §2 steps 4–7, plus the start-of-tick products step 8 needs.
    pub(crate) fn control(&mut self) -> &[f64] {
        let n = self.x.len();
        let nh = self.a.len();
        let w = self.weights.w.as_slice();
        // docs/model.md §2.4: u_ad = −(Ŵᵀ (a + M_r) + b̂_w) (paper eq. memop, "NN Output").
        for ((am, a), mr) in self.a_m.iter_mut().zip(&self.a).zip(&self.m_r) {
            *am = a + mr;
        }
        for ((u_ad, col), bw) in self
            .u_ad
            .iter_mut()
            .zip(w.chunks_exact(nh))
            .zip(self.weights.b_w.iter())
        {
            *u_ad = -(dot(col, &self.a_m) + bw);
        }
        // docs/model.md §2.5: v = −k_z (‖Ŵ‖_F + ‖V̂‖_F + Z_m) ‖e‖ (paper eq. robterm); exactly 0 when k_z = 0.
        let v = if self.gains.k_z == 0.0 {
            0.0
        } else {
            -self.gains.k_z
                * (self.weights.w.norm() + self.weights.v.norm() + self.gains.z_m)
                * self.e_norm
        };
        // docs/model.md §2.5–2.6: u_bl = −K x_k, u = clamp(u_bl + u_ad + v) (paper eq. claw).
        for (((u, u_cmd), u_ad), k) in self
            .u
            .iter_mut()
            .zip(self.u_cmd.iter_mut())
            .zip(&self.u_ad)
            .zip(self.k_rows.chunks_exact(n))
        {
            *u_cmd = -dot(k, &self.x) + u_ad + v;
            *u = u_cmd.clamp(self.u_lo, self.u_hi);
        }
        // docs/model.md §2.7: q_μ = eᵀ P B (paper §MRAC).
        for (q, col) in self
            .q
            .iter_mut()
            .zip(self.design.pb.as_slice().chunks_exact(n))
        {
            *q = dot(&self.e, col);
        }
        // Start-of-tick products of docs/model.md §2.8: r = Ŵ q_μᵀ, d = a ⊙ (1 − a), g = r ⊙ d.
        self.r.fill(0.0);
        for (col, q) in w.chunks_exact(nh).zip(&self.q) {
            for (r, wjk) in self.r.iter_mut().zip(col) {
                *r += wjk * q;
            }
        }
        for (((d, g), a), r) in self
            .d
            .iter_mut()
            .zip(self.g.iter_mut())
            .zip(&self.a)
            .zip(&self.r)
        {
            *d = a * (1.0 - a);
            *g = r * *d;
        }
        &self.u
    }

    /// docs/model.md §2 step 8 without the Memory Write: `Ŵ, b̂_w, V̂, b̂_v` and `x_ref`.
    pub(crate) fn nn_update(&mut self) {
        let h = self.design.h;
        let n = self.x.len();
        let nh = self.a.len();
        let sigma = match self.gains.w_regressor {
            WRegressor::Sigma => &self.a,
            WRegressor::SigmaPlusMemory => &self.a_m,
        };
        // docs/model.md §2.8 (paper eq. NNupdate, first line):
        // [Ŵ; b̂_wᵀ]˙ = γ_w (σ̂ − σ̂' p) q_μ − κ γ_w ‖e‖ [Ŵ; b̂_wᵀ], σ̂ = [σ; 1], σ̂' p = [d ⊙ p; 0].
        let decay_w = self.gains.kappa * self.gains.gamma_w * self.e_norm;
        let w = self.weights.w.as_mut_slice();
        for ((col, q), bw) in w
            .chunks_exact_mut(nh)
            .zip(&self.q)
            .zip(self.weights.b_w.iter_mut())
        {
            for (((wjk, s), d), p) in col.iter_mut().zip(sigma).zip(&self.d).zip(&self.p) {
                *wjk += h * (self.gains.gamma_w * (s - d * p) * q - decay_w * *wjk);
            }
            *bw += h * (self.gains.gamma_w * q - decay_w * *bw);
        }
        // docs/model.md §2.8 (paper eq. NNupdate, second line), with q_μ [Ŵ; b̂_wᵀ]ᵀ σ̂' = gᵀ:
        // [V̂; b̂_vᵀ]˙ = γ_v [x; 1] gᵀ − κ γ_v ‖e‖ [V̂; b̂_vᵀ].
        let decay_v = self.gains.kappa * self.gains.gamma_v * self.e_norm;
        let v = self.weights.v.as_mut_slice();
        for ((col, g), bv) in v
            .chunks_exact_mut(n)
            .zip(&self.g)
            .zip(self.weights.b_v.iter_mut())
        {
            for (vij, xi) in col.iter_mut().zip(&self.x) {
                *vij += h * (self.gains.gamma_v * xi * g - decay_v * *vij);
            }
            *bv += h * (self.gains.gamma_v * g - decay_v * *bv);
        }
        // docs/model.md §2.8: x_ref ← Φ x_ref + Γ s_k (exact ZOH of ẋ_ref = A_ref x_ref + B_r s).
        let rows = self.phi_rows.chunks_exact(n);
        for ((t, gamma), phi) in self.tmp.iter_mut().zip(self.design.gamma.iter()).zip(rows) {
            *t = dot(phi, &self.x_ref) + gamma * self.s;
        }
        std::mem::swap(&mut self.x_ref, &mut self.tmp);
    }
}

/// `Σ aᵢ bᵢ`.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The [`AdaptiveControl`](crate::AdaptiveControl) accessors of a controller holding an `NnCore` in `self.core`.
macro_rules! delegate_accessors {
    () => {
        fn hedge(&mut self, u_applied: &[f64]) {
            self.core.hedge(u_applied);
        }

        fn u(&self) -> &[f64] {
            &self.core.u
        }

        fn u_ad(&self) -> &[f64] {
            &self.core.u_ad
        }

        fn x_ref(&self) -> &[f64] {
            &self.core.x_ref
        }

        fn weights(&self) -> &Weights {
            &self.core.weights
        }

        fn n(&self) -> usize {
            self.core.x.len()
        }

        fn m(&self) -> usize {
            self.core.u.len()
        }

        fn memory_read_output(&self) -> &[f64] {
            &self.core.m_r
        }
    };
}
pub(crate) use delegate_accessors;
