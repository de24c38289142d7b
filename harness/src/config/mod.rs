//! Scenario configuration: the TOML file of docs/files.md, `--set key=value`
//! overrides, and validation with errors that name the key and the value.
//!
//! Loading goes file → TOML table → overrides → typed [`ScenarioConfig`]
//! (unknown keys and wrong types rejected, with the key's dotted path) →
//! range checks ([`ScenarioConfig::validate`]). Every path key is absolute
//! from then on (`paths`).

mod budget;
mod controller_section;
mod limits;
mod overrides;
mod paths;
mod sections;
mod validate;

use std::path::{Path, PathBuf};

pub use budget::{BudgetSection, LatencyLimits, cause_key, latency_key, window_key};
pub use controller_section::{ControllerOptions, ControllerSection};
pub use limits::{HostLimits, MAX_TIME_S, human_bytes, show_f64};
pub use overrides::apply_override;
pub use paths::PATH_KEYS;
pub use sections::{
    ClockMode, CommandKind, CommandSection, OnStall, PlantModel, PlantSection, RunSection,
    TransportKind, WaitMode,
};

/// The first line of every `config.toml` mannhil writes into an output
/// directory; a `config.toml` without it is not overwritten.
pub const WRITTEN_MARKER: &str = "# mannhil: the resolved config as run";

/// Why a configuration was rejected. Every variant names the key or file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{path} is not valid TOML: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A `--set` argument is not of the form `section.key=value`.
    #[error("--set {0:?} must look like section.key=value (e.g. controller.N=5)")]
    Override(String),
    /// A key is unknown or its value has the wrong type.
    #[error("{key}: {message}")]
    Key {
        /// The dotted path of the key, e.g. `controller.N`.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// A value is out of its allowed range (or not finite).
    #[error("{key} {requirement}, got {value}")]
    Range {
        /// The dotted path of the key.
        key: String,
        /// What it must satisfy, e.g. "must be >= 1".
        requirement: String,
        /// The value given.
        value: String,
    },
    /// A value needs more than the machine or the harness's clocks can hold.
    #[error("{key} = {value} needs {need}, more than {limit}")]
    Limit {
        /// The dotted path of the key.
        key: String,
        /// The value given.
        value: String,
        /// What the value needs.
        need: String,
        /// What is there.
        limit: String,
    },
}

/// A whole scenario: the plant, the command, the controller and how to run it.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// The plant and its uncertainty.
    #[serde(default)]
    pub plant: PlantSection,
    /// The reference command `s(t)`.
    #[serde(default)]
    pub command: CommandSection,
    /// The adaptive controller and its gains.
    #[serde(default)]
    pub controller: ControllerSection,
    /// Rate, duration and the real-time settings.
    #[serde(default)]
    pub run: RunSection,
    /// What `mannhil check` holds the run to.
    #[serde(default)]
    pub budget: BudgetSection,
}

impl ScenarioConfig {
    /// Reads `path`, applies each `key=value` of `overrides` in order, and
    /// validates the result. Its paths are relative to `path`'s directory.
    pub fn load(path: &Path, overrides: &[String]) -> Result<ScenarioConfig, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let base_dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml_str(&text, overrides, path, base_dir)
    }

    /// Parses TOML text (named `origin` in errors), applies overrides,
    /// validates. Relative paths in `text` resolve against `base_dir`, those of
    /// `overrides` against the working directory: all are absolute after it.
    pub fn from_toml_str(
        text: &str,
        overrides: &[String],
        origin: &Path,
        base_dir: &Path,
    ) -> Result<ScenarioConfig, ConfigError> {
        let mut table: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ConfigError::Syntax {
                    path: origin.to_path_buf(),
                    message: e.to_string(),
                })?;
        paths::make_absolute(&mut table, base_dir);
        for item in overrides {
            apply_override(&mut table, item)?;
        }
        paths::make_absolute(&mut table, Path::new(""));
        let config: ScenarioConfig = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| {
                let section = e.path().to_string();
                let message = e.into_inner().message().to_string();
                ConfigError::Key {
                    key: key_named(section, &message),
                    message,
                }
            })?;
        config.validate()?;
        Ok(config)
    }

    /// The control period `h = 1 / run.rate_hz`, s.
    pub fn period(&self) -> f64 {
        1.0 / self.run.rate_hz
    }

    /// How long before each tick a real-time process stops sleeping and
    /// starts to spin, ns (see `run.spin_us`).
    pub fn spin_ns(&self) -> u64 {
        const FIFO_SPIN_US: f64 = 400.0;
        let spin_us = match (self.run.spin_us, self.run.realtime_priority) {
            (Some(us), _) => us,
            (None, true) => FIFO_SPIN_US,
            (None, false) => 1e6 / self.run.rate_hz,
        };
        (spin_us * 1e3) as u64
    }

    /// What the built-in plant of this config says it is, e.g.
    /// `mannhil-b747 example=1 substeps=10`.
    pub fn plant_id(&self) -> String {
        let p = &self.plant;
        match p.model {
            PlantModel::Fmu => {
                let file = p.fmu.as_ref().and_then(|f| f.file_name());
                format!(
                    "mannhil-fmu {}",
                    file.map_or("?".into(), |f| f.to_string_lossy())
                )
            }
            model => format!(
                "mannhil-{} example={} substeps={}",
                model, p.example, p.substeps
            ),
        }
    }

    /// Whether the plant is another program: `plant.model = "external"`, or
    /// a `plant.cmd` (`--plant-cmd`), which runs the command whatever model
    /// names the design.
    pub fn plant_is_external(&self) -> bool {
        self.plant.model == PlantModel::External || self.plant.cmd.is_some()
    }

    /// The id the controller requires of the plant's offer: the config's
    /// `plant.id`, else (for a built-in plant) the built-in's own.
    pub fn expected_plant_id(&self) -> Option<String> {
        match &self.plant.id {
            Some(id) => Some(id.clone()),
            None if self.plant_is_external() => None,
            None => Some(self.plant_id()),
        }
    }

    /// The number of ticks in a run: `round(duration_s · rate_hz)`.
    pub fn steps(&self) -> u64 {
        (self.run.duration_s * self.run.rate_hz).round() as u64
    }

    /// The config as TOML text, for the run directory (what was actually
    /// run), headed by [`WRITTEN_MARKER`].
    pub fn to_toml_string(&self) -> String {
        format!(
            "{WRITTEN_MARKER} (--set applied, paths absolute; mannhil overwrites this file)\n{}",
            toml::to_string_pretty(self).expect("a validated config serialises")
        )
    }

    /// Parses the text of [`ScenarioConfig::to_toml_string`], as a child
    /// process receives it (its paths are absolute already).
    pub fn from_resolved_toml(text: &str, origin: &Path) -> Result<ScenarioConfig, ConfigError> {
        Self::from_toml_str(text, &[], origin, Path::new("/"))
    }
}

