//! The controller process's start: pinning, the services, the handshake
//! with the plant (refusing a mismatched one) and the loop it sets up.

use anyhow::Context;

use super::{ControllerLoop, LoopParts};
use crate::config::{ScenarioConfig, TransportKind};
use crate::run::controller::law_signals::SignalRecorder;
use crate::run::error::{LoopError, Peer};
use crate::run::offer::PlantOffer;
use crate::run::recording::stream::TickStream;
use crate::run::results::ProcessInfo;
use crate::run::setup::{Expected, check_hello, enter_child};
use crate::run::timing::RunTiming;
use crate::scenario::Scenario;
use crate::transport::wire::{Hello, HelloAck};
use crate::transport::{ControllerEndpoint, RunId};

/// Pins, opens the services and completes the handshake.
pub(super) fn start(
    config: &ScenarioConfig,
    run_id: RunId,
    process: &mut ProcessInfo,
) -> Result<(ControllerEndpoint, ControllerLoop), LoopError> {
    let timing = enter_child(config, config.run.controller_core, process)?;
    let scenario = Scenario::build_for_controller(config).map_err(LoopError::setup)?;
    let view = scenario.view.clone();
    let m = scenario.plant.model().m();
    let transport = crate::run::controller_transport(config);
    let name: &'static str = transport.name();
    let endpoint = ControllerEndpoint::builder(run_id)
        .wait(timing.wait)
        .transport(transport)
        .open_or_create()
        .with_context(|| format!("opening the controller's {name} services"))
        .map_err(LoopError::Setup)?;
    let hello = wait_for_hello(&endpoint, &timing, run_id, config.plant_is_external())?;
    let expected = Expected {
        run_id,
        n: view.plant_outputs() as u32,
        m: m as u32,
        timing,
        plant_id: config.expected_plant_id(),
    };
    answer_hello(&endpoint, &hello, &expected)?;
    let signals = SignalRecorder::new(config, &scenario.controller).map_err(LoopError::Setup)?;
    let stream = open_stream(config, run_id, &hello)?;
    let run = ControllerLoop::new(LoopParts {
        timing,
        scenario,
        output_index: config.plant.output_index,
        signals,
        view,
        offer: PlantOffer::of(&hello),
        stream,
        transport: config.run.transport,
    });
    Ok((endpoint, run))
}

/// The plant's offer for run `run_id`, waited for up to the run's startup
/// time-out. An external plant that never came is the run's failure; the
/// built-in one is the harness's own process.
fn wait_for_hello(
    endpoint: &ControllerEndpoint,
    timing: &RunTiming,
    run_id: RunId,
    external: bool,
) -> Result<Hello, LoopError> {
    let ms = timing.startup_timeout.ms() as u64;
    let absent = LoopError::NoPlant { run_id, ms };
    match endpoint.wait_hello(timing.startup_timeout.duration())? {
        Some(hello) => Ok(hello),
        None if external => Err(absent),
        None => Err(LoopError::setup(anyhow::anyhow!("{absent}"))),
    }
}

/// Accepts the plant's offer `hello` when it matches `expected`, else
/// refuses it, telling the plant why.
fn answer_hello(
    endpoint: &ControllerEndpoint,
    hello: &Hello,
    expected: &Expected,
) -> Result<(), LoopError> {
    if let Err(mismatch) = check_hello(hello, expected) {
        endpoint.send_hello_ack(&HelloAck::reject(&mismatch.to_string()))?;
        return Err(LoopError::Protocol {
            peer: Peer::Plant,
            field: mismatch.field,
            detail: format!("refused the plant: {mismatch}"),
        });
    }
    endpoint.send_hello_ack(&expected.accept())?;
    Ok(())
}

/// The stream of ticks to the parent's recording when `run.record`; over a
/// network it first relays the plant's offer.
fn open_stream(
    config: &ScenarioConfig,
    run_id: RunId,
    hello: &Hello,
) -> Result<Option<TickStream>, LoopError> {
    let mut stream = config
        .run
        .record
        .then(|| TickStream::open(run_id, config.run.clock))
        .transpose()
        .map_err(LoopError::Setup)?;
    if config.run.transport != TransportKind::Iceoryx2
        && let Some(s) = stream.as_mut()
    {
        s.relay_offer(run_id, hello).map_err(LoopError::Setup)?;
    }
    Ok(stream)
}
