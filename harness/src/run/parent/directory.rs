//! One real-time run into its own directory, as `mannhil run`, `check` and
//! `bench` all do it: clear the files a previous run left, record the config,
//! run, and write `report.json`.

use crate::output::write_json;
use crate::run::recording::mcap::is_segment_name;
use crate::run::{RunReport, RunRequest, orchestrate};

/// Files a previous run may have left in a run directory.
const STALE: [&str; 8] = [
    "plant.json",
    "controller.json",
    "report.json",
    "trajectory.csv",
    "metrics.json",
    "latency.hlog",
    "ticks.csv",
    "misses.csv",
];

/// Every file a run leaves in its directory, for the summary and for
/// `--out` protection.
pub const OUTPUTS: [&str; 8] = [
    "report.json",
    "recording.mcap",
    "trajectory.csv",
    "metrics.json",
    "latency.hlog",
    "config.toml",
    "plant.json",
    "controller.json",
];

/// Runs `request` into `request.out`, writing `config.toml` (the config as
/// run) and `report.json` beside the children's files.
pub fn run_in_dir(request: &RunRequest<'_>) -> anyhow::Result<RunReport> {
    let out = request.out;
    std::fs::create_dir_all(out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    for stale in STALE {
        let _ = std::fs::remove_file(out.join(stale));
    }
    for entry in std::fs::read_dir(out).into_iter().flatten().flatten() {
        if entry.file_name().to_str().is_some_and(is_segment_name) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    let config = out.join("config.toml");
    std::fs::write(&config, request.config.to_toml_string())
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", config.display()))?;
    // A quarter of the startup timeout: iceoryx2 must be usable well within it.
    let bound = std::time::Duration::from_secs_f64(request.config.run.startup_timeout_s / 4.0);
    let names = super::stale::DynamicNames::of_global_config();
    super::stale::check_stale(std::path::Path::new(super::stale::SHM_DIR), &names, bound)?;
    let report = orchestrate(request)?;
    write_json(&out.join("report.json"), &report)?;
    Ok(report)
}
