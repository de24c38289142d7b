//! Controller kind, gains and options (docs/model.md §2 and the `[controller]` keys of §5).

use serde::{Deserialize, Serialize};
use strum::{Display, VariantArray};

/// Which adaptive controller to run; it prints as the config spells it.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, Display, VariantArray,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum ControllerKind {
    /// Memory-augmented NN controller (the paper's MANN; config key `"mann"`).
    #[default]
    Mann,
    /// Plain two-layer NN controller, `M_r = 0` (config key `"nn"`).
    Nn,
}

/// The regressor multiplying `q_μ` in the `Ŵ` update (config key `w_regressor`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WRegressor {
    /// `σ̂ = [a; 1]`, the paper's text (`"sigma"`).
    #[default]
    Sigma,
    /// `[a + M_r; 1]`, the regressor the NN output actually multiplies (`"sigma_plus_memory"`).
    SigmaPlusMemory,
}

/// Gains and options of the adaptive controller; `Default` gives the paper's
/// values. Its serde names are the `[controller]` config keys of
/// docs/model.md §5 (`N`, `Z_m` as the paper writes them); every key is
/// optional and an unknown one is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerParams {
    /// MANN or plain NN.
    pub kind: ControllerKind,
    /// Number of hidden neurons `N`.
    #[serde(rename = "N")]
    pub n_hidden: usize,
    /// Number of memory locations `n_s` (MANN only).
    pub n_s: usize,
    /// Weight `c_w` of the write vector in the Memory Write (paper: 3/4).
    pub c_w: f64,
    /// Weight `w_q` of the third Memory Write term (paper: 1; 0 is the ablation).
    pub w_q: f64,
    /// Regressor of the `Ŵ` update.
    pub w_regressor: WRegressor,
    /// Output-layer learning rate `γ_w`.
    pub gamma_w: f64,
    /// Hidden-layer learning rate `γ_v`.
    pub gamma_v: f64,
    /// e-modification gain `κ`.
    pub kappa: f64,
    /// Robustifying gain `k_z`.
    pub k_z: f64,
    /// Bound `Z_m` on the ideal weights used by the robustifying term.
    #[serde(rename = "Z_m")]
    pub z_m: f64,
    /// Lower clamp of every control component, if any.
    pub u_min: Option<f64>,
    /// Upper clamp of every control component, if any.
    pub u_max: Option<f64>,
    /// Hedge the reference model with the input the plant actually applied
    /// (docs/model.md §2.9; not in the paper): the adaptive law then does not
    /// learn a saturation deficit, so it does not wind up.
    pub hedge: bool,
}

impl Default for ControllerParams {
    /// The paper's MANN: `N = 4`, `n_s = 1`, `c_w = 3/4`, `w_q = 1`, `σ̂` regressor,
    /// `γ_w = γ_v = 10`, `κ = k_z = Z_m = 0`, no clamp, no hedging.
    fn default() -> Self {
        ControllerParams {
            kind: ControllerKind::Mann,
            n_hidden: 4,
            n_s: 1,
            c_w: 0.75,
            w_q: 1.0,
            w_regressor: WRegressor::Sigma,
            gamma_w: 10.0,
            gamma_v: 10.0,
            kappa: 0.0,
            k_z: 0.0,
            z_m: 0.0,
            u_min: None,
            u_max: None,
            hedge: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{ControllerKind, VariantArray};

    #[test]
    fn a_kind_prints_as_the_config_spells_it() {
        for kind in ControllerKind::VARIANTS {
            let serde_name = serde_json::to_string(kind).unwrap();
            assert_eq!(serde_name, format!("\"{kind}\""));
        }
        assert_eq!(ControllerKind::Mann.to_string(), "mann");
    }
}
