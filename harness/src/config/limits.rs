//! Limits that do not come from the model but from what the machine and the
//! harness's integer clocks can hold: the longest time a key may name, the
//! memory the controller needs against the memory this machine has, and the
//! cores a real-time run may pin to. All are checked before any process
//! starts. A run's length costs no memory: its ticks are streamed to disk.

use super::{ConfigError, ScenarioConfig};
use crate::transport::wire::{MAX_INPUT, MAX_STATE};

/// The longest time any key may name, s: one sixteenth of the `u64`
/// nanosecond range the loops keep time in (about 36 years), so that the
/// clock's current value plus the run's time limit (`2 · startup_timeout_s +
/// 3 · duration_s + 30 s`, at most five such spans) never overflows.
pub const MAX_TIME_S: f64 = u64::MAX as f64 / 1e9 / 16.0;

/// What this machine offers a scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HostLimits {
    /// Memory available to a new process, bytes (`MemAvailable` of `/proc/meminfo`).
    pub mem_available_bytes: u64,
    /// The online CPU cores (`/sys/devices/system/cpu/online`).
    pub cores: Vec<usize>,
}

impl HostLimits {
    /// Reads the limits of this machine.
    pub fn read() -> HostLimits {
        HostLimits {
            mem_available_bytes: mem_available().unwrap_or(u64::MAX),
            cores: crate::realtime::online_cores(),
        }
    }
}

fn mem_available() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// A float as a message shows it: plain where short (`0.5`, `NaN`, `-5`),
/// in exponent form where plain would be a wall of digits (`1e300`).
pub fn show_f64(value: f64) -> String {
    let magnitude = value.abs();
    if value.is_finite() && magnitude != 0.0 && !(1e-6..1e15).contains(&magnitude) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

/// `bytes` as a short human figure, e.g. `3.1 GB`.
pub fn human_bytes(bytes: u128) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} B")
    } else {
        format!("{value:.1} {}", units[unit])
    }
}

/// Checks that a time, given by `key` as `value` and meaning `seconds`
/// seconds, is within [`MAX_TIME_S`]; `per_second` converts the limit back
/// into the key's unit for the message.
pub(super) fn within_time_range(
    key: &str,
    value: f64,
    seconds: f64,
    per_second: f64,
    unit: &str,
) -> Result<(), ConfigError> {
    if seconds <= MAX_TIME_S {
        return Ok(());
    }
    Err(ConfigError::Limit {
        key: key.to_string(),
        value: show_f64(value),
        need: format!("{seconds:.3e} s"),
        limit: format!(
            "the longest time the harness's nanosecond clocks can hold, {:.3e} {unit} (about {:.0} years)",
            MAX_TIME_S * per_second,
            MAX_TIME_S / (365.25 * 86400.0)
        ),
    })
}

impl ScenarioConfig {
    /// The bytes of `f64` state the controller holds for `n` states and `m`
    /// inputs: `V̂` (n×N), `Ŵ` (N×m), `μ` (N×n_s), the N-sized work vectors
    /// and `z` (n_s), twice (the weights are built, then moved into a
    /// controller that keeps a working copy of its vectors).
    pub fn controller_bytes(&self, n: usize, m: usize) -> u128 {
        let (nh, ns) = (
            self.controller.params.n_hidden as u128,
            self.controller.params.n_s as u128,
        );
        let (n, m) = (n as u128, m as u128);
        let matrices = nh.saturating_mul(n + m + 1) + nh.saturating_mul(ns);
        let vectors = nh.saturating_mul(10) + ns + 8 * (n + m);
        matrices.saturating_add(vectors).saturating_mul(16)
    }

    /// Checks the controller's memory against `host`.
    pub fn check_memory(&self, n: usize, m: usize, host: &HostLimits) -> Result<(), ConfigError> {
        let available = format!(
            "the {} available on this machine (MemAvailable in /proc/meminfo)",
            human_bytes(u128::from(host.mem_available_bytes))
        );
        let controller = self.controller_bytes(n, m);
        if controller > u128::from(host.mem_available_bytes) {
            let c = &self.controller.params;
            let (key, value) = if c.n_s > c.n_hidden {
                ("controller.n_s", c.n_s)
            } else {
                ("controller.N", c.n_hidden)
            };
            return Err(ConfigError::Limit {
                key: key.into(),
                value: value.to_string(),
                need: format!(
                    "about {} for the controller (N = {}, n_s = {}, n = {n}, m = {m})",
                    human_bytes(controller),
                    c.n_hidden,
                    c.n_s
                ),
                limit: available,
            });
        }
        Ok(())
    }

