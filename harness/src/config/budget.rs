//! `[budget]`: what `mannhil check` holds a real-time run to. The keys per
//! miss cause (`<cause>_misses`) and per latency row (`<row>_p99_ns`,
//! `<row>_p999_ns`) come from [`MissCause::ALL`] and [`Row::ALL`], so a new
//! cause or row is gateable without touching this file.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::run::{MissCause, PerCause, PerRow, Row, WINDOWS};

/// The percentiles of a latency row a budget can bound, ns.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LatencyLimits {
    /// Bound on the p99.
    pub p99: Option<u64>,
    /// Bound on the p99.9.
    pub p999: Option<u64>,
}

/// `[budget]`; a key that is absent is reported but not gated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "BTreeMap<String, toml::Value>",
    into = "BTreeMap<String, toml::Value>"
)]
pub struct BudgetSection {
    /// Allowed deadline misses of any cause.
    pub misses: Option<u64>,
    /// Allowed misses no host stall explains (the harness's own).
    pub unexplained_misses: Option<u64>,
    /// Allowed misses a host stall explains.
    pub stall_misses: Option<u64>,
    /// Allowed misses of each cause (`<cause>_misses`).
    pub by_cause: PerCause<Option<u64>>,
    /// Allowed fraction of ticks missed, any cause (0–1).
    pub max_miss_rate: Option<f64>,
    /// Allowed fraction of ticks missed without a host stall to explain it (0–1).
    pub max_unexplained_rate: Option<f64>,
    /// Allowed longest run of consecutive misses.
    pub max_streak: Option<u64>,
    /// Allowed steps whose step total exceeded `run.budget_periods`.
    pub overruns: Option<u64>,
    /// Bounds on each latency row's tail (`<row>_p99_ns`, `<row>_p999_ns`).
    pub latency: PerRow<LatencyLimits>,
    /// Allowed growth of any process's resident set after warm-up, kB (soaks).
    pub rss_growth_kb: Option<u64>,
    /// Allowed misses in any window of K ticks, for each K of [`WINDOWS`]
    /// (`max_misses_in_<K>`).
    pub misses_in: [Option<u64>; WINDOWS.len()],
    /// Allowed lost states in any window of K ticks (`max_lost_states_in_<K>`).
    pub lost_states_in: [Option<u64>; WINDOWS.len()],
    /// Allowed longest run of lost states on consecutive ticks.
    pub max_lost_streak: Option<u64>,
    /// Allowed increase of the peak deviation over the same run with every
    /// control on time, in any change window, percent (`mannhil replay`).
    pub max_peak_increase_pct: Option<f64>,
    /// Allowed increase of the settling time over that run, in any change
    /// window, s.
    pub max_settling_increase_s: Option<f64>,
}

impl Default for BudgetSection {
    /// Gates only the harness's own misses, at 0.1 % of the ticks; everything
    /// else is reported.
    fn default() -> BudgetSection {
        BudgetSection {
            misses: None,
            unexplained_misses: None,
            stall_misses: None,
            by_cause: PerCause::default(),
            max_miss_rate: None,
            max_unexplained_rate: Some(0.001),
            max_streak: None,
            overruns: None,
            latency: PerRow::default(),
            rss_growth_kb: None,
            misses_in: [None; WINDOWS.len()],
            lost_states_in: [None; WINDOWS.len()],
            max_lost_streak: None,
            max_peak_increase_pct: None,
            max_settling_increase_s: None,
        }
    }
}

/// The key of a cause's count gate.
pub fn cause_key(cause: MissCause) -> String {
    format!("{}_misses", cause.name())
}

/// The key of a row's percentile gate (`q` is `p99` or `p999`).
pub fn latency_key(row: Row, q: &str) -> String {
    format!("{}_{q}_ns", row.name())
}

/// The key of a window gate: `max_<what>_in_<window>`, `what` being
/// `misses` or `lost_states`.
pub fn window_key(what: &str, window: u64) -> String {
    format!("max_{what}_in_{window}")
}

