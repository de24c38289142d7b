//! The built-in plant process: the clock of a real-time run. It is a user of
//! the plant SDK like any external simulator: [`BuiltinPlant`] says what the
//! configured plant is and steps it, [`mannhil_sdk::plant::PlantRunner`]
//! does the protocol (handshake, ticks, deadlines, END).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use mannhil_sdk::plant::{
    Outputs, PlantEnding, PlantInfo, PlantMonitor, PlantReport, PlantRunner, RunParams, SimError,
    Simulator, Step,
};

use crate::config::ScenarioConfig;
use crate::plant_sim::PlantSim;
use crate::run::error::LoopError;
use crate::run::latency::{LatencySet, LatencySummary, Row};
use crate::run::results::{Ending, PlantResult, ProcessInfo};
use crate::run::setup::enter_child;
use crate::scenario::Scenario;
use crate::transport::wire::EndCode;
use crate::transport::{RunId, Transport};

/// The configured plant (the built-in RK4 model or an FMU) as a simulator.
pub struct BuiltinPlant {
    plant: PlantSim,
    id: String,
    /// The first state it sends: 1 when the controller integrates `e_I`
    /// itself (`controller.integrate_error`) and the model carries it too.
    from: usize,
}

impl BuiltinPlant {
    /// The plant of `config`, in its initial state.
    pub fn new(config: &ScenarioConfig) -> anyhow::Result<BuiltinPlant> {
        let scenario = Scenario::build(config)?;
        Ok(BuiltinPlant {
            from: scenario.view.outputs_from(scenario.plant.state()),
            plant: scenario.plant,
            id: config.plant_id(),
        })
    }

    /// The outputs it sends.
    fn sent(&self) -> &[f64] {
        &self.plant.state()[self.from..]
    }

    fn write(&self, out: &mut Outputs) {
        let (sent, m) = (self.sent(), self.plant.model().m());
        out.t = self.plant.time();
        out.x[..sent.len()].copy_from_slice(sent);
        out.f[..m].fill(self.plant.uncertainty_now());
    }
}

impl Simulator for BuiltinPlant {
    fn info(&self) -> PlantInfo {
        PlantInfo::new(self.sent().len(), self.plant.model().m()).id(self.id.clone())
    }

    fn reset(&mut self, _run: &RunParams, out: &mut Outputs) -> Result<(), SimError> {
        self.write(out);
        Ok(())
    }

    fn advance(&mut self, step: &Step<'_>, out: &mut Outputs) -> Result<(), SimError> {
        self.plant.advance(step.u, step.s)?;
        self.write(out);
        Ok(())
    }
}

/// Records the plant's step time as the `plant_step` row.
struct PlantStepRow(LatencySet);

impl PlantMonitor for PlantStepRow {
    fn plant_step(&mut self, wall_ns: u64) {
        self.0.record(Row::PlantStep, wall_ns);
    }
}

/// Runs the plant side of run `run_id` until the last tick, a signal
/// (`stop`), an abort, or the controller's end. Always returns what
/// `plant.json` holds; a failure is its `ending` and `error`.
pub fn run_plant(
    config: &ScenarioConfig,
    run_id: RunId,
    transport: Transport,
    stop: Arc<AtomicBool>,
) -> PlantResult {
    let core = config.run.plant_core;
    let mut process = ProcessInfo::current(core, &Default::default());
    let mut result = match start(config, run_id, transport, stop, &mut process) {
        Ok(result) => result,
        Err(e) => PlantResult::failed(e),
    };
    process.cpu_at_end = crate::realtime::current_cpu();
    result.process = process;
    result
}

fn start(
    config: &ScenarioConfig,
    run_id: RunId,
    transport: Transport,
    stop: Arc<AtomicBool>,
    process: &mut ProcessInfo,
) -> Result<PlantResult, LoopError> {
    let timing = enter_child(config, config.run.plant_core, process)?;
    let mut plant = BuiltinPlant::new(config).map_err(LoopError::setup)?;
    let runner = PlantRunner::new(run_id)
        .wait(timing.wait)
        .transport(transport)
        .spin_ns(timing.spin.0)
        .on_stall(timing.on_stall)
        .abort_after_misses(timing.abort_after_misses)
        .startup_timeout(timing.startup_timeout.duration())
        .stop_flag(stop);
    let mut times = PlantStepRow(LatencySet::new());
    let report = runner.run(&mut plant, &mut times);
    Ok(result_of(report, &times.0, plant.plant.warnings()))
}

/// The ending `plant.json` records for the SDK's ending.
pub fn ending_of(ending: PlantEnding) -> Ending {
    match ending {
        PlantEnding::Complete => Ending::Complete,
        PlantEnding::Interrupted | PlantEnding::ControllerEnded(EndCode::Interrupted) => {
            Ending::Interrupted
        }
        PlantEnding::Aborted => Ending::Aborted,
        PlantEnding::Overloaded => Ending::Overloaded,
        PlantEnding::ControllerEnded(EndCode::Diverged) => Ending::Diverged,
        PlantEnding::ControllerEnded(EndCode::ProtocolViolation)
        | PlantEnding::ProtocolViolation => Ending::ProtocolViolation,
        PlantEnding::ControllerEnded(_) | PlantEnding::PeerGone => Ending::PeerLost,
        PlantEnding::SimulatorFailed => Ending::PlantFailed,
        PlantEnding::TransportFailed => Ending::TransportFailed,
        PlantEnding::Refused | PlantEnding::SetupFailed => Ending::SetupFailed,
    }
}

fn result_of(report: PlantReport, latency: &LatencySet, fmu_warnings: u64) -> PlantResult {
    PlantResult {
        process: ProcessInfo::current(0, &Default::default()),
        ending: ending_of(report.ending),
        ticks: report.ticks,
        misses: report.misses,
        late_discarded: report.late_discarded,
        skipped: report.skipped,
        max_gap_ns: report.max_gap_ns,
        control_seq: report.control_seq,
        error: report.error,
        plant_step: Some(LatencySummary::of(latency.get(Row::PlantStep))),
        fmu_warnings,
        holds: report.holds,
    }
}
