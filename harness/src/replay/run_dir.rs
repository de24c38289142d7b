//! A real-time run's directory, read for a replay: its config, which ticks
//! its controller stepped (`ticks.csv`), what its plant held (`plant.json`),
//! and whether its recording is complete. A run that cannot be replayed is
//! refused with the reason.

use std::path::{Path, PathBuf};

use super::timeline::{Timeline, TimelineError};
use crate::config::{ClockMode, ScenarioConfig};
use crate::run::{PlantResult, RecordingSummary};

/// Why a directory cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum Unreplayable {
    /// A file every recorded real-time run has is missing.
    #[error("{dir}: not a recorded real-time run directory (no {file}){hint}")]
    Missing {
        /// The directory.
        dir: PathBuf,
        /// The file it lacks.
        file: &'static str,
        /// What that says about the run.
        hint: &'static str,
    },
    /// A file could not be read or parsed.
    #[error("{path}: {why}")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        why: String,
    },
    /// The recording lost records: some steps are not in it.
    #[error(
        "{0} records of the recording were lost (report.json recording.lost): its steps are incomplete"
    )]
    RecordsLost(u64),
    /// The recording stopped being written.
    #[error("the recording stopped being written: {0}")]
    RecordingFailed(String),
    /// The plant did not log what it held.
    #[error(
        "plant.json has no holds: the run predates replay, or was longer than the plant logs (2^27 ticks)"
    )]
    NoHolds,
    /// The record and the plant's holds contradict each other.
    #[error("the recording and plant.json disagree: {0}")]
    Inconsistent(#[from] TimelineError),
}

/// Everything a replay needs of a recorded run.
#[derive(Debug)]
pub struct RecordedRun {
    /// The run directory.
    pub dir: PathBuf,
    /// Its config, as run.
    pub config: ScenarioConfig,
    /// What happened at each tick.
    pub timeline: Timeline,
    /// Its clock mode (a lockstep run replays trivially).
    pub clock: ClockMode,
}

impl RecordedRun {
    /// Reads the run in `dir`.
    pub fn load(dir: &Path) -> Result<RecordedRun, Unreplayable> {
        let missing = |file, hint| Unreplayable::Missing {
            dir: dir.to_path_buf(),
            file,
            hint,
        };
        let config_path = dir.join("config.toml");
        if !dir.join("report.json").is_file() {
            return Err(missing("report.json", ""));
        }
        if !config_path.is_file() {
            return Err(missing("config.toml", ""));
        }
        let config =
            ScenarioConfig::load(&config_path, &[]).map_err(|e| Unreplayable::Unreadable {
                path: config_path.clone(),
                why: e.to_string(),
            })?;
        let plant: PlantResult = read_json(&dir.join("plant.json")).map_err(|e| match e {
            Unreplayable::Missing { .. } => missing(
                "plant.json",
                ": an external plant's determinism is not the harness's to know",
            ),
            e => e,
        })?;
        check_recording(&dir.join("report.json"))?;
        if !dir.join("ticks.csv").is_file() {
            return Err(missing(
                "ticks.csv",
                ": run.record = false records no steps",
            ));
        }
        let stepped = stepped_ticks(&dir.join("ticks.csv"))?;
        let holds = plant.holds.ok_or(Unreplayable::NoHolds)?;
        let timeline = Timeline::recorded(plant.ticks, &stepped, &holds)?;
        Ok(RecordedRun {
            dir: dir.to_path_buf(),
            clock: config.run.clock,
            config,
            timeline,
        })
    }
}

/// Reads a JSON file; a missing one is [`Unreplayable::Missing`].
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, Unreplayable> {
    let unreadable = |why: String| Unreplayable::Unreadable {
        path: path.to_path_buf(),
        why,
    };
    let text = std::fs::read_to_string(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Unreplayable::Missing {
            dir: path.parent().unwrap_or(Path::new("")).to_path_buf(),
            file: "a result file",
            hint: "",
        },
        _ => unreadable(e.to_string()),
    })?;
    serde_json::from_str(&text).map_err(|e| unreadable(e.to_string()))
}

/// Refuses a run whose recording lost records or stopped being written.
fn check_recording(report: &Path) -> Result<(), Unreplayable> {
    let value: serde_json::Value = read_json(report)?;
    let Some(recording) = value.get("recording").filter(|r| !r.is_null()) else {
        return Err(Unreplayable::Missing {
            dir: report.parent().unwrap_or(Path::new("")).to_path_buf(),
            file: "recording in report.json",
            hint: ": run.record = false records no steps",
        });
    };
    let summary: RecordingSummary =
        serde_json::from_value(recording.clone()).map_err(|e| Unreplayable::Unreadable {
            path: report.to_path_buf(),
            why: format!("recording: {e}"),
        })?;
    if let Some(e) = summary.error {
        return Err(Unreplayable::RecordingFailed(e));
    }
    match summary.lost {
        0 => Ok(()),
        lost => Err(Unreplayable::RecordsLost(lost)),
    }
}

/// The first column of `ticks.csv`: the ticks the controller stepped.
fn stepped_ticks(path: &Path) -> Result<Vec<u64>, Unreplayable> {
    let unreadable = |why: String| Unreplayable::Unreadable {
        path: path.to_path_buf(),
        why,
    };
    let text = std::fs::read_to_string(path).map_err(|e| unreadable(e.to_string()))?;
    let mut ticks = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let field = line.split(',').next().unwrap_or("");
        let tick: u64 = field
            .parse()
            .map_err(|_| unreadable(format!("line {}: tick {field:?} is not a number", i + 1)))?;
        if ticks.last().is_some_and(|&last| tick <= last) {
            return Err(unreadable(format!(
                "line {}: tick {tick} out of order",
                i + 1
            )));
        }
        ticks.push(tick);
    }
    Ok(ticks)
}
