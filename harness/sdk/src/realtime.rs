//! CPU pinning, `SCHED_FIFO` and `mlockall` for the real-time processes, and
//! readers of where a thread actually runs.

use std::io;

/// Failure to pin the calling thread to a core.
#[derive(Debug, thiserror::Error)]
pub enum PinError {
    /// The host has no such online CPU.
    #[error("core {core} does not exist (available cores: {available:?})")]
    NoSuchCore {
        /// The requested core.
        core: usize,
        /// The cores that exist.
        available: Vec<usize>,
    },
    /// The OS refused the affinity change (e.g. the CPU is not in this cpuset).
    #[error("setting the affinity of this thread to core {core} failed")]
    Refused {
        /// The requested core.
        core: usize,
    },
}

/// Pins the calling thread to `core`.
///
/// The core is checked against all CPUs of the host, not against the calling
/// thread's current affinity (which `core_affinity::get_core_ids` reports), so
/// a thread spawned by an already pinned thread can still move elsewhere.
pub fn pin_to_core(core: usize) -> Result<(), PinError> {
    // SAFETY: sysconf only reads a system constant.
    let cpus = usize::try_from(unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) }).unwrap_or(0);
    if core >= cpus {
        return Err(PinError::NoSuchCore {
            core,
            available: (0..cpus).collect(),
        });
    }
    if core_affinity::set_for_current(core_affinity::CoreId { id: core }) {
        Ok(())
    } else {
        Err(PinError::Refused { core })
    }
}

/// The online CPU cores of this machine, from `/sys/devices/system/cpu/online`
/// (e.g. `0-3,6`); `0..sysconf(_SC_NPROCESSORS_ONLN)` where that is unreadable.
/// Unlike the calling thread's affinity, this does not shrink when the caller
/// pins itself.
pub fn online_cores() -> Vec<usize> {
    std::fs::read_to_string("/sys/devices/system/cpu/online")
        .ok()
        .and_then(|text| parse_cpu_list(text.trim()))
        .unwrap_or_else(|| {
            // SAFETY: sysconf only reads a system constant.
            let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
            (0..usize::try_from(n).unwrap_or(1).max(1)).collect()
        })
}

/// Parses a kernel CPU list such as `0-3,6`.
fn parse_cpu_list(text: &str) -> Option<Vec<usize>> {
    let mut cores = Vec::new();
    for part in text.split(',').filter(|p| !p.is_empty()) {
        match part.split_once('-') {
            Some((a, b)) => cores.extend(a.parse::<usize>().ok()?..=b.parse::<usize>().ok()?),
            None => cores.push(part.parse().ok()?),
        }
    }
    (!cores.is_empty()).then_some(cores)
}

/// What [`request_realtime`] obtained.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct Granted {
    /// The calling thread runs under `SCHED_FIFO`.
    pub sched_fifo: bool,
    /// All current and future pages of the process are locked in memory.
    pub mlockall: bool,
    /// Why a request was denied, one line each.
    pub warnings: Vec<String>,
}

/// Requests `SCHED_FIFO` at `priority` for the calling thread and
/// `mlockall(MCL_CURRENT | MCL_FUTURE)` for the process; a denial becomes a
/// warning and the run goes on without it.
pub fn request_realtime(priority: i32) -> Granted {
    let mut granted = Granted::default();
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pid 0 is the calling thread; `param` is a valid sched_param.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
        granted.sched_fifo = true;
    } else {
        granted.warnings.push(format!(
            "SCHED_FIFO priority {priority} denied: {}",
            io::Error::last_os_error()
        ));
    }
    // SAFETY: mlockall takes only flags.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        granted.mlockall = true;
    } else {
        granted
            .warnings
            .push(format!("mlockall denied: {}", io::Error::last_os_error()));
    }
    granted
}

/// The scheduling policy of the calling thread: `"SCHED_FIFO"`, `"SCHED_RR"`,
/// `"SCHED_OTHER"` or another `"policy <n>"`.
pub fn current_policy() -> String {
    // SAFETY: pid 0 is the calling thread.
    match unsafe { libc::sched_getscheduler(0) } {
        libc::SCHED_FIFO => "SCHED_FIFO".to_owned(),
        libc::SCHED_RR => "SCHED_RR".to_owned(),
        libc::SCHED_OTHER => "SCHED_OTHER".to_owned(),
        p => format!("policy {p}"),
    }
}

/// The CPU the calling thread runs on right now, if the OS tells.
pub fn current_cpu() -> Option<usize> {
    // SAFETY: sched_getcpu has no arguments.
    let cpu = unsafe { libc::sched_getcpu() };
    usize::try_from(cpu).ok()
}

/// Field 39 of `/proc/<pid>/stat`: the CPU the process last ran on.
pub fn last_cpu_of(pid: u32) -> io::Result<usize> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))?;
    // The command name (field 2) may contain spaces; fields after it start past its ')'.
    let rest = stat
        .rsplit_once(')')
        .map(|(_, r)| r)
        .ok_or_else(|| io::Error::other("malformed stat"))?;
    rest.split_whitespace()
        .nth(39 - 3)
        .and_then(|f| f.parse().ok())
        .ok_or_else(|| io::Error::other("stat has no field 39"))
}

/// The `Cpus_allowed_list` line of `/proc/<pid>/status`, e.g. `"1"` or `"0-1"`.
pub fn cpus_allowed_of(pid: u32) -> io::Result<String> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status"))?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))
        .map(|v| v.trim().to_owned())
        .ok_or_else(|| io::Error::other("status has no Cpus_allowed_list"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinning_is_visible_in_proc() {
        std::thread::spawn(|| {
            pin_to_core(0).unwrap();
            assert_eq!(current_cpu(), Some(0));
            // SAFETY: gettid has no arguments.
            let tid = unsafe { libc::gettid() } as u32;
            assert_eq!(cpus_allowed_of(tid).unwrap(), "0");
            assert_eq!(last_cpu_of(tid).unwrap(), 0);
        })
        .join()
        .unwrap();
    }

    #[test]
    fn cpu_lists_parse() {
        assert_eq!(parse_cpu_list("0-3,6"), Some(vec![0, 1, 2, 3, 6]));
        assert_eq!(parse_cpu_list("0"), Some(vec![0]));
        assert_eq!(parse_cpu_list("x"), None);
        assert!(!online_cores().is_empty());
    }

    #[test]
    fn missing_core_is_named() {
        let err = pin_to_core(4096).unwrap_err();
        assert!(err.to_string().contains("core 4096"), "{err}");
    }
}
