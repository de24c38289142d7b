//! `report.json` of a real-time run (docs/files.md), merged by the parent from the
//! children's results, and its one-screen summary.

use serde::Serialize;

use super::issues::{RunIssue, issue_lines};
use super::resources::ResourceSummary;
use crate::config::{ClockMode, WaitMode};
use crate::host::HostFingerprint;
use crate::run::controller::monitor::DeadlineSummary;
use crate::run::latency::{LatencySummary, PerRow, Row};
use crate::run::recording::sink::RecordingSummary;
use crate::run::results::{ControllerResult, Ending, PlantResult, ProcessInfo, Verdict};
use crate::transport::SeqCounts;

mod summary;

/// How the sub-µs parts are timed, stated in every report.
pub const MEASUREMENT_NOTE: &str = "Every part of the step is bracketed by CLOCK_MONOTONIC reads (vDSO clock_gettime) in the controller process; each part's figure therefore includes one clock read (clock_read_ns gives its cost, measured at start-up), so parts below ~100 ns are upper bounds. Cross-process rows (state_one_way, round_trip, transport_legs, wake_jitter) compare CLOCK_MONOTONIC stamps taken in the two processes, which share one clock on one host. The criterion benchmarks (cargo bench -p controller) time the parts without clock reads.";

/// The processes of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Processes {
    /// The plant (absent for an external plant, which reports through the wire only).
    pub plant: Option<ProcessInfo>,
    /// The controller.
    pub controller: Option<ProcessInfo>,
}

/// Sequence-number accounting of both directions.
#[derive(Debug, Clone, Serialize)]
pub struct TransportCounts {
    /// States as the controller received them.
    pub state_seq: Option<SeqCounts>,
    /// Controls as the plant received them (the built-in plant's counts).
    pub control_seq: Option<SeqCounts>,
    /// Controls any plant reported never seeing (`StateMsg.controls_lost`).
    pub controls_lost: Option<u64>,
    /// Controls any plant reported discarding because the state they
    /// answer was already past (`StateMsg.late_discarded`): repeated and
    /// out-of-date ones alike, the control direction's counts that reach
    /// the controller from a plant on another host (`control_seq` splits
    /// them, for the built-in plant on this one).
    pub controls_discarded: Option<u64>,
    /// What carried them.
    pub kind: Option<crate::config::TransportKind>,
    /// The controller's clock against the plant's (NTP-style, from the
    /// step exchanges); with Zenoh across hosts the one-way rows are the
    /// raw differences minus this offset, hence estimates.
    pub clock_offset: Option<crate::run::ClockOffsetSummary>,
}

impl TransportCounts {
    /// One line on the messages of both directions, when there is anything
    /// to say: always over Zenoh, else only if a message was lost, repeated
    /// or out of date.
    pub fn summary_line(&self) -> Option<String> {
        let states = self.state_seq?;
        let controls = self.control_seq.unwrap_or_default();
        let lost_controls = self.controls_lost.unwrap_or(controls.lost);
        let irregular = states.lost + states.duplicates + states.stale;
        let discarded = self.controls_discarded.unwrap_or(0);
        let irregular =
            irregular + lost_controls + discarded + controls.duplicates + controls.stale;
        let zenoh = self.kind == Some(crate::config::TransportKind::Zenoh);
        (zenoh || irregular > 0).then(|| {
            format!(
                "messages ({}): states received {}, lost {}, repeated {}, out of date {}; controls lost {}, discarded by the plant {} (repeated or out of date)",
                self.kind.unwrap_or_default().name(),
                states.received,
                states.lost,
                states.duplicates,
                states.stale,
                lost_controls,
                discarded
            )
        })
    }
}

/// How the plant's part of the run ended, as `report.json` says it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantSideEnding {
    /// An external plant, which reports through the wire only (`"external"`).
    External,
    /// The built-in plant's own ending (`"complete"`, `"peer_lost"`, …).
    #[serde(untagged)]
    Ended(Ending),
}

/// How each process's part of the run ended.
#[derive(Debug, Clone, Serialize)]
pub struct Endings {
    /// The plant; absent when the built-in plant left no result.
    pub plant: Option<PlantSideEnding>,
    /// The controller; absent when it left no result.
    pub controller: Option<Ending>,
}

impl Endings {
    /// The worse of the two sides' verdicts; a side that should have left a
    /// result and did not died during the run (the run failed).
    pub fn verdict(&self) -> Verdict {
        let plant = match self.plant {
            Some(PlantSideEnding::Ended(e)) => e.verdict(),
            Some(PlantSideEnding::External) => Verdict::Success,
            None => Verdict::RunFailed,
        };
        let controller = self.controller.map_or(Verdict::RunFailed, Ending::verdict);
        [plant, controller]
            .into_iter()
            .max_by_key(|v| v.code())
            .expect("two sides")
    }
}

