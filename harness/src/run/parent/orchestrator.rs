//! The parent of a real-time run: spawns the plant and controller processes
//! (the same binary, hidden subcommands), forwards Ctrl-C, bounds their time,
//! records the controller's tick stream while they run ([`Recording`]), and
//! merges what they leave into `report.json`.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context;

use super::issues::RunIssue;
use super::report::{Collected, RunReport};
use super::resources::ResourceLog;
use crate::config::{ClockMode, ScenarioConfig, WaitMode};
use crate::run::recording::sink::Recording;
use crate::run::results::{ControllerResult, PlantResult};
use crate::transport::{RunId, ServiceNames};

/// Which plant closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantChoice {
    /// The built-in plant process.
    Builtin,
    /// An external simulator attaches through the wire protocol.
    External,
    /// The built-in plant runs as `mannhil plant-node` elsewhere (`plant.remote`).
    Remote,
}

impl PlantChoice {
    /// The plant `config` asks for (`plant.remote`, `plant.model = "external"`, or a `plant.cmd`).
    pub fn of(config: &ScenarioConfig) -> PlantChoice {
        if config.plant.remote {
            return PlantChoice::Remote;
        }
        if config.plant_is_external() {
            PlantChoice::External
        } else {
            PlantChoice::Builtin
        }
    }
}

/// What `mannhil run` was asked to do.
pub struct RunRequest<'a> {
    /// The validated config.
    pub config: &'a ScenarioConfig,
    /// The run directory.
    pub out: &'a Path,
    /// Built-in or external plant.
    pub plant: PlantChoice,
    /// Set by a stop signal (SIGINT, SIGTERM, SIGHUP).
    pub stop: Arc<AtomicBool>,
    /// The run id (`--run-id`, the one a `mannhil plant-node` was given);
    /// `None`: a fresh one.
    pub run_id: Option<RunId>,
}

pub(super) struct Supervised {
    pub(super) name: &'static str,
    pub(super) child: Child,
    pub(super) stderr: Option<JoinHandle<()>>,
    pub(super) status: Option<ExitStatus>,
    /// The external plant's process group and log, killed and reported at the end.
    pub(super) command: Option<super::plant_command::PlantCommand>,
}

impl Supervised {
    fn spawn(
        name: &'static str,
        request: &RunRequest<'_>,
        run_id: RunId,
        progress: bool,
    ) -> anyhow::Result<Supervised> {
        let exe = std::env::current_exe().context("locating the mannhil binary")?;
        let mut cmd = Command::new(exe);
        cmd.arg(name)
            .arg("--parent-pid")
            .arg(std::process::id().to_string())
            .arg("--run-id")
            .arg(run_id.to_string())
            .arg("--out")
            .arg(request.out);
        if progress {
            cmd.arg("--progress");
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("starting the {name} process"))?;
        // The child reads its config only from here (docs/files.md).
        if let Some(mut stdin) = child.stdin.take() {
            let text = request.config.to_toml_string();
            stdin
                .write_all(text.as_bytes())
                .with_context(|| format!("handing the config to the {name} process"))?;
        }
        // The child's stderr goes to ours line for line (its progress line,
        // its warnings); its account of the run is its result file.
        let stderr = child.stderr.take().map(|mut pipe| {
            std::thread::spawn(move || {
                let mut buf = [0u8; 1024];
                while let Ok(k) = pipe.read(&mut buf) {
                    if k == 0 {
                        break;
                    }
                    let _ = std::io::stderr().write_all(&buf[..k]);
                }
            })
        });
        Ok(Supervised {
            name,
            child,
            stderr,
            status: None,
            command: None,
        })
    }

    fn poll(&mut self) -> bool {
        if self.status.is_none() {
            self.status = self.child.try_wait().ok().flatten();
        }
        self.status.is_some()
    }

    fn signal(&self, sig: i32) {
        // An external plant's whole process group (its shell and what it
        // started), else the child itself.
        let pid = self.child.id() as i32;
        let target = if self.command.is_some() { -pid } else { pid };
        // SAFETY: kill with a pid (group) we spawned and have not reaped.
        unsafe { libc::kill(target, sig) };
    }

    fn finish(mut self, errors: &mut Vec<RunIssue>) {
        let status = match self.status {
            Some(s) => s,
            None => {
                self.signal(libc::SIGKILL);
                self.child.wait().expect("wait after kill")
            }
        };
        if let Some(command) = &self.command {
            command.finish(status, errors);
            return;
        }
        if let Some(h) = self.stderr.take() {
            let _ = h.join();
        }
        // The child's own account is its result file; a status that is not
        // an exit code (a signal) is worth a line of its own.
        if status.code().is_none() {
            errors.push(RunIssue::EndedBySignal {
                process: self.name,
                status: status.to_string(),
            });
        }
    }
}

