//! The four sections of a scenario config, with the docs/files.md keys and defaults.
//! `configs/README.md` documents every key for users.

use std::path::PathBuf;

pub use mannhil_sdk::plant::OnStall;
pub use mannhil_sdk::transport::WaitMode;
use mannhil_sdk::transport::zenoh::ZenohSettings;
use serde::{Deserialize, Serialize};
use strum::{Display, VariantArray};

/// Which plant closes the loop; it prints as the config spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Display, VariantArray)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum PlantModel {
    /// The paper's Boeing-747 longitudinal model (docs/model.md §1).
    B747,
    /// A generic linear plant given by `plant.a`, `plant.b`, `plant.b_r`.
    Linear,
    /// An external simulator speaking the wire protocol (`docs/protocol.md`).
    External,
    /// An FMI 2.0 / 3.0 Co-Simulation FMU, `plant.fmu`, mapped by `[plant.mapping]`.
    Fmu,
}

/// `[plant]`: the model, its uncertainty and the integrator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSection {
    /// `"b747"`, `"linear"`, `"external"` or `"fmu"`.
    pub model: PlantModel,
    /// The paper's uncertainty example 1–4, or 0 for none.
    pub example: u32,
    /// RK4 sub-steps per control period.
    pub substeps: usize,
    /// `A` (n×n, list of rows), only with `model = "linear"`.
    pub a: Option<Vec<Vec<f64>>>,
    /// `B` (n×m, list of rows), only with `model = "linear"`.
    pub b: Option<Vec<Vec<f64>>>,
    /// `B_r` (n), only with `model = "linear"`.
    pub b_r: Option<Vec<f64>>,
    /// Initial state `x_0` (n); zero when absent.
    pub x0: Option<Vec<f64>>,
    /// Index of the state that tracks the command (α for the B747), for the metrics.
    pub output_index: usize,
    /// The FMU file, only with `model = "fmu"`.
    pub fmu: Option<PathBuf>,
    /// Which FMU variables are `x`, `u`, `s`, `f`, only with `model = "fmu"`.
    pub mapping: Option<crate::fmu::FmuMapping>,
    /// What the plant must say it is in its offer (`Hello.plant_id`); an
    /// external plant with another id is refused. Absent: any id.
    pub id: Option<String>,
    /// When an external plant's dynamics change abruptly, s (its own
    /// uncertainty events): the metrics' windows start there.
    pub change_times_s: Option<Vec<f64>>,
    /// The external plant's command line: `mannhil run` and `mannhil check`
    /// start it themselves (as `--plant-cmd` does); implies `model = "external"`.
    pub cmd: Option<String>,
    /// The plant runs as `mannhil plant-node` (on another host, over
    /// `run.transport = "zenoh"`): `mannhil run` starts no plant and waits
    /// for that one.
    pub remote: bool,
}

impl Default for PlantSection {
    fn default() -> PlantSection {
        PlantSection {
            model: PlantModel::B747,
            example: 1,
            substeps: 10,
            a: None,
            b: None,
            b_r: None,
            x0: None,
            output_index: 1,
            fmu: None,
            mapping: None,
            id: None,
            change_times_s: None,
            cmd: None,
            remote: false,
        }
    }
}

/// The shape of the command signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandKind {
    /// A step of `amplitude_deg` at `start_s`.
    Step,
    /// A square wave of `amplitude_deg` and `period_s`.
    Square,
    /// A sine of `amplitude_deg` and `frequency_hz`.
    Sine,
    /// A piecewise-constant schedule read from the CSV `file` (`t_s,amplitude_deg`).
    Csv,
}

/// `[command]`: the reference signal `s(t)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandSection {
    /// `"step"`, `"square"`, `"sine"` or `"csv"`.
    pub kind: CommandKind,
    /// Height of the step / square / sine, degrees (`s` is then in rad, for
    /// an angle output such as the B747's α).
    pub amplitude_deg: f64,
    /// Height in the tracked output's own unit (m, rad, …), replacing
    /// `amplitude_deg` when set.
    pub amplitude: Option<f64>,
    /// When the step is applied, s.
    pub start_s: f64,
    /// Period of the square wave, s.
    pub period_s: f64,
    /// Frequency of the sine, Hz.
    pub frequency_hz: f64,
    /// The CSV schedule for `kind = "csv"`.
    pub file: Option<PathBuf>,
}

impl Default for CommandSection {
    fn default() -> CommandSection {
        CommandSection {
            kind: CommandKind::Step,
            amplitude_deg: 3.0,
            amplitude: None,
            start_s: 0.0,
            period_s: 10.0,
            frequency_hz: 0.1,
            file: None,
        }
    }
}

