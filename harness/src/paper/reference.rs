//! The numbers `mannhil paper` is compared with: the paper's Tables 1 and 2
//! and the independent implementation's medians of docs/model.md §3.

use super::Role;

/// A published value of one controller in one example.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    /// The example.
    pub example: u32,
    /// The controller.
    pub role: Role,
    /// Peak deviation, degrees.
    pub peak_deviation_deg: f64,
    /// Settling time after the first change, s.
    pub settling_time_s: f64,
}

/// The paper's Table 1 (peak) and Table 2 (settling time).
pub const PAPER: &[Reference] = &[
    Reference {
        example: 1,
        role: Role::NnI,
        peak_deviation_deg: 0.54,
        settling_time_s: 6.61,
    },
    Reference {
        example: 1,
        role: Role::NnII,
        peak_deviation_deg: 0.51,
        settling_time_s: 5.91,
    },
    Reference {
        example: 1,
        role: Role::Mann,
        peak_deviation_deg: 0.38,
        settling_time_s: 3.45,
    },
    Reference {
        example: 2,
        role: Role::NnI,
        peak_deviation_deg: 0.89,
        settling_time_s: 6.55,
    },
    Reference {
        example: 2,
        role: Role::NnII,
        peak_deviation_deg: 0.70,
        settling_time_s: 5.43,
    },
    Reference {
        example: 2,
        role: Role::Mann,
        peak_deviation_deg: 0.47,
        settling_time_s: 4.1,
    },
];

/// docs/model.md §3: medians over 40 seeds of an independent implementation of the spec.
pub const REFERENCE: &[Reference] = &[
    Reference {
        example: 1,
        role: Role::NnI,
        peak_deviation_deg: 0.431,
        settling_time_s: 4.78,
    },
    Reference {
        example: 1,
        role: Role::NnII,
        peak_deviation_deg: 0.404,
        settling_time_s: 4.52,
    },
    Reference {
        example: 1,
        role: Role::Mann,
        peak_deviation_deg: 0.360,
        settling_time_s: 4.02,
    },
    Reference {
        example: 2,
        role: Role::NnI,
        peak_deviation_deg: 0.381,
        settling_time_s: 4.53,
    },
    Reference {
        example: 2,
        role: Role::NnII,
        peak_deviation_deg: 0.361,
        settling_time_s: 4.29,
    },
    Reference {
        example: 2,
        role: Role::Mann,
        peak_deviation_deg: 0.319,
        settling_time_s: 3.74,
    },
];

/// The entry of `table` for `example` and `role`, if published.
pub fn lookup(table: &[Reference], example: u32, role: Role) -> Option<&Reference> {
    table
        .iter()
        .find(|r| r.example == example && r.role == role)
}