    /// Checks what a real-time run needs beyond the config itself: the
    /// dimensions fit the wire messages, and each process gets its own
    /// online core (`external`: no plant process, so `run.plant_core` is unused).
    pub fn check_realtime(
        &self,
        n: usize,
        m: usize,
        external: bool,
        host: &HostLimits,
    ) -> Result<(), ConfigError> {
        for (key, value, max) in [
            ("plant.a (the state dimension n)", n, MAX_STATE),
            ("plant.b (the input dimension m)", m, MAX_INPUT),
        ] {
            if value > max {
                return Err(ConfigError::Range {
                    key: key.into(),
                    requirement: format!(
                        "must be at most {max} for a real-time run (the wire messages' capacity, docs/protocol.md)"
                    ),
                    value: value.to_string(),
                });
            }
        }
        let r = &self.run;
        let mut keys = vec![("run.controller_core", r.controller_core)];
        if !external {
            keys.push(("run.plant_core", r.plant_core));
        }
        for (key, core) in &keys {
            if !host.cores.contains(core) {
                return Err(ConfigError::Range {
                    key: key.to_string(),
                    requirement: format!(
                        "must be one of this machine's online cores {:?}",
                        host.cores
                    ),
                    value: core.to_string(),
                });
            }
        }
        if !external && r.plant_core == r.controller_core {
            return Err(ConfigError::Range {
                key: "run.plant_core".into(),
                requirement: "must differ from run.controller_core (each process busy-waits on its own core; sharing one makes them take turns and miss their deadlines)".into(),
                value: format!("{} = run.controller_core", r.plant_core),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn host(mem: u64, cores: &[usize]) -> HostLimits {
        HostLimits {
            mem_available_bytes: mem,
            cores: cores.to_vec(),
        }
    }

    #[test]
    fn the_controller_memory_grows_with_n_and_n_s() {
        let mut c = ScenarioConfig::default();
        let small = c.controller_bytes(4, 1);
        c.controller.params.n_s = 1_000_000;
        c.controller.params.n_hidden = 1_000_000;
        let big = c.controller_bytes(4, 1);
        assert!(big > small * 1_000_000, "{small} {big}");
        let err = c.check_memory(4, 1, &host(small as u64 * 4, &[0, 1]));
        let text = err.unwrap_err().to_string();
        assert!(text.contains("controller.N = 1000000"), "{text}");
        assert!(text.contains("available on this machine"), "{text}");
        c.controller.params.n_hidden = 4;
        let text = c
            .check_memory(4, 1, &host(small as u64 * 4, &[0, 1]))
            .unwrap_err()
            .to_string();
        assert!(text.contains("controller.n_s = 1000000"), "{text}");
    }

    #[test]
    fn a_long_run_needs_no_more_memory() {
        let mut c = ScenarioConfig::default();
        let need = c.controller_bytes(4, 1);
        c.run.duration_s = 1e6;
        assert_eq!(c.controller_bytes(4, 1), need);
        assert!(c.check_memory(4, 1, &host(need as u64, &[0, 1])).is_ok());
    }

    #[test]
    fn cores_must_exist_and_differ() {
        let mut c = ScenarioConfig::default();
        let h = host(u64::MAX, &[0, 1]);
        assert!(c.check_realtime(4, 1, false, &h).is_ok());
        c.run.plant_core = 64;
        let text = c.check_realtime(4, 1, false, &h).unwrap_err().to_string();
        assert!(text.contains("run.plant_core must be one of"), "{text}");
        assert!(text.contains("got 64"), "{text}");
        assert!(c.check_realtime(4, 1, true, &h).is_ok(), "external: unused");
        c.run.plant_core = 1;
        let text = c.check_realtime(4, 1, false, &h).unwrap_err().to_string();
        assert!(text.contains("run.plant_core must differ from run.controller_core"));
        c.run.plant_core = 0;
        let text = c
            .check_realtime(MAX_STATE + 1, 1, false, &h)
            .unwrap_err()
            .to_string();
        assert!(text.contains(&format!("at most {MAX_STATE}")), "{text}");
    }

    #[test]
    fn floats_show_short() {
        assert_eq!(show_f64(1e300), "1e300");
        assert_eq!(show_f64(1e-300), "1e-300");
        assert_eq!(show_f64(-5.0), "-5");
        assert_eq!(show_f64(f64::NAN), "NaN");
        assert_eq!(show_f64(0.5), "0.5");
    }

    #[test]
    fn human_bytes_scales() {
        assert_eq!(human_bytes(999), "999 B");
        assert_eq!(human_bytes(88_000_000_088), "88.0 GB");
    }
}
