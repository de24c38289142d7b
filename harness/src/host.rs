//! A fingerprint of the host a real-time run was measured on.

use std::ffi::CStr;

/// The facts about the host that a latency figure depends on.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct HostFingerprint {
    /// Host name (`uname -n`).
    pub hostname: String,
    /// Kernel release (`uname -r`).
    pub kernel: String,
    /// Kernel build string (`uname -v`).
    pub kernel_version: String,
    /// Machine architecture (`uname -m`).
    pub arch: String,
    /// Whether the kernel is PREEMPT_RT.
    pub preempt_rt: bool,
    /// The first `model name` of `/proc/cpuinfo`.
    pub cpu_model: String,
    /// Online CPUs of the machine (not of the calling thread's affinity,
    /// which a bench that pinned itself would shrink to 1).
    pub cores: usize,
    /// The current clock source, e.g. `tsc` or `kvm-clock`.
    pub clock_source: String,
}

impl HostFingerprint {
    /// Reads the fingerprint of this host; unreadable facts are `"unknown"`.
    pub fn read() -> Self {
        let uts = uname();
        let preempt_rt = read_trimmed("/sys/kernel/realtime").as_deref() == Some("1")
            || uts.version.contains("PREEMPT_RT");
        Self {
            hostname: uts.nodename,
            kernel: uts.release,
            kernel_version: uts.version,
            arch: uts.machine,
            preempt_rt,
            cpu_model: cpu_model().unwrap_or_else(unknown),
            cores: crate::realtime::online_cores().len(),
            clock_source: read_trimmed(
                "/sys/devices/system/clocksource/clocksource0/current_clocksource",
            )
            .unwrap_or_else(unknown),
        }
    }
}

struct Uname {
    nodename: String,
    release: String,
    version: String,
    machine: String,
}

fn uname() -> Uname {
    // SAFETY: utsname is plain old data; all-zero is a valid value.
    let mut uts: libc::utsname = unsafe { core::mem::zeroed() };
    // SAFETY: `uts` is a valid, writable utsname.
    let ok = unsafe { libc::uname(&mut uts) } == 0;
    let field = |f: &[libc::c_char]| {
        if ok {
            // SAFETY: on success uname NUL-terminates every field within its array.
            unsafe { CStr::from_ptr(f.as_ptr()) }
                .to_string_lossy()
                .into_owned()
        } else {
            unknown()
        }
    };
    Uname {
        nodename: field(&uts.nodename),
        release: field(&uts.release),
        version: field(&uts.version),
        machine: field(&uts.machine),
    }
}

fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .filter_map(|l| l.split_once(':'))
        .find(|(k, _)| k.trim() == "model name")
        .map(|(_, v)| v.trim().to_owned())
}

fn read_trimmed(path: &str) -> Option<String> {
    std::fs::read_to_string(path)
        .ok()
        .map(|s| s.trim().to_owned())
}

fn unknown() -> String {
    "unknown".to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_of_this_host() {
        let host = HostFingerprint::read();
        assert!(host.cores >= 1);
        assert!(!host.kernel.is_empty() && host.kernel != "unknown");
        let json = serde_json::to_value(&host).unwrap();
        assert!(json["preempt_rt"].is_boolean());
        assert!(json["clock_source"].is_string());
    }

    #[test]
    fn a_pinned_caller_still_reports_every_core() {
        let all = crate::realtime::online_cores().len();
        let pinned = std::thread::spawn(|| {
            crate::realtime::pin_to_core(0).unwrap();
            let allowed = std::thread::available_parallelism().map_or(0, usize::from);
            (allowed, HostFingerprint::read().cores)
        })
        .join()
        .unwrap();
        assert_eq!(pinned.0, 1, "the thread is pinned to one core");
        assert_eq!(pinned.1, all, "the fingerprint counts the machine's cores");
    }
}
