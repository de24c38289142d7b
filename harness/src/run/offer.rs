//! What the plant said about itself in its offer (docs/protocol.md §3),
//! kept for the controller's clamp and for `controller.json`.

use crate::transport::wire::{HELLO_HAS_LIMITS, HELLO_HAS_TRIM, Hello, MAX_INPUT};

/// The plant's identity, operating point, input limits and extra signals.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantOffer {
    /// What the plant says it is.
    pub id: String,
    /// Its outputs.
    #[serde(default)]
    pub n: usize,
    /// Its inputs.
    #[serde(default)]
    pub m: usize,
    /// Its operating-point input, when it stated one.
    pub u_trim: Option<Vec<f64>>,
    /// Its input limits `(u_min, u_max)` as deviations from trim, when stated.
    pub limits: Option<(Vec<f64>, Vec<f64>)>,
    /// The names of its extra signals.
    pub extra_names: Vec<String>,
}

impl PlantOffer {
    /// The offer in a checked `Hello`.
    pub fn of(hello: &Hello) -> PlantOffer {
        let m = (hello.m as usize).min(MAX_INPUT);
        PlantOffer {
            id: hello.plant_id_str().to_owned(),
            n: hello.n as usize,
            m,
            u_trim: (hello.flags & HELLO_HAS_TRIM != 0).then(|| hello.u_trim[..m].to_vec()),
            limits: (hello.flags & HELLO_HAS_LIMITS != 0)
                .then(|| (hello.u_min[..m].to_vec(), hello.u_max[..m].to_vec())),
            extra_names: (0..hello.n_extra as usize)
                .map(|i| hello.extra_name(i).to_owned())
                .collect(),
        }
    }

    /// The clamp the controller applies to `u` before sending it: the
    /// plant's limits, else none.
    pub fn clamp(&self) -> InputClamp {
        let mut clamp = InputClamp {
            lo: [f64::NEG_INFINITY; MAX_INPUT],
            hi: [f64::INFINITY; MAX_INPUT],
        };
        if let Some((lo, hi)) = &self.limits {
            clamp.lo[..lo.len()].copy_from_slice(lo);
            clamp.hi[..hi.len()].copy_from_slice(hi);
        }
        clamp
    }
}

/// Per-input bounds on the control sent; no allocation when applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputClamp {
    lo: [f64; MAX_INPUT],
    hi: [f64; MAX_INPUT],
}

impl Default for InputClamp {
    fn default() -> Self {
        PlantOffer::default().clamp()
    }
}

impl std::fmt::Display for PlantOffer {
    /// `"id", n 3, m 1, u_trim [..], u in [lo, hi], extras a, b`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}, n {}, m {}", self.id, self.n, self.m)?;
        if let Some(trim) = &self.u_trim {
            write!(f, ", u_trim {trim:?}")?;
        }
        if let Some((lo, hi)) = &self.limits {
            write!(f, ", u from {lo:?} to {hi:?} (from trim)")?;
        }
        if !self.extra_names.is_empty() {
            write!(f, ", extras {}", self.extra_names.join(" "))?;
        }
        Ok(())
    }
}

impl InputClamp {
    /// `u[i]` clamped to the bounds of input `i`.
    #[inline]
    pub fn apply(&self, i: usize, u: f64) -> f64 {
        u.clamp(self.lo[i], self.hi[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_from_the_offer_bound_the_control() {
        let mut hello = Hello {
            m: 1,
            flags: HELLO_HAS_LIMITS,
            ..Hello::default()
        };
        hello.u_min[0] = -0.3;
        hello.u_max[0] = 0.1;
        hello.set_extra_names(["airspeed_kt"]);
        let offer = PlantOffer::of(&hello);
        assert_eq!(offer.extra_names, ["airspeed_kt"]);
        let clamp = offer.clamp();
        assert_eq!(clamp.apply(0, 5.0), 0.1);
        assert_eq!(clamp.apply(0, -5.0), -0.3);
        assert_eq!(InputClamp::default().apply(0, 1e9), 1e9);
        assert_eq!(
            offer.to_string(),
            r#""", n 0, m 1, u from [-0.3] to [0.1] (from trim), extras airspeed_kt"#
        );
    }
}