/// The longest the parent sleeps between two looks at its children.
const SUPERVISE_WAKE: Duration = Duration::from_millis(250);

/// The wall time a run may take before both children are killed.
fn time_limit(config: &ScenarioConfig) -> Duration {
    let loop_time = match config.run.clock {
        ClockMode::Realtime => 3.0 * config.run.duration_s,
        ClockMode::Lockstep => config.steps() as f64 / 20_000.0,
    };
    Duration::from_secs_f64(2.0 * config.run.startup_timeout_s + loop_time + 30.0)
}

/// Runs the two processes to the end and merges their results.
pub fn orchestrate(request: &RunRequest<'_>) -> anyhow::Result<RunReport> {
    // The parent's own node (the recording) would otherwise note on stdout
    // that iceoryx2 found no config file.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let run_id = request.run_id.unwrap_or_else(RunId::generate);
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let recording = request
        .config
        .run
        .record
        .then(|| Recording::start(request.config, run_id, request.out))
        .transpose()?;
    let started = Instant::now();
    let mut children = spawn_children(request, run_id, progress)?;
    let mut errors = Vec::new();
    let mut resources = ResourceLog::create(request.out, children.len() > 1)
        .map_err(|e| errors.push(RunIssue::ResourceLog(e.to_string())))
        .ok();
    supervise(request, &mut children, started, &mut resources, &mut errors);
    let wall_time_s = started.elapsed().as_secs_f64();
    for child in children {
        child.finish(&mut errors);
    }
    let (plant, controller) = read_results(request, &mut errors);
    let sent = controller.as_ref().and_then(|c| c.records_sent);
    let recording = recording.map(|r| r.finish(sent));
    if request.stop.load(Ordering::Relaxed) {
        errors.push(RunIssue::Interrupted);
    }
    Ok(RunReport::merge(Collected {
        run_id: run_id.to_string(),
        clock: request.config.run.clock,
        wait: request.config.run.wait,
        rate_hz: request.config.run.rate_hz,
        wall_time_s,
        plant,
        external_plant: request.plant != PlantChoice::Builtin,
        controller,
        recording,
        resources: resources.map(ResourceLog::finish),
        errors,
    }))
}

/// Spawns the controller process and, unless the plant attaches by hand
/// (then telling the user how), the plant's.
fn spawn_children(
    request: &RunRequest<'_>,
    run_id: RunId,
    progress: bool,
) -> anyhow::Result<Vec<Supervised>> {
    let mut children = vec![Supervised::spawn("controller", request, run_id, progress)?];
    match (request.plant, &request.config.plant.cmd) {
        (PlantChoice::Builtin, _) => {
            children.push(Supervised::spawn("plant", request, run_id, false)?)
        }
        (PlantChoice::External, Some(cmd)) => {
            children.push(Supervised::plant_command(cmd, request, run_id)?)
        }
        (PlantChoice::External, None) => print_attach_instructions(request, run_id),
        (PlantChoice::Remote, _) => print_node_instructions(request, run_id),
    }
    Ok(children)
}

/// Waits for the children to end, sampling their resources and forwarding
/// a stop signal once; gives up (saying why in `errors`) when one outlives
/// its peer by the grace period or the run exceeds its time limit.
fn supervise(
    request: &RunRequest<'_>,
    children: &mut [Supervised],
    started: Instant,
    resources: &mut Option<ResourceLog>,
    errors: &mut Vec<RunIssue>,
) {
    let limit = time_limit(request.config);
    let grace =
        Duration::from_millis(request.config.run.peer_timeout_ms as u64) + Duration::from_secs(3);
    let pids: Vec<u32> = children.iter().map(|c| c.child.id()).collect();
    let watch = super::child_wait::ExitWatch::of(&pids);
    let mut forwarded = false;
    let mut first_exit: Option<Instant> = None;
    loop {
        sample_resources(resources, &pids, errors);
        let done: Vec<bool> = children.iter_mut().map(Supervised::poll).collect();
        if done.iter().all(|d| *d) {
            break;
        }
        if request.stop.load(Ordering::Relaxed) && !forwarded {
            children.iter().for_each(|c| c.signal(libc::SIGINT));
            forwarded = true;
        }
        if done.iter().any(|d| *d) {
            let since = *first_exit.get_or_insert_with(Instant::now);
            if since.elapsed() > grace {
                errors.push(RunIssue::OutlivedPeer(grace));
                break;
            }
        }
        if started.elapsed() > limit {
            errors.push(RunIssue::TimeLimit(limit));
            break;
        }
        // Asleep until a child exits, a signal comes or a duty is due (a
        // resource sample, the grace period, the time limit).
        let running: Vec<bool> = done.iter().map(|d| !d).collect();
        let due = match first_exit {
            Some(since) => grace.saturating_sub(since.elapsed()),
            None => SUPERVISE_WAKE,
        };
        let left = limit.saturating_sub(started.elapsed());
        watch.wait(&running, due.min(left).min(SUPERVISE_WAKE));
    }
}