/// How the plant paces the loop; it prints as the config spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Display, VariantArray)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum ClockMode {
    /// The plant wakes on absolute `CLOCK_MONOTONIC` ticks at `rate_hz`.
    Realtime,
    /// The plant waits for each control: deterministic, as fast as possible.
    Lockstep,
}

/// `[run]`: rate, duration and the real-time settings (ignored by `simulate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunSection {
    /// Loop rate, Hz (`h = 1 / rate_hz`).
    pub rate_hz: f64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// `"realtime"` or `"lockstep"`.
    pub clock: ClockMode,
    /// `"poll"` or `"event"`.
    pub wait: WaitMode,
    /// CPU core of the plant process.
    pub plant_core: usize,
    /// CPU core of the controller process.
    pub controller_core: usize,
    /// Ask for SCHED_FIFO and mlockall (warn and go on where denied).
    pub realtime_priority: bool,
    /// SCHED_FIFO priority when `realtime_priority` is set.
    pub fifo_priority: i32,
    /// Deadline of a control after its tick, in periods.
    pub deadline_periods: f64,
    /// The controller's compute budget (step total), in periods.
    pub budget_periods: f64,
    /// `"skip"` or `"catch_up"` after a stall.
    pub on_stall: OnStall,
    /// Abort the run after this many consecutive misses (0 = never).
    pub abort_after_misses: u64,
    /// Sleep until this long before a tick, then spin, µs. Absent: spin
    /// through the whole period, or 400 µs with `realtime_priority` (a
    /// SCHED_FIFO task that never sleeps is throttled by the kernel).
    pub spin_us: Option<f64>,
    /// Run a warm step of a shadow controller in each wait's slack,
    /// shortly before the state is due (realtime poll waits only).
    pub warm_step: bool,
    /// A pause of at least this long in a busy-poll loop counts as the host
    /// taking the CPU away (a stall), µs.
    pub stall_us: f64,
    /// How long to wait for the other process at start, s.
    pub startup_timeout_s: f64,
    /// Silence after which the peer counts as gone, ms.
    pub peer_timeout_ms: f64,
    /// Record the adaptive law's signals into `signals.csv` (off the critical path).
    pub record_signals: bool,
    /// Stream every tick to the parent, which writes `recording.mcap`,
    /// `trajectory.csv`, `ticks.csv` and `misses.csv` while the run runs.
    pub record: bool,
    /// How long one recording segment (`recording.mcap`, `recording.1.mcap`,
    /// …) covers, s: its chunk index is what the parent holds in memory.
    pub record_segment_s: f64,
    /// `"iceoryx2"` (shared memory, one host) or `"zenoh"` (between hosts).
    pub transport: TransportKind,
    /// `[run.zenoh]`: the controller's Zenoh session (`transport = "zenoh"`).
    pub zenoh: ZenohSettings,
}

/// Which transport carries the run's messages (`run.transport`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransportKind {
    /// iceoryx2 zero-copy shared memory (default).
    #[default]
    Iceoryx2,
    /// Zenoh, with the `[run.zenoh]` settings.
    Zenoh,
}

impl TransportKind {
    /// Its name in the config and the reports (`iceoryx2`, `zenoh`).
    pub fn name(self) -> &'static str {
        match self {
            TransportKind::Iceoryx2 => "iceoryx2",
            TransportKind::Zenoh => "zenoh",
        }
    }
}

impl Default for RunSection {
    fn default() -> RunSection {
        RunSection {
            rate_hz: 1000.0,
            duration_s: 50.0,
            clock: ClockMode::Realtime,
            wait: WaitMode::Poll,
            plant_core: 0,
            controller_core: 1,
            realtime_priority: false,
            fifo_priority: 80,
            deadline_periods: 1.0,
            budget_periods: 1.0,
            on_stall: OnStall::Skip,
            abort_after_misses: 0,
            spin_us: None,
            warm_step: true,
            stall_us: 50.0,
            startup_timeout_s: 10.0,
            peer_timeout_ms: 200.0,
            record_signals: true,
            record_segment_s: 600.0,
            record: true,
            transport: TransportKind::Iceoryx2,
            zenoh: ZenohSettings::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{ClockMode, PlantModel, VariantArray, WaitMode};

    /// Each variant's printed name (reports, labels, `--set` overrides) is
    /// its serde name, so no hand-written list can drift from the config's.
    fn prints_as_serde_names<T: serde::Serialize + std::fmt::Display>(variants: &[T]) {
        for v in variants {
            assert_eq!(serde_json::to_string(v).unwrap(), format!("\"{v}\""));
        }
    }

    #[test]
    fn modes_and_models_print_as_the_config_spells_them() {
        prints_as_serde_names(ClockMode::VARIANTS);
        prints_as_serde_names(WaitMode::VARIANTS);
        prints_as_serde_names(PlantModel::VARIANTS);
        assert_eq!(PlantModel::B747.to_string(), "b747");
    }
}
