//! One real-time run, in process, into its own directory: what `mannhil run`
//! does, for the subcommands that run many scenarios (`check`, `bench`).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::config::ScenarioConfig;
use crate::output::write_json;
use crate::run::{PlantChoice, RunReport, RunRequest, orchestrate};

/// Files a previous run may have left in a run directory.
const STALE: [&str; 6] = [
    "plant.json",
    "controller.json",
    "report.json",
    "trajectory.csv",
    "metrics.json",
    "latency.hlog",
];

/// Runs `config` (read from `config_path` with `overrides`, which the child
/// processes re-apply) with the built-in plant into `out`, writing
/// `config.toml` and `report.json` beside the children's files.
pub fn run_in_dir(
    config_path: &Path,
    overrides: &[String],
    config: &ScenarioConfig,
    out: &Path,
    stop: Arc<AtomicBool>,
) -> anyhow::Result<RunReport> {
    std::fs::create_dir_all(out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    for stale in STALE {
        let _ = std::fs::remove_file(out.join(stale));
    }
    std::fs::write(out.join("config.toml"), config.to_toml_string())?;
    let report = orchestrate(&RunRequest {
        config_path,
        overrides,
        config,
        out,
        plant: PlantChoice::Builtin,
        stop,
    })?;
    write_json(&out.join("report.json"), &report)?;
    Ok(report)
}