/// The key an error of `section` is about: an unknown field is named in
/// full (`controller.bogus_key`), like any other key.
fn key_named(section: String, message: &str) -> String {
    let unknown = message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split_once('`'))
        .map(|(field, _)| field);
    match unknown {
        Some(field) if section == "." || section.is_empty() => field.to_owned(),
        Some(field) if section.rsplit('.').next() != Some(field) => format!("{section}.{field}"),
        _ => section,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_key_is_named_with_its_section() {
        let load = |text: &str| {
            ScenarioConfig::from_toml_str(text, &[], Path::new("t.toml"), Path::new("."))
                .unwrap_err()
        };
        let e = load("[controller]\nbogus_key = 1\n").to_string();
        assert!(
            e.starts_with("controller.bogus_key: unknown field `bogus_key`"),
            "{e}"
        );
        let e = load("[run]\nbogus_key = 1\n").to_string();
        assert!(
            e.starts_with("run.bogus_key: unknown field `bogus_key`"),
            "{e}"
        );
        let e = load("[bogus]\nx = 1\n").to_string();
        assert!(e.starts_with("bogus: unknown field `bogus`"), "{e}");
        let e = load("[run]\nrate_hz = \"fast\"\n").to_string();
        assert!(e.starts_with("run.rate_hz: invalid type"), "{e}");
    }

    #[test]
    fn file_paths_resolve_against_its_directory_and_set_paths_against_the_working_one() {
        let text = "[command]\nfile = \"../s.csv\"\n";
        let sets = ["controller.init_weights=w.json".to_string()];
        let config =
            ScenarioConfig::from_toml_str(text, &sets, Path::new("t.toml"), Path::new("/c/d"))
                .unwrap();
        assert_eq!(config.command.file.unwrap(), Path::new("/c/d/../s.csv"));
        let cwd = std::env::current_dir().unwrap();
        assert_eq!(
            config.controller.options.init_weights.unwrap(),
            cwd.join("w.json")
        );
    }

    #[test]
    fn every_shipped_config_round_trips_through_its_text_with_absolute_paths() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            let config =
                ScenarioConfig::load(&path, &["controller.init_weights=w.json".into()]).unwrap();
            let text = config.to_toml_string();
            assert!(text.starts_with(WRITTEN_MARKER));
            let back = ScenarioConfig::from_resolved_toml(&text, Path::new("stdin")).unwrap();
            assert_eq!(back, config, "{}", path.display());
            let weights = back.controller.options.init_weights.unwrap();
            assert!(weights.is_absolute(), "{}", weights.display());
            if let Some(fmu) = back.plant.fmu {
                assert!(fmu.is_absolute(), "{}", fmu.display());
                let name = path.file_name().unwrap().to_str().unwrap();
                let file = match name {
                    "fmu_airframe_mann.toml" => "b747_airframe_fmi3.fmu",
                    _ => "b747_fmi3.fmu",
                };
                assert!(
                    fmu.ends_with(Path::new("target/fmus").join(file)),
                    "{}",
                    fmu.display()
                );
            }
            seen += 1;
        }
        assert!(seen > 0);
    }
}
