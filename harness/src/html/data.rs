//! What a report page reads: the files of a run directory (docs/files.md),
//! never the run layer's in-memory types, so a page can be drawn for any
//! directory a run, simulate, bench or check left behind.

use std::path::{Path, PathBuf};

use hdrhistogram::Histogram;
use serde_json::Value;

use crate::bench::read_tagged;
use crate::config::ScenarioConfig;
use crate::scenario::Scenario;

/// The latency rows of docs/timing.md, in report order, by name.
pub fn row_names() -> impl Iterator<Item = &'static str> {
    crate::run::Row::ALL.iter().map(|r| r.name())
}

/// What kind of directory a path is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DirKind {
    /// A real-time run (`report.json`).
    Run,
    /// An offline `simulate` (`metrics.json`, no `report.json`).
    Simulate,
    /// A `bench` sweep (`bench.json`).
    Bench,
    /// A `check` (`check.json`).
    Check,
}

/// Why a directory cannot be reported.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The path is no directory.
    #[error("DIR `{0}` is not a directory")]
    NotADir(PathBuf),
    /// The directory holds none of the files a report reads.
    #[error(
        "DIR `{0}` holds no report.json, metrics.json, bench.json or check.json: not a mannhil run, simulate, bench or check directory"
    )]
    Unknown(PathBuf),
    /// A file is malformed.
    #[error("{path}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Classifies `dir`.
pub fn dir_kind(dir: &Path) -> Result<DirKind, DataError> {
    if !dir.is_dir() {
        return Err(DataError::NotADir(dir.to_path_buf()));
    }
    let has = |f: &str| dir.join(f).is_file();
    Ok(if has("bench.json") {
        DirKind::Bench
    } else if has("check.json") {
        DirKind::Check
    } else if has("report.json") {
        DirKind::Run
    } else if has("metrics.json") {
        DirKind::Simulate
    } else {
        return Err(DataError::Unknown(dir.to_path_buf()));
    })
}

/// A numeric CSV held by column.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    /// Column names.
    pub header: Vec<String>,
    /// Columns, each as long as the file has rows.
    pub cols: Vec<Vec<f64>>,
}

impl Csv {
    /// Parses `text` (non-numeric cells read as NaN).
    pub fn parse(text: &str) -> Csv {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(str::to_string)
            .collect();
        let mut cols = vec![Vec::new(); header.len()];
        for line in lines.filter(|l| !l.is_empty()) {
            for (i, cell) in line.split(',').enumerate().take(header.len()) {
                cols[i].push(cell.parse().unwrap_or(f64::NAN));
            }
        }
        Csv { header, cols }
    }

    /// The column named `name`.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(&self.cols[i])
    }

    /// The columns whose names start with `prefix`, with their names.
    pub fn cols_with(&self, prefix: &str) -> Vec<(&str, &[f64])> {
        self.header
            .iter()
            .zip(&self.cols)
            .filter(|(h, _)| h.starts_with(prefix))
            .map(|(h, c)| (h.as_str(), c.as_slice()))
            .collect()
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.cols.first().map_or(0, Vec::len)
    }

    /// Whether there is no row.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One row of `misses.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Miss {
    /// Tick number.
    pub tick: u64,
    /// The attributed cause (snake_case).
    pub cause: String,
    /// The kind of the pause that explains it (`None`: none does).
    pub stall: Option<String>,
    /// How late, ns.
    pub late_ns: f64,
}

fn parse_misses(text: &str) -> Vec<Miss> {
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            Some(Miss {
                tick: f.first()?.parse().ok()?,
                cause: f.get(1)?.to_string(),
                stall: Some(f.get(2)?.to_string()).filter(|k| !k.is_empty()),
                late_ns: f.get(3)?.parse().ok()?,
            })
        })
        .collect()
}

