//! Baselines: a bench's numbers saved under stable row keys, and a later
//! bench compared with them metric by metric (lower is better for all).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::scaling::{ScalingFit, ScalingPoint};
use super::sweep::FloorGroup;

/// Why a baseline could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum BaselineError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not a baseline.
    #[error("{path} is not a mannhil bench baseline: {source}")]
    Format {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        source: serde_json::Error,
    },
    /// The baseline holds another kind of bench or none of the rows.
    #[error("{path} shares no row with this bench (it is a {kind} baseline with rows {rows})")]
    NoCommonRows {
        /// The file.
        path: PathBuf,
        /// `sweep` or `scaling`.
        kind: String,
        /// Its row keys.
        rows: String,
    },
}

/// The saved numbers of one bench.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// `sweep` or `scaling`.
    pub kind: String,
    /// The host it was measured on.
    pub host: String,
    /// Unix time of the measurement, s.
    pub measured_unix_s: u64,
    /// Row key → metric → value (lower is better).
    pub rows: BTreeMap<String, BTreeMap<String, f64>>,
}

fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

fn host() -> String {
    let h = crate::host::HostFingerprint::read();
    format!("{} ({}, {} cores)", h.hostname, h.cpu_model, h.cores)
}

impl Baseline {
    /// The sweep's latencies and overhead ratios, by row label.
    pub fn of_sweep(groups: &[FloorGroup]) -> Baseline {
        let rows = groups
            .iter()
            .flat_map(|g| &g.rows)
            .map(|r| {
                let metrics = [
                    ("rt_p50", r.round_trip.p50 as f64),
                    ("rt_p99", r.round_trip.p99 as f64),
                    ("rt_p999", r.round_trip.p999 as f64),
                    ("compute_p50", r.compute.p50 as f64),
                    ("compute_p99", r.compute.p99 as f64),
                    ("compute_p999", r.compute.p999 as f64),
                    ("overhead_p50", r.overhead_p50),
                    ("overhead_p99", r.overhead_p99),
                ];
                (
                    r.scenario.clone(),
                    metrics.map(|(k, v)| (k.to_string(), v)).into(),
                )
            })
            .collect();
        Baseline {
            kind: "sweep".into(),
            host: host(),
            measured_unix_s: unix_now(),
            rows,
        }
    }

    /// The scaling medians by point, and each fit's ns per term (the intercept
    /// is too noisy to gate).
    pub fn of_scaling(points: &[ScalingPoint], fits: &[ScalingFit]) -> Baseline {
        let mut rows: BTreeMap<String, BTreeMap<String, f64>> = points
            .iter()
            .map(|p| (p.key(), [("median_ns".to_string(), p.median_ns)].into()))
            .collect();
        for f in fits {
            rows.insert(
                format!("{} fit", f.controller),
                [("ns_per_term".to_string(), f.fit.slope)].into(),
            );
        }
        Baseline {
            kind: "scaling".into(),
            host: host(),
            measured_unix_s: unix_now(),
            rows,
        }
    }

    /// Reads a baseline saved by [`Baseline::save`].
    pub fn load(path: &Path) -> Result<Baseline, BaselineError> {
        let text = std::fs::read_to_string(path).map_err(|source| BaselineError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|source| BaselineError::Format {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Writes the baseline as JSON.
    pub fn save(&self, path: &Path) -> Result<(), BaselineError> {
        let text = serde_json::to_string_pretty(self).expect("plain data serialises");
        std::fs::write(path, text + "\n").map_err(|source| BaselineError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// One metric of one row, old beside new.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compared {
    /// The row key.
    pub row: String,
    /// The metric.
    pub metric: String,
    /// The baseline's value.
    pub old: f64,
    /// This bench's value.
    pub new: f64,
    /// `new / old`.
    pub ratio: f64,
    /// `ratio > threshold`.
    pub regression: bool,
}

/// Compares `new` with `old` (read from `path`) row by row and metric by
/// metric; a ratio above `threshold` is a regression. Metrics that cannot be
/// compared (an old value of zero or less) are left out.
pub fn compare(
    old: &Baseline,
    new: &Baseline,
    threshold: f64,
    path: &Path,
) -> Result<Vec<Compared>, BaselineError> {
    let mut out = Vec::new();
    for (row, metrics) in &new.rows {
        let Some(before) = old.rows.get(row) else {
            continue;
        };
        for (metric, &value) in metrics {
            let Some(&was) = before.get(metric) else {
                continue;
            };
            if !(was > 0.0 && value.is_finite()) {
                continue;
            }
            let ratio = value / was;
            out.push(Compared {
                row: row.clone(),
                metric: metric.clone(),
                old: was,
                new: value,
                ratio,
                regression: ratio > threshold,
            });
        }
    }
    if out.is_empty() {
        return Err(BaselineError::NoCommonRows {
            path: path.to_path_buf(),
            kind: old.kind.clone(),
            rows: old.rows.keys().cloned().collect::<Vec<_>>().join(", "),
        });
    }
    Ok(out)
}

/// The comparison as a table, regressions marked.
pub fn format_comparison(compared: &[Compared], threshold: f64) -> String {
    let mut s = format!(
        "{:<30} {:<14} {:>12} {:>12} {:>7}\n",
        "row", "metric", "baseline", "now", "ratio"
    );
    for c in compared {
        s.push_str(&format!(
            "{:<30} {:<14} {:>12.2} {:>12.2} {:>6.2}x{}\n",
            c.row,
            c.metric,
            c.old,
            c.new,
            c.ratio,
            if c.regression {
                format!("  REGRESSION (> {threshold}x)")
            } else {
                String::new()
            }
        ));
    }
    s
}
