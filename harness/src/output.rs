//! Small helpers shared by the subcommands' output: run directories, JSON
//! files, progress bars and one-line summaries.

use std::path::{Path, PathBuf};

use controller::ControllerKind;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::config::ScenarioConfig;
use crate::record::Metrics;

/// `runs/<command>-<config file stem>`.
pub fn default_dir(command: &str, config: &Path) -> PathBuf {
    PathBuf::from("runs").join(format!("{command}-{}", config_stem(config)))
}

/// A config file's name without its extension (`scenario` when it has none).
pub fn config_stem(config: &Path) -> String {
    config
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into())
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n")
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

/// A progress bar on stderr when it is a terminal, hidden otherwise.
pub fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})")
            .expect("static template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// The controller as the paper names it, e.g. `MANN N=4 n_s=1`.
pub fn controller_label(config: &ScenarioConfig) -> String {
    let c = &config.controller.params;
    match c.kind {
        ControllerKind::Mann => format!("MANN N={} n_s={}", c.n_hidden, c.n_s),
        ControllerKind::Nn => format!("NN N={}", c.n_hidden),
    }
}

/// Two lines describing what a config runs.
pub fn describe_scenario(config: &ScenarioConfig) -> String {
    let c = &config.controller.params;
    let extras = match c.kind {
        ControllerKind::Mann => format!(
            ", c_w={}, w_q={}, w_regressor={:?}",
            c.c_w, c.w_q, c.w_regressor
        ),
        ControllerKind::Nn => String::new(),
    };
    let p = &config.plant;
    let design = match p.model {
        crate::config::PlantModel::External => "the config's a, b, b_r".to_string(),
        model => format!("the {model} model"),
    };
    let plant = match (&p.model, &p.fmu, &p.cmd) {
        (_, _, Some(cmd)) => format!("external `{cmd}` (designed on {design})"),
        (crate::config::PlantModel::External, _, None) => {
            format!("external, attached by hand (designed on {design})")
        }
        (crate::config::PlantModel::Fmu, Some(fmu), None) => format!("FMU {}", fmu.display()),
        _ => format!(
            "{}, example {}, {} RK4 sub-steps",
            p.model, p.example, p.substeps
        ),
    };
    format!(
        "  controller  {} (γ_w={}, γ_v={}{extras}), seed {}\n  plant       {plant}, {} Hz, {} s",
        controller_label(config),
        c.gamma_w,
        c.gamma_v,
        config.controller.options.seed,
        config.run.rate_hz,
        config.run.duration_s,
    )
}

fn seconds(value: Option<f64>) -> String {
    value.map_or_else(|| "–".into(), |s| format!("{s:.3} s"))
}

/// The docs/model.md §3 metrics in a few lines.
pub fn metrics_summary(metrics: &Metrics) -> String {
    let peak = metrics
        .peak_deviation_deg
        .map_or_else(|| "–".into(), |p| format!("{p:.4}°"));
    let mut text = format!(
        "  peak deviation      {peak}  (after the first change)\n  settling time       {} after the first change, {} after the second  (–: never settled, or not reached)\n  max tracking error  {:.6}",
        seconds(metrics.settling_time_s),
        seconds(metrics.settling_time_2_s),
        metrics.max_tracking_error,
    );
    if let Some(t) = metrics.diverged_at_s {
        let why = metrics.diverged_reason.as_deref().unwrap_or("");
        text.push_str(&format!("\n  DIVERGED at t = {t} s: {why}"));
    }
    text
}

/// `wrote DIR/{a,b}` for those of `names` that exist in `out` (a process
/// that died leaves some unwritten), or `wrote nothing into DIR`.
pub fn wrote(out: &Path, names: &[&str]) -> String {
    let present: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| out.join(n).is_file())
        .collect();
    match present.as_slice() {
        [] => format!("wrote nothing into {}", out.display()),
        [one] => format!("wrote {}/{one}", out.display()),
        many => format!("wrote {}/{{{}}}", out.display(), many.join(",")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrote_lists_only_what_exists() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        assert!(wrote(d, &["a.json", "b.csv"]).starts_with("wrote nothing"));
        std::fs::write(d.join("b.csv"), "x").unwrap();
        assert_eq!(
            wrote(d, &["a.json", "b.csv"]),
            format!("wrote {}/b.csv", d.display())
        );
        std::fs::write(d.join("a.json"), "x").unwrap();
        assert!(wrote(d, &["a.json", "b.csv"]).ends_with("/{a.json,b.csv}"));
    }
}
