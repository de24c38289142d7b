//! `--plant-cmd` / `plant.cmd`: the external plant started by `mannhil run`
//! itself — in its own process group, pinned to `run.plant_core`, handed the
//! run id in `MANNHIL_RUN_ID` and its transport in `MANNHIL_TRANSPORT` (with
//! `MANNHIL_ZENOH_*` over Zenoh), its output in `plant-cmd.log` of the run directory,
//! killed with its group when the run fails or is stopped.

use std::fs::File;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};

use anyhow::Context;

use super::issues::RunIssue;
use super::orchestrator::{RunRequest, Supervised};
use crate::transport::services::RUN_ID_ENV;
use crate::transport::{RunId, Transport};

/// The log of the external plant's stdout and stderr in the run directory.
pub const PLANT_LOG: &str = "plant-cmd.log";
/// Lines of the log quoted in the report when the plant failed.
const TAIL_LINES: usize = 5;

/// What the parent keeps of a started plant command.
#[derive(Debug)]
pub struct PlantCommand {
    cmd: String,
    log: PathBuf,
}

impl PlantCommand {
    /// Its exit status into the run's errors when it failed, with the end
    /// of its log.
    pub fn finish(&self, status: ExitStatus, errors: &mut Vec<RunIssue>) {
        if status.success() {
            return;
        }
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        let tail = lines[lines.len().saturating_sub(TAIL_LINES)..].join(" | ");
        let how = match (status.code(), status.signal()) {
            (Some(code), _) => format!("exited with status {code}"),
            (None, Some(sig)) => format!("was killed by signal {sig}"),
            (None, None) => format!("ended with {status}"),
        };
        errors.push(RunIssue::PlantCommandFailed {
            cmd: self.cmd.clone(),
            code: status.code(),
            how,
            log: self.log.clone(),
            tail,
        });
    }
}

/// Starts `cmd` through `sh -c` in its own process group (killed with the
/// parent), pinned to `core`, with the run id in `MANNHIL_RUN_ID` and its
/// stdout and stderr in `log`.
pub fn spawn_plant_command(
    cmd: &str,
    core: usize,
    (run_id, transport): (RunId, &Transport),
    log: &Path,
) -> anyhow::Result<Child> {
    let file = File::create(log).with_context(|| format!("creating {}", log.display()))?;
    // A simple command replaces the shell (so its pid is the plant's: the
    // RSS in resources.csv is the plant's own); a compound one runs under it.
    let simple = !cmd.contains(|c: char| ";&|<>()$`\n".contains(c));
    let script = if simple {
        format!("exec {cmd}")
    } else {
        cmd.to_owned()
    };
    let mut command = Command::new("sh");
    command
        .arg("-c")
        .arg(&script)
        .env(RUN_ID_ENV, run_id.to_string())
        .envs(transport.to_env())
        .stdin(Stdio::null())
        .stdout(file.try_clone().context("duplicating the plant log")?)
        .stderr(file);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        command.pre_exec(move || {
            libc::setpgid(0, 0);
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(core, &mut set);
            if libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    command.spawn().with_context(|| {
        format!("starting the plant command `{cmd}` on core {core} (run.plant_core)")
    })
}

impl Supervised {
    /// Starts `cmd` as the run's plant ([`spawn_plant_command`]).
    pub(super) fn plant_command(
        cmd: &str,
        request: &RunRequest<'_>,
        run_id: RunId,
    ) -> anyhow::Result<Supervised> {
        let log = request.out.join(PLANT_LOG);
        let transport = crate::run::local_plant_transport(request.config);
        let core = request.config.run.plant_core;
        let child = spawn_plant_command(cmd, core, (run_id, &transport), &log)?;
        Ok(Supervised {
            name: "plant command",
            child,
            stderr: None,
            status: None,
            command: Some(PlantCommand {
                cmd: cmd.to_owned(),
                log,
            }),
        })
    }
}
