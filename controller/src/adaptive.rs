//! The step interface shared by every controller, split into the parts docs/timing.md times.

use crate::weights::Weights;

/// One tick of an adaptive controller, in parts that can each be called (and timed) alone.
///
/// A tick is `observe → memory_read → control → memory_write → nn_update`
/// ([`step`](AdaptiveControl::step) runs exactly that). `control` returns `u_k`,
/// which may be sent before the updates. `memory_write` and `nn_update` must
/// both come after `control` and before the next `observe`; they read only
/// values frozen by `control` (`a`, `p`, `z`, `q_μ`, `r = Ŵ q_μᵀ` with the
/// start-of-tick `Ŵ`), so docs/model.md §2's "all right-hand sides at the start of the
/// tick" holds in the order `memory_write` then `nn_update` (and in the other).
/// No method allocates.
pub trait AdaptiveControl {
    /// docs/model.md §2.9 (not in the paper): before the next `observe`, the
    /// input the plant actually applied over the last period (after every
    /// limit) moves the reference model by `Γ_u (u_applied − u_cmd)`, so the
    /// saturation deficit is not learnt. A no-op unless
    /// `ControllerParams::hedge` is set.
    ///
    /// Panics if `u_applied` does not have length [`m`](AdaptiveControl::m).
    fn hedge(&mut self, u_applied: &[f64]);
    /// docs/model.md §2 steps 1–2: stores `x_k`, `s_k`; `e = x_k − x_ref`, `p = V̂ᵀ x + b̂_v`, `a = σ(p)`.
    ///
    /// Panics if `x` does not have length [`n`](AdaptiveControl::n).
    fn observe(&mut self, x: &[f64], s: f64);
    /// docs/model.md §2 step 3: `z = softmax(μᵀ a)`, `M_r = μ z`; a no-op for the plain NN (`M_r = 0`).
    fn memory_read(&mut self);
    /// docs/model.md §2 steps 4–7: `u_ad`, `u_bl = −K x`, `v`, the (clamped) `u`, and `q_μ = eᵀ P B`; returns `u`.
    fn control(&mut self) -> &[f64];
    /// docs/model.md §2 step 8, Memory Write (forward Euler); a no-op for the plain NN.
    fn memory_write(&mut self);
    /// docs/model.md §2 step 8, the `Ŵ, b̂_w, V̂, b̂_v` updates (forward Euler) and `x_ref ← Φ x_ref + Γ s`.
    fn nn_update(&mut self);
    /// A whole tick in the order of docs/model.md Â§2; returns `u_k`.
    fn step(&mut self, x: &[f64], s: f64) -> &[f64] {
        self.observe(x, s);
        self.memory_read();
        self.control();
        self.memory_write();
        self.nn_update();
        self.u()
    }
    /// The last control `u_k` (length `m`).
    fn u(&self) -> &[f64];
    /// The last adaptive part `u_ad` (length `m`, before clamping); the NN's estimate of `f` is `−u_ad`.
    fn u_ad(&self) -> &[f64];
    /// The reference state `x_ref` (the start-of-tick value until `nn_update` advances it).
    fn x_ref(&self) -> &[f64];
    /// The current weights.
    fn weights(&self) -> &Weights;
    /// State dimension `n`.
    fn n(&self) -> usize;
    /// Input dimension `m`.
    fn m(&self) -> usize;
    /// The last Memory Read output `M_r` (length `N`; all zeros for the plain NN).
    fn memory_read_output(&self) -> &[f64];
}
