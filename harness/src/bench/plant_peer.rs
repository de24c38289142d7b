//! The bench's runs against a plant on another host: before each, the
//! `mannhil plant-node --serve` at the run's `run.zenoh.connect` endpoints
//! is asked to serve it (docs/protocol.md §8, "Serving runs").

use std::time::Duration;

use crate::config::{ScenarioConfig, WaitMode};
use crate::run::{PlantChoice, controller_transport};
use crate::transport::zenoh::serve::{
    SERVE_WAIT_EVENT, SERVE_WAIT_POLL, ServeError, ServeRequest, request_run,
};
use crate::transport::{RunId, Transport, wire::PROTOCOL_VERSION};

/// For a run on a remote plant, a fresh run id the node has taken; for any
/// other run, `None` (the run makes its own).
pub fn ask_remote_plant(config: &ScenarioConfig) -> Result<Option<RunId>, ServeError> {
    if PlantChoice::of(config) != PlantChoice::Remote {
        return Ok(None);
    }
    let Transport::Zenoh(settings) = controller_transport(config) else {
        return Ok(None);
    };
    let run_id = RunId::generate();
    let run = &config.run;
    let request = ServeRequest {
        protocol_version: PROTOCOL_VERSION,
        wait_mode: match run.wait {
            WaitMode::Poll => SERVE_WAIT_POLL,
            WaitMode::Event => SERVE_WAIT_EVENT,
        },
        run_id: run_id.0,
        rate_hz: run.rate_hz,
        duration_s: run.duration_s,
    };
    let within = Duration::from_secs_f64(run.startup_timeout_s);
    request_run(&settings, &request, within)?;
    Ok(Some(run_id))
}