/// Everything a run or simulate directory holds that a page draws.
#[derive(Debug)]
pub struct RunDir {
    /// The directory.
    pub path: PathBuf,
    /// Run or simulate.
    pub kind: DirKind,
    /// `report.json` (runs).
    pub report: Option<Value>,
    /// `metrics.json`.
    pub metrics: Option<Value>,
    /// `config.toml` as written.
    pub config_text: Option<String>,
    /// `config.toml` parsed.
    pub config: Option<ScenarioConfig>,
    /// `trajectory.csv`.
    pub trajectory: Option<Csv>,
    /// `ticks.csv` (runs).
    pub ticks: Option<Csv>,
    /// `signals.csv` (runs with `run.record_signals`).
    pub signals: Option<Csv>,
    /// `misses.csv` (runs).
    pub misses: Option<Vec<Miss>>,
    /// `resources.csv` (runs).
    pub resources: Option<Csv>,
    /// The tagged histograms of `latency.hlog`, in [`row_names`] order.
    pub hists: Vec<(String, Histogram<u64>)>,
    /// The uncertainty's change times, s (from the config).
    pub change_times: Vec<f64>,
}

fn read_json(path: &Path) -> Result<Option<Value>, DataError> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(None);
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| DataError::Malformed {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// Reads `file` in `dir` as JSON, if it is there.
pub fn json_in(dir: &Path, file: &str) -> Result<Option<Value>, DataError> {
    read_json(&dir.join(file))
}

impl RunDir {
    /// Loads a run or simulate directory.
    pub fn load(dir: &Path) -> Result<RunDir, DataError> {
        let kind = dir_kind(dir)?;
        let text = |f: &str| std::fs::read_to_string(dir.join(f)).ok();
        let config_text = text("config.toml");
        let config = config_text
            .as_ref()
            .and_then(|_| ScenarioConfig::load(&dir.join("config.toml"), &[]).ok());
        let change_times = config
            .as_ref()
            .and_then(|c| Scenario::build(c).ok())
            .map(|s| s.plant.change_times().to_vec())
            .unwrap_or_default();
        let mut hists = Vec::new();
        let hlog = dir.join("latency.hlog");
        if hlog.is_file() {
            for row in row_names() {
                let h = read_tagged(&hlog, row).map_err(|e| DataError::Malformed {
                    path: hlog.clone(),
                    message: e.to_string(),
                })?;
                if let Some(h) = h.filter(|h| !h.is_empty()) {
                    hists.push((row.to_string(), h));
                }
            }
        }
        Ok(RunDir {
            path: dir.to_path_buf(),
            kind,
            report: json_in(dir, "report.json")?,
            metrics: json_in(dir, "metrics.json")?,
            config_text,
            config,
            trajectory: text("trajectory.csv").map(|t| Csv::parse(&t)),
            ticks: text("ticks.csv").map(|t| Csv::parse(&t)),
            signals: text("signals.csv").map(|t| Csv::parse(&t)),
            resources: text("resources.csv").map(|t| Csv::parse(&t)),
            misses: text("misses.csv").map(|t| parse_misses(&t)),
            hists,
            change_times,
        })
    }

    /// The run's period, s (1 ms when unknown).
    pub fn period_s(&self) -> f64 {
        self.config.as_ref().map_or(1e-3, |c| 1.0 / c.run.rate_hz)
    }

    /// A short name: the directory's last component.
    pub fn name(&self) -> String {
        self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// The histogram of row `row`, if recorded.
    pub fn hist(&self, row: &str) -> Option<&Histogram<u64>> {
        self.hists.iter().find(|(r, _)| r == row).map(|(_, h)| h)
    }

    /// `report.json`'s value at a JSON pointer, e.g. `/deadline/misses`.
    pub fn at(&self, pointer: &str) -> Option<&Value> {
        self.report.as_ref()?.pointer(pointer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_columns_and_misses_parse() {
        let c = Csv::parse("t,x_0,x_1\n0,1,2\n0.1,3,oops\n");
        assert_eq!(c.len(), 2);
        assert_eq!(c.col("x_0"), Some(&[1.0, 3.0][..]));
        assert!(c.col("x_1").unwrap()[1].is_nan());
        assert_eq!(c.cols_with("x_").len(), 2);
        let m = parse_misses("tick,cause,stall,late_ns\n7,state_late,hypervisor,12\n");
        assert_eq!(m[0].tick, 7);
        assert_eq!(m[0].stall.as_deref(), Some("hypervisor"));
    }

    #[test]
    fn a_directory_without_results_is_named_in_the_error() {
        let dir = tempfile::tempdir().unwrap();
        let e = dir_kind(dir.path()).unwrap_err().to_string();
        assert!(e.contains(&dir.path().display().to_string()), "{e}");
        let e = dir_kind(Path::new("/nonexistent")).unwrap_err().to_string();
        assert!(e.contains("/nonexistent"), "{e}");
    }
}