/// The slots of every key holding a number that need not be whole, by name.
fn float_slots(b: &mut BudgetSection) -> [(&'static str, &mut Option<f64>); 4] {
    [
        ("max_miss_rate", &mut b.max_miss_rate),
        ("max_unexplained_rate", &mut b.max_unexplained_rate),
        ("max_peak_increase_pct", &mut b.max_peak_increase_pct),
        ("max_settling_increase_s", &mut b.max_settling_increase_s),
    ]
}

/// The slots of every count key, by name.
fn count_slots(b: &mut BudgetSection) -> Vec<(String, &mut Option<u64>)> {
    let mut slots = vec![
        ("misses".to_string(), &mut b.misses),
        ("unexplained_misses".to_string(), &mut b.unexplained_misses),
        ("stall_misses".to_string(), &mut b.stall_misses),
        ("max_streak".to_string(), &mut b.max_streak),
        ("overruns".to_string(), &mut b.overruns),
        ("rss_growth_kb".to_string(), &mut b.rss_growth_kb),
        ("max_lost_streak".to_string(), &mut b.max_lost_streak),
    ];
    let windows = WINDOWS.iter().zip(&mut b.misses_in);
    slots.extend(windows.map(|(&k, v)| (window_key("misses", k), v)));
    let windows = WINDOWS.iter().zip(&mut b.lost_states_in);
    slots.extend(windows.map(|(&k, v)| (window_key("lost_states", k), v)));
    slots.extend(b.by_cause.iter_mut().map(|(c, v)| (cause_key(c), v)));
    for (row, limits) in b.latency.iter_mut() {
        slots.push((latency_key(row, "p99"), &mut limits.p99));
        slots.push((latency_key(row, "p999"), &mut limits.p999));
    }
    slots
}

impl TryFrom<BTreeMap<String, toml::Value>> for BudgetSection {
    type Error = String;

    fn try_from(keys: BTreeMap<String, toml::Value>) -> Result<BudgetSection, String> {
        let mut b = BudgetSection::default();
        for (key, value) in keys {
            let mut floats = float_slots(&mut b);
            if let Some((_, slot)) = floats.iter_mut().find(|(k, _)| *k == key) {
                let v = value
                    .as_float()
                    .or_else(|| value.as_integer().map(|i| i as f64))
                    .filter(|v| v.is_finite() && *v >= 0.0)
                    .ok_or_else(|| format!("budget.{key} must be a number >= 0, got {value}"))?;
                **slot = Some(v);
                continue;
            }
            let mut slots = count_slots(&mut b);
            let Some((_, slot)) = slots.iter_mut().find(|(k, _)| *k == key) else {
                return Err(format!(
                    "unknown key budget.{key}; the [budget] keys are listed in configs/README.md"
                ));
            };
            let v = value
                .as_integer()
                .and_then(|i| u64::try_from(i).ok())
                .ok_or_else(|| format!("budget.{key} must be a whole number >= 0, got {value}"))?;
            **slot = Some(v);
        }
        Ok(b)
    }
}

impl From<BudgetSection> for BTreeMap<String, toml::Value> {
    fn from(mut b: BudgetSection) -> BTreeMap<String, toml::Value> {
        let mut keys = BTreeMap::new();
        for (key, slot) in float_slots(&mut b) {
            if let Some(v) = *slot {
                keys.insert(key.to_string(), toml::Value::Float(v));
            }
        }
        for (key, slot) in count_slots(&mut b) {
            if let Some(v) = *slot {
                keys.insert(key, toml::Value::Integer(v.min(i64::MAX as u64) as i64));
            }
        }
        keys
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<BudgetSection, String> {
        let keys: BTreeMap<String, toml::Value> = toml::from_str(text).unwrap();
        BudgetSection::try_from(keys)
    }

    #[test]
    fn every_cause_and_row_has_its_keys_and_they_round_trip() {
        let b =
            parse("compute_overrun_misses = 2\nround_trip_p999_ns = 70000\nmax_miss_rate = 0.5")
                .unwrap();
        assert_eq!(b.by_cause[MissCause::ComputeOverrun], Some(2));
        assert_eq!(b.latency[Row::RoundTrip].p999, Some(70_000));
        assert_eq!(b.max_unexplained_rate, Some(0.001), "the default stays");
        let back: BTreeMap<String, toml::Value> = b.clone().into();
        assert_eq!(BudgetSection::try_from(back).unwrap(), b);
        for &row in Row::ALL {
            assert!(parse(&format!("{}_p99_ns = 5", row.name())).is_ok());
        }
    }

    #[test]
    fn unknown_keys_and_wrong_types_are_named() {
        let e = parse("compute_p999 = 5").unwrap_err();
        assert!(e.contains("budget.compute_p999"), "{e}");
        let e = parse("misses = -1").unwrap_err();
        assert!(e.contains("budget.misses") && e.contains("-1"), "{e}");
        let e = parse("max_peak_increase_pct = -5.0").unwrap_err();
        assert!(
            e.contains("budget.max_peak_increase_pct") && e.contains("-5"),
            "{e}"
        );
        let ok = parse("max_peak_increase_pct = 10\nmax_settling_increase_s = 0.5").unwrap();
        assert_eq!(
            (ok.max_peak_increase_pct, ok.max_settling_increase_s),
            (Some(10.0), Some(0.5))
        );
    }
}
