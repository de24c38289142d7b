//! Everything a subcommand checks before it starts work: the config with the
//! limits of this machine, and every file it was asked to write. All of it is
//! bad input (exit 2), found before any process starts.

use std::fs::OpenOptions;
use std::path::Path;

use anyhow::Context;

use super::CliError;
use crate::config::{HostLimits, ScenarioConfig};
use crate::scenario::{Scenario, nominal_model};

/// What the scenario will be used for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Use {
    /// In one process, offline (`simulate`).
    Offline,
    /// In real time as two processes; `external`: no plant process of ours.
    Realtime {
        /// An external plant attaches instead of the built-in one.
        external: bool,
    },
}

/// Loads `path` with `overrides`, checks it against what this machine can
/// hold for `usage` (memory, cores, wire capacity), then builds the scenario
/// once to check the model. Every failure is bad input (exit 2).
pub fn load_scenario(
    path: &Path,
    overrides: &[String],
    usage: Use,
) -> Result<ScenarioConfig, CliError> {
    let config = ScenarioConfig::load(path, overrides).map_err(CliError::input)?;
    check_scenario(&config, usage, &HostLimits::read()).map_err(CliError::input)?;
    Ok(config)
}

/// [`load_scenario`] after loading: the limits of `host`, then the model.
pub fn check_scenario(
    config: &ScenarioConfig,
    usage: Use,
    host: &HostLimits,
) -> anyhow::Result<()> {
    if usage == Use::Offline && config.plant.model == crate::config::PlantModel::External {
        anyhow::bail!(
            "plant.model = \"external\": the plant is a program of yours, which `simulate` \
             cannot run (it would simulate only the design model a, b, b_r); run it \
             deterministically with `mannhil run CONFIG --plant-cmd \"…\" --set run.clock=lockstep`"
        );
    }
    let model = nominal_model(config)?;
    let (n, m) = (model.n(), model.m());
    config.check_memory(n, m, host)?;
    if let Use::Realtime { external } = usage {
        config.check_realtime(n, m, external, host)?;
    }
    Scenario::build(config)?;
    Ok(())
}

/// Checks that the file `path` given with `flag` (e.g. `--junit`) can be
/// written, creating its directory: before the work whose result it will hold.
pub fn writable_file(flag: &str, path: &Path) -> Result<(), CliError> {
    let attempt = || -> anyhow::Result<()> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create its directory {}", dir.display()))?;
        }
        let existed = path.exists();
        OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .context("cannot open it for writing")?;
        if !existed {
            let _ = std::fs::remove_file(path);
        }
        Ok(())
    };
    attempt()
        .with_context(|| format!("{flag} {}", path.display()))
        .map_err(CliError::input)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unwritable_file_is_bad_input_before_any_work() {
        let err = writable_file("--junit", Path::new("/proc/mannhil-junit.xml")).unwrap_err();
        assert_eq!(err.code(), 2);
        assert!(
            err.to_string().contains("--junit /proc/mannhil-junit.xml"),
            "{err}"
        );
        let dir = tempfile::tempdir().unwrap();
        let fine = dir.path().join("sub/check.xml");
        writable_file("--junit", &fine).unwrap();
        assert!(!fine.exists(), "the probe leaves no empty file behind");
    }

    #[test]
    fn output_index_past_the_state_is_named() {
        let mut config = ScenarioConfig::default();
        config.plant.output_index = 99;
        let n = nominal_model(&config).unwrap().n();
        let host = HostLimits::read();
        let err = check_scenario(&config, Use::Offline, &host).unwrap_err();
        let expected =
            format!("plant.output_index must be < {n}, the plant's state dimension, got 99");
        assert!(format!("{err:#}").contains(&expected), "{err:#}");
        config.plant.output_index = n - 1;
        check_scenario(&config, Use::Offline, &host).unwrap();
    }
}
