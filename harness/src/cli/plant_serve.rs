//! `mannhil plant-node --serve`: the built-in plant, one run after another,
//! for a bench on another host (`mannhil bench --plant-peer ENDPOINT`).
//!
//! Between runs the node keeps a desk on its endpoints
//! ([`ServeDesk`]); a request names the next run's id, rate, length and
//! wait, which the node applies over its own config and `--set`s (no other
//! key crosses the network). It accepts, closes the desk, runs the plant on
//! the same endpoints, writes `<out>/<run id>/plant.json` and opens the desk
//! again.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::CliError;
use super::outdir::OutDir;
use super::plant_node::PlantNodeArgs;
use crate::config::ScenarioConfig;
use crate::output::write_json;
use crate::run::run_plant;
use crate::transport::zenoh::ZenohSettings;
use crate::transport::zenoh::serve::{
    SERVE_WAIT_EVENT, SERVE_WAIT_POLL, ServeDesk, ServeRequest, check_request,
};
use crate::transport::{RunId, Transport, WireError};

/// How long the desk waits for the last run's session to free the endpoints.
const REOPEN_WITHIN: Duration = Duration::from_secs(5);

/// How often the desk looks at the stop flag while waiting for a request.
const POLL: Duration = Duration::from_millis(200);

/// Serves runs until Ctrl-C or `--runs`; exits with the first failed run's
/// code (0 when every run completed).
pub fn serve(args: &PlantNodeArgs, transport: Transport) -> Result<ExitCode, CliError> {
    let Transport::Zenoh(settings) = transport else {
        return Err(CliError::input(anyhow::anyhow!(
            "--serve needs run.transport = \"zenoh\" (the config says \"iceoryx2\"): add --set run.transport=zenoh"
        )));
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join("plant-node-serve"));
    let claimed = OutDir::claim(&out)?;
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    eprintln!(
        "mannhil plant-node --serve  on {:?} for `mannhil bench --plant-peer {}` ({})",
        settings.listen,
        settings
            .listen
            .first()
            .or(settings.connect.first())
            .map_or("", |e| e.as_str()),
        args.runs
            .map_or("Ctrl-C ends".into(), |r| format!("{r} runs")),
    );
    let (mut served, mut code) = (0u64, 0u8);
    while args.runs.is_none_or(|r| served < r) {
        let Some((config, run_id)) = take_request(args, &settings, &stop)? else {
            break;
        };
        let result = run_plant(
            &config,
            run_id,
            Transport::Zenoh(settings.clone()),
            stop.clone(),
        );
        let dir = claimed.path().join(run_id.to_string());
        std::fs::create_dir_all(&dir).map_err(|e| {
            CliError::harness(anyhow::Error::new(e).context(dir.display().to_string()))
        })?;
        let path = dir.join("plant.json");
        write_json(&path, &result).map_err(CliError::harness)?;
        served += 1;
        eprintln!(
            "  run {run_id} ({} Hz): {} after {} ticks; wrote {}",
            config.run.rate_hz,
            <&str>::from(result.ending),
            result.ticks,
            path.display()
        );
        if code == 0 {
            code = result.ending.verdict().code();
        }
    }
    eprintln!("  served {served} runs");
    Ok(ExitCode::from(code))
}

/// Opens the desk, answers requests until one is accepted, closes the desk
/// and returns that run's config and id; `None` on a stop signal.
fn take_request(
    args: &PlantNodeArgs,
    settings: &ZenohSettings,
    stop: &Arc<AtomicBool>,
) -> Result<Option<(ScenarioConfig, RunId)>, CliError> {
    let desk = ServeDesk::open(settings, REOPEN_WITHIN)
        .map_err(|e| CliError::harness(anyhow::Error::new(e).context("opening the serve desk")))?;
    while !stop.load(Ordering::Relaxed) {
        let Some(pending) = desk.next(POLL) else {
            continue;
        };
        match planned(&args.config, &args.overrides, &pending.request) {
            Ok(run) => {
                answer(pending.accept())?;
                desk.close();
                return Ok(Some(run));
            }
            Err(why) => {
                eprintln!("  refused a request: {why}");
                answer(pending.refuse(&why))?;
            }
        }
    }
    desk.close();
    Ok(None)
}

fn answer(sent: Result<(), crate::transport::OpenError>) -> Result<(), CliError> {
    sent.map_err(|e| CliError::harness(anyhow::Error::new(e).context("answering a request")))
}

/// The config of a request: the node's config and `--set`s, then the
/// request's four values; the error is the refusal's reason.
fn planned(
    config: &Path,
    overrides: &[String],
    request: &Result<ServeRequest, WireError>,
) -> Result<(ScenarioConfig, RunId), String> {
    let request = request.as_ref().map_err(|e| e.to_string())?;
    check_request(request)?;
    let wait = match request.wait_mode {
        SERVE_WAIT_POLL => "poll",
        SERVE_WAIT_EVENT => "event",
        other => return Err(format!("wait_mode {other} (0 poll or 1 event)")),
    };
    let mut all = overrides.to_vec();
    all.extend([
        "run.clock=realtime".to_string(),
        format!("run.rate_hz={}", request.rate_hz),
        format!("run.duration_s={}", request.duration_s),
        format!("run.wait={wait}"),
    ]);
    let config = ScenarioConfig::load(config, &all).map_err(|e| e.to_string())?;
    Ok((config, RunId(request.run_id)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transport::wire::PROTOCOL_VERSION;

    fn config() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/ex1_mann_n4.toml")
    }

    fn request(rate_hz: f64, wait_mode: u32) -> Result<ServeRequest, WireError> {
        Ok(ServeRequest {
            protocol_version: PROTOCOL_VERSION,
            wait_mode,
            run_id: 0xabc,
            rate_hz,
            duration_s: 3.0,
        })
    }

    #[test]
    fn a_request_sets_the_four_values_over_the_nodes_own_config() {
        let node_sets = ["controller.seed=7".to_string()];
        let (config, run_id) =
            planned(&config(), &node_sets, &request(2000.0, SERVE_WAIT_EVENT)).unwrap();
        assert_eq!(run_id, RunId(0xabc));
        assert_eq!(config.run.rate_hz, 2000.0);
        assert_eq!(config.run.duration_s, 3.0);
        assert_eq!(config.run.wait, crate::config::WaitMode::Event);
        assert_eq!(config.run.clock, crate::config::ClockMode::Realtime);
        assert_eq!(config.controller.options.seed, 7);
    }

    #[test]
    fn a_bad_request_is_refused_naming_the_key_and_the_value() {
        let why = planned(&config(), &[], &request(-5.0, SERVE_WAIT_POLL)).unwrap_err();
        assert!(why.contains("run.rate_hz") && why.contains("-5"), "{why}");
        let why = planned(&config(), &[], &request(1000.0, 9)).unwrap_err();
        assert!(why.contains("wait_mode 9"), "{why}");
        let short = crate::transport::from_bytes::<ServeRequest>(&[0; 5]);
        assert!(planned(&config(), &[], &short).is_err());
    }
}
