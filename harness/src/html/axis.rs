//! The axes of an inline-SVG chart: linear or log mapping, fitted ranges,
//! automatic ticks and compact tick numbers.

/// How an axis maps values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (values ≤ 0 are dropped).
    Log,
}

/// One axis: its range, scale, title and optional hand-placed ticks.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Mapping.
    pub scale: Scale,
    /// Title.
    pub label: String,
    /// Ticks as (value, text); computed when empty.
    pub ticks: Vec<(f64, String)>,
}

impl Axis {
    /// An axis over `[lo, hi]`, widened when degenerate.
    pub fn new(lo: f64, hi: f64, scale: Scale, label: &str) -> Axis {
        let (mut lo, mut hi) = (lo, hi);
        if scale == Scale::Log {
            lo = lo.max(hi * 1e-9).max(f64::MIN_POSITIVE);
        }
        if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
            let mid = if lo.is_finite() { lo } else { 0.0 };
            (lo, hi) = match scale {
                Scale::Linear => (mid - 1.0, mid + 1.0),
                Scale::Log => ((mid / 2.0).max(1e-3), mid.max(1e-3) * 2.0),
            };
        }
        Axis {
            lo,
            hi,
            scale,
            label: label.to_string(),
            ticks: Vec::new(),
        }
    }

    /// The axis fitted to `values` (a margin of 5 %, ×1.3 on a log axis).
    pub fn fit(values: impl Iterator<Item = f64>, scale: Scale, label: &str) -> Axis {
        let (lo, hi) = values
            .filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        match scale {
            Scale::Linear => {
                let pad = ((hi - lo) * 0.05).max(hi.abs() * 1e-6).max(1e-12);
                Axis::new(lo - pad, hi + pad, scale, label)
            }
            Scale::Log => Axis::new(lo / 1.3, hi * 1.3, scale, label),
        }
    }

    /// Where `v` falls along the axis, as a fraction of its length.
    pub(super) fn unit(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log => (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10()),
        }
    }

    /// Ticks over the axis's range: 1-2-5 steps on a linear axis, decades
    /// (with 2 and 5 when narrow) on a log axis.
    pub(super) fn auto_ticks(&self) -> Vec<(f64, String)> {
        match self.scale {
            Scale::Log => {
                let (a, b) = (
                    self.lo.log10().floor() as i32,
                    self.hi.log10().ceil() as i32,
                );
                let steps: &[f64] = if b - a <= 2 { &[1.0, 2.0, 5.0] } else { &[1.0] };
                (a..=b)
                    .flat_map(|e| steps.iter().map(move |m| m * 10f64.powi(e)))
                    .filter(|v| *v >= self.lo && *v <= self.hi)
                    .map(|v| (v, number(v)))
                    .collect()
            }
            Scale::Linear => {
                let raw = (self.hi - self.lo) / 5.0;
                let mag = 10f64.powf(raw.log10().floor());
                let step = [1.0, 2.0, 5.0, 10.0]
                    .iter()
                    .map(|m| m * mag)
                    .find(|s| *s >= raw)
                    .unwrap_or(raw);
                let first = (self.lo / step).ceil() as i64;
                let last = (self.hi / step).floor() as i64;
                (first..=last)
                    .map(|k| k as f64 * step)
                    .map(|v| (v, number(v)))
                    .collect()
            }
        }
    }
}

/// A compact number: 3 significant digits, SI-free.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        let digits = (-a.log10().floor()) as usize + 2;
        format!("{v:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(number(12345.0), "12345");
        assert_eq!(number(0.000123), "1.2e-4");
        assert_eq!(number(0.0123), "0.0123");
        assert_eq!(number(2.5), "2.50");
        assert_eq!(number(0.0), "0");
    }
}
