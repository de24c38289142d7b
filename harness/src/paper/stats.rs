//! Median and interquartile range over seeds.

use serde::Serialize;

/// Median and IQR of a metric over seeds; seeds where it is undefined
/// (e.g. never settled) are counted apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// The median, or NaN when no seed has a value.
    pub median: f64,
    /// The 25th percentile (linear interpolation).
    pub q25: f64,
    /// The 75th percentile (linear interpolation).
    pub q75: f64,
    /// How many seeds have a value.
    pub count: usize,
    /// How many seeds have none (`null`).
    pub missing: usize,
}

impl Summary {
    /// Summarises the defined values of `values`.
    pub fn of(values: impl Iterator<Item = Option<f64>>) -> Summary {
        let mut missing = 0;
        let mut defined: Vec<f64> = values
            .filter_map(|v| {
                if v.is_none() {
                    missing += 1;
                }
                v
            })
            .collect();
        defined.sort_by(f64::total_cmp);
        Summary {
            median: quantile(&defined, 0.5),
            q25: quantile(&defined, 0.25),
            q75: quantile(&defined, 0.75),
            count: defined.len(),
            missing,
        }
    }
}

/// The `q`-quantile of sorted `values` by linear interpolation (NaN if empty).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        len => {
            let pos = q * (len - 1) as f64;
            let lo = pos.floor() as usize;
            let hi = pos.ceil() as usize;
            sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_linearly() {
        let s = Summary::of([Some(4.0), Some(1.0), None, Some(3.0), Some(2.0)].into_iter());
        assert_eq!(s.median, 2.5);
        assert_eq!(s.q25, 1.75);
        assert_eq!(s.q75, 3.25);
        assert_eq!((s.count, s.missing), (4, 1));
        assert!(Summary::of(std::iter::empty()).median.is_nan());
    }
}