/// Samples the resources of the children `pids` into `resources` when due;
/// a failure goes to `errors` and ends the log.
fn sample_resources(resources: &mut Option<ResourceLog>, pids: &[u32], errors: &mut Vec<RunIssue>) {
    if let Some(log) = resources.as_mut()
        && let Err(e) = log.sample_if_due(pids[0], pids.get(1).copied())
    {
        errors.push(RunIssue::ResourceLog(e.to_string()));
        *resources = None;
    }
}

/// The plant's (only the built-in plant's) and the controller's result
/// files, each one missing or unreadable noted in `errors`.
fn read_results(
    request: &RunRequest<'_>,
    errors: &mut Vec<RunIssue>,
) -> (Option<PlantResult>, Option<ControllerResult>) {
    let plant: Option<PlantResult> = read_result(
        &request.out.join("plant.json"),
        errors,
        request.plant == PlantChoice::Builtin,
    );
    let controller: Option<ControllerResult> =
        read_result(&request.out.join("controller.json"), errors, true);
    (plant, controller)
}

fn read_result<T: serde::de::DeserializeOwned>(
    path: &PathBuf,
    errors: &mut Vec<RunIssue>,
    expected: bool,
) -> Option<T> {
    if !expected {
        return None;
    }
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            errors.push(RunIssue::ResultMissing {
                path: path.clone(),
                why: e.to_string(),
            });
            return None;
        }
    };
    match serde_json::from_str(&text) {
        Ok(v) => Some(v),
        Err(e) => {
            errors.push(RunIssue::ResultUnreadable {
                path: path.clone(),
                why: e.to_string(),
            });
            None
        }
    }
}

/// Tells the user how to attach a plant started by hand to this run: the
/// run id (all a plant on the SDK needs; the rest comes in the handshake),
/// the services, and the bundled Python plant's command line.
fn print_node_instructions(request: &RunRequest<'_>, run_id: RunId) {
    let config = request.config;
    let transport = crate::run::controller_transport(config);
    eprintln!(
        "waiting up to {} s for `mannhil plant-node` on run {run_id} over {}",
        config.run.startup_timeout_s,
        transport.name()
    );
    if let crate::transport::Transport::Zenoh(z) = &transport {
        eprintln!(
            "  controller: listen {:?}, connect {:?}",
            z.listen, z.connect
        );
        let meet = if z.listen.is_empty() {
            format!("--listen {}", z.connect.join(" --listen "))
        } else {
            format!("--connect {}", z.listen.join(" --connect "))
        };
        eprintln!(
            "  on the plant's host: mannhil plant-node <this config> --run-id {run_id} {meet}"
        );
    } else {
        eprintln!("  on this host: mannhil plant-node <this config> --run-id {run_id}");
    }
}

fn print_attach_instructions(request: &RunRequest<'_>, run_id: RunId) {
    let config = request.config;
    let names = ServiceNames::new(run_id);
    eprintln!(
        "waiting up to {} s for an external plant on run {run_id} (protocol: docs/protocol.md)",
        config.run.startup_timeout_s
    );
    eprintln!(
        "  services: {}, {}, {}, {}",
        names.state, names.control, names.hello, names.hello_ack
    );
    eprintln!("  attach:   MANNHIL_RUN_ID={run_id} <your plant>   (or its --run-id {run_id})");
    eprintln!(
        "  bundled:  python -m mannhil_plant --run-id {run_id} --example {} --substeps {}",
        config.plant.example, config.plant.substeps,
    );
    eprintln!("            (once: pip install ./plant/python)");
    if config.run.wait == WaitMode::Event {
        eprintln!(
            "  note:     run.wait = \"event\" needs a plant that notifies {}; the SDK plants poll (use --set run.wait=poll)",
            names.state_event
        );
    }
}