/// The whole `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Both processes ran every tick and ended cleanly.
    pub complete: bool,
    /// How each side ended.
    pub ending: Endings,
    /// Errors the processes reported.
    pub errors: Vec<String>,
    /// The plant's command exited with 2: it refused its input (the run's
    /// exit code is then 2).
    pub plant_refused_input: bool,
    /// The run id (hex) its iceoryx2 services live under.
    pub run_id: String,
    /// `realtime` or `lockstep`.
    pub clock: ClockMode,
    /// `poll` or `event`.
    pub wait: WaitMode,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Steps the controller computed.
    pub steps: u64,
    /// Wall time of the whole run, processes' start-up and handshake included, s.
    pub wall_time_s: f64,
    /// Wall time of the loop itself (first state to last), s.
    pub loop_time_s: f64,
    /// Steps per second of loop time.
    pub steps_per_s: f64,
    /// Deadline misses, overruns, late discards, attribution.
    pub deadline: Option<DeadlineSummary>,
    /// docs/timing.md rows: count, mean, p50, p90, p99, p999, p9999, max (ns);
    /// absent when the controller left no result.
    pub latency_ns: Option<PerRow<LatencySummary>>,
    /// pid, core and grants of each process.
    pub processes: Processes,
    /// Kernel, PREEMPT_RT, CPU model, cores, clock source, schedulers granted.
    pub host: serde_json::Value,
    /// Cost of one clock read (p50, p99), ns.
    pub clock_read_ns: Option<(u64, u64)>,
    /// The controller's probes and their cost.
    #[serde(default)]
    pub probes: Option<crate::run::ProbeCost>,
    /// `compute` part by part (docs/timing.md "Probe effect").
    #[serde(default)]
    pub compute_span: Option<crate::run::SpanBreakdown>,
    /// Sequence-number accounting.
    pub transport: TransportCounts,
    /// The plant's own counters (ticks, misses, late discards, skipped ticks).
    pub plant: Option<serde_json::Value>,
    /// What the plant said about itself in the handshake (id, limits, trim,
    /// extra signals).
    pub plant_offer: Option<crate::run::offer::PlantOffer>,
    /// What the parent recorded of the controller's tick stream; absent with
    /// `run.record = false`.
    pub recording: Option<RecordingSummary>,
    /// Each process's resident set over the run (`resources.csv`).
    pub resources: Option<ResourceSummary>,
    /// How the numbers were measured.
    pub measurement: &'static str,
}

/// Everything the parent collected about a run.
pub struct Collected {
    /// The run id, hex.
    pub run_id: String,
    /// The clock mode.
    pub clock: ClockMode,
    /// The wait mode.
    pub wait: WaitMode,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Wall time from the children's start to their end, s.
    pub wall_time_s: f64,
    /// `plant.json`, if the built-in plant wrote one.
    pub plant: Option<PlantResult>,
    /// Whether an external plant is used.
    pub external_plant: bool,
    /// `controller.json`, if written.
    pub controller: Option<ControllerResult>,
    /// The recording's account, when recorded.
    pub recording: Option<RecordingSummary>,
    /// The processes' memory over the run, when it could be logged.
    pub resources: Option<ResourceSummary>,
    /// What the parent saw go wrong (exit statuses, time-outs, result files).
    pub errors: Vec<RunIssue>,
}

impl Collected {
    /// This host's fingerprint, with the scheduler each process was granted.
    fn host(&self) -> serde_json::Value {
        let host = HostFingerprint::read();
        let mut host = serde_json::to_value(host).expect("plain struct");
        let schedulers = serde_json::json!({
            "plant": self.plant.as_ref().map(|p| p.process.scheduler.clone()),
            "controller": self.controller.as_ref().map(|p| p.process.scheduler.clone()),
        });
        host["scheduler"] = schedulers;
        host
    }

    /// The errors the plant and the controller reported, in that order,
    /// each prefixed with its side. A plant command that exited looks hung
    /// to the controller (its node outlives it): the controller's line says
    /// what happened instead.
    fn side_errors(&self, plant_exited: bool) -> Vec<RunIssue> {
        let side = |side, error: Option<&String>| {
            error.map(|e| RunIssue::Side {
                side,
                error: e.clone(),
            })
        };
        let plant = side("plant", self.plant.as_ref().and_then(|p| p.error.as_ref()));
        let exited = "the plant's process exited; its own error is above".to_string();
        let controller = side(
            "controller",
            self.controller.as_ref().and_then(|p| match p.ending {
                Ending::PeerHung if plant_exited => Some(&exited),
                _ => p.error.as_ref(),
            }),
        );
        plant.into_iter().chain(controller).collect()
    }

