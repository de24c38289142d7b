//! The run's weakly-hard profile held to the margins `mannhil margin`
//! found for its controller (`check --margins margin.json`): the misses
//! in any window of the burst interval against the longest bursts that
//! kept the peak within the margin's bound, and the miss rate against the
//! largest random miss probability that did, both with the plant holding
//! the last control as a real-time run does.

use std::path::Path;

use serde::Deserialize;

use super::Gate;
use super::budget::Unit;
use crate::margin::{FaultKind, MarginRow, OnMiss};
use crate::run::{RunReport, WINDOWS};

/// What `check` reads of a `margin.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct Margins {
    /// Ticks from one burst to the next in the bursts rows.
    pub burst_every: u32,
    /// The peak bound the rows were searched for, percent.
    pub peak_pct: f64,
    /// Every row of the table.
    pub rows: Vec<MarginRow>,
}

/// Why a margins file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum MarginsError {
    /// It cannot be read.
    #[error("--margins {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// It is not a `margin.json`.
    #[error("--margins {path}: not a margin.json of mannhil margin: {source}")]
    Parse {
        /// The file.
        path: String,
        /// Why.
        source: serde_json::Error,
    },
    /// Its burst interval is not a window the run's profile counts.
    #[error(
        "--margins {path}: burst_every = {every}, but a run's profile counts windows of {WINDOWS:?} ticks; run mannhil margin with --burst-every 100"
    )]
    Window {
        /// The file.
        path: String,
        /// Its burst interval.
        every: u32,
    },
}

impl Margins {
    /// Reads `path`.
    pub fn load(path: &Path) -> Result<Margins, MarginsError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MarginsError::Read {
            path: shown.clone(),
            source,
        })?;
        let m: Margins = serde_json::from_str(&text).map_err(|source| MarginsError::Parse {
            path: shown.clone(),
            source,
        })?;
        if !WINDOWS.contains(&u64::from(m.burst_every)) {
            return Err(MarginsError::Window {
                path: shown,
                every: m.burst_every,
            });
        }
        Ok(m)
    }

    /// The held-control row of `kind` for `controller` at `rate_hz`.
    fn row(&self, controller: &str, rate_hz: f64, kind: FaultKind) -> Option<&MarginRow> {
        self.rows.iter().find(|r| {
            r.controller == controller
                && r.rate_hz == rate_hz
                && r.kind == kind
                && r.on_miss == Some(OnMiss::Hold)
        })
    }

    /// The two margin gates of a run of `controller`; reported but not
    /// gated when the file has no margin for it at the run's rate.
    pub fn gates(&self, controller: &str, report: &RunReport) -> Vec<Gate> {
        let Some(d) = report.deadline.as_ref() else {
            return Vec::new();
        };
        let every = u64::from(self.burst_every);
        let ticks = (d.met + d.misses).max(1) as f64;
        let missing = format!("the margins hold no {controller} at {} Hz", report.rate_hz);
        let bursts = self.row(controller, report.rate_hz, FaultKind::Bursts);
        let random = self.row(controller, report.rate_hz, FaultKind::Misses);
        let why = |r: Option<&MarginRow>, what: &str| {
            r.map_or(missing.clone(), |r| {
                format!(
                    "{what} {} kept {controller}'s peak within +{} % (stable to {}), the plant holding",
                    r.within_max, self.peak_pct, r.stable_max
                )
            })
        };
        vec![
            Gate {
                key: format!("margin_misses_in_{every}"),
                actual: d
                    .weakly_hard
                    .misses
                    .most_in(every)
                    .map_or(f64::NAN, |m| m as f64),
                limit: bursts.map(|r| r.within_max),
                unit: Unit::Count,
                why: why(
                    bursts,
                    &format!("in margin, bursts of misses every {every} ticks: up to"),
                ),
            },
            Gate {
                key: "margin_miss_rate".into(),
                actual: d.misses as f64 / ticks,
                limit: random.map(|r| r.within_max),
                unit: Unit::Rate,
                why: why(
                    random,
                    "in margin, misses at random with a probability up to",
                ),
            },
        ]
    }
}