    /// Whether both sides ran to the end (an external plant counts as having
    /// done so).
    fn sides_complete(&self) -> bool {
        let plant_ok = self.external_plant
            || self
                .plant
                .as_ref()
                .is_some_and(|p| p.ending == Ending::Complete);
        let controller_ok = self
            .controller
            .as_ref()
            .is_some_and(|p| p.ending == Ending::Complete);
        plant_ok && controller_ok
    }

    /// How each side ended, as `report.json` says it.
    fn endings(&self) -> Endings {
        Endings {
            plant: if self.external_plant {
                Some(PlantSideEnding::External)
            } else {
                self.plant
                    .as_ref()
                    .map(|p| PlantSideEnding::Ended(p.ending))
            },
            controller: self.controller.as_ref().map(|p| p.ending),
        }
    }

    /// The sequence-number accounting of both directions.
    fn transport_counts(&self) -> TransportCounts {
        let controller = self.controller.as_ref();
        TransportCounts {
            state_seq: controller.map(|r| r.state_seq),
            control_seq: self.plant.as_ref().map(|p| p.control_seq),
            controls_lost: controller.and_then(|r| r.controls_lost_at_plant),
            controls_discarded: controller.map(|r| r.deadline.late_discarded),
            kind: controller.and_then(|r| r.transport),
            clock_offset: controller.and_then(|r| r.clock_offset.clone()),
        }
    }

    /// The built-in plant's own counters, as `report.json`'s `plant` object.
    fn plant_counters(&self) -> Option<serde_json::Value> {
        self.plant.as_ref().map(|p| {
            serde_json::json!({
                "ticks": p.ticks, "misses": p.misses, "late_discarded": p.late_discarded,
                "skipped": p.skipped, "max_gap_ns": p.max_gap_ns,
                "fmu_warnings": p.fmu_warnings,
            })
        })
    }
}

/// The controller's rows, with the rows the plant process timed itself.
/// The controller's rows with the plant's own `plant_step` row.
fn merged_latency(
    controller: &Option<ControllerResult>,
    plant: &Option<PlantResult>,
) -> Option<PerRow<LatencySummary>> {
    let mut rows = controller.as_ref()?.latency_ns;
    if let Some(step) = plant.as_ref().and_then(|p| p.plant_step) {
        rows[Row::PlantStep] = step;
    }
    Some(rows)
}

fn loop_time_s(controller: &Option<ControllerResult>) -> f64 {
    controller.as_ref().map_or(0.0, |r| r.loop_ns as f64 / 1e9)
}

impl RunReport {
    /// The run's verdict, the one `run` and `check` exit with: an incomplete
    /// run failed at least.
    pub fn verdict(&self) -> Verdict {
        match self.ending.verdict() {
            _ if self.plant_refused_input => Verdict::BadInput,
            Verdict::Success if !self.complete => Verdict::RunFailed,
            v => v,
        }
    }

    /// Merges what was collected.
    pub fn merge(c: Collected) -> RunReport {
        let host = c.host();
        let sides_complete = c.sides_complete();
        let ending = c.endings();
        let transport = c.transport_counts();
        let plant = c.plant_counters();
        let plant_exited = c
            .errors
            .iter()
            .any(|i| matches!(i, RunIssue::PlantCommandFailed { .. }));
        let side_errors = c.side_errors(plant_exited);
        let mut issues = c.errors;
        issues.extend(side_errors);
        let errors = issue_lines(&issues);
        let steps = c.controller.as_ref().map_or(0, |r| r.steps);
        RunReport {
            complete: sides_complete && errors.is_empty(),
            ending,
            errors,
            plant_refused_input: issues.iter().any(RunIssue::is_bad_input),
            run_id: c.run_id,
            clock: c.clock,
            wait: c.wait,
            rate_hz: c.rate_hz,
            steps,
            wall_time_s: c.wall_time_s,
            loop_time_s: loop_time_s(&c.controller),
            steps_per_s: steps as f64 / loop_time_s(&c.controller).max(1e-9),
            deadline: c.controller.as_ref().map(|r| r.deadline.clone()),
            latency_ns: merged_latency(&c.controller, &c.plant),
            processes: Processes {
                plant: c.plant.as_ref().map(|p| p.process.clone()),
                controller: c.controller.as_ref().map(|p| p.process.clone()),
            },
            host,
            clock_read_ns: c.controller.as_ref().map(|r| r.clock_read_ns),
            probes: c.controller.as_ref().map(|r| r.probes),
            compute_span: c
                .controller
                .as_ref()
                .map(|r| crate::run::SpanBreakdown::of(&r.latency_ns, &r.probes.clock_read)),
            transport,
            plant,
            plant_offer: c.controller.as_ref().and_then(|r| r.plant_offer.clone()),
            recording: c.recording,
            resources: c.resources,
            measurement: MEASUREMENT_NOTE,
        }
    }
}
