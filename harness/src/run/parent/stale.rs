//! iceoryx2 files a killed run can leave behind in a state iceoryx2's own
//! dead-node cleanup cannot handle: an empty `iox2_*.dynamic` in `/dev/shm`
//! (the process died between creating it and sizing it) makes every later
//! run hang inside that cleanup. They are found before a run starts, with a
//! bounded wait (a run starting right now has such a file for microseconds).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Where POSIX shared memory lives on Linux, whatever iceoryx2's root path.
pub const SHM_DIR: &str = "/dev/shm";

/// The names iceoryx2 gives its services' dynamic configs in [`SHM_DIR`]:
/// its global config's prefix (`iox2_` by default; a private
/// `iceoryx2.toml` may set another) and the `.dynamic` suffix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DynamicNames {
    /// What every file name starts with.
    pub prefix: String,
    /// What every file name ends with.
    pub suffix: String,
}

impl DynamicNames {
    /// The names of the iceoryx2 config this process uses.
    pub fn of_global_config() -> DynamicNames {
        // Without a config file iceoryx2 says so on stdout, which is no news.
        iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
        let global = &iceoryx2::config::Config::global_config().global;
        DynamicNames {
            prefix: global.prefix.to_string(),
            suffix: global.service.dynamic_config_storage_suffix.to_string(),
        }
    }

    fn matches(&self, name: &str) -> bool {
        name.starts_with(&self.prefix) && name.ends_with(&self.suffix)
    }
}

/// The empty dynamic-config files named like `names` in `dir` right now.
pub fn empty_dynamic_files(dir: &Path, names: &DynamicNames) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .flatten()
        .filter(|e| names.matches(&e.file_name().to_string_lossy()))
        .filter(|e| e.metadata().is_ok_and(|m| m.is_file() && m.len() == 0))
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

/// Waits up to `bound` for every empty dynamic-config file named like
/// `names` in `dir` to be filled or removed; the error names those still
/// empty and the fix.
pub fn check_stale(dir: &Path, names: &DynamicNames, bound: Duration) -> anyhow::Result<()> {
    let started = Instant::now();
    loop {
        let stale = empty_dynamic_files(dir, names);
        if stale.is_empty() {
            return Ok(());
        }
        if started.elapsed() >= bound {
            let list: Vec<String> = stale.iter().map(|p| p.display().to_string()).collect();
            anyhow::bail!(
                "{} stayed empty for {bound:?}: a run killed while creating it left it, and iceoryx2's cleanup of dead nodes hangs on it; no live run uses an empty file, remove it with: rm {}",
                list.join(", "),
                list.join(" ")
            );
        }
        std::thread::sleep(bound / 20);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_dynamic_file_is_named_with_its_fix_after_the_bound() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("iox2_abc.dynamic"), b"live").unwrap();
        std::fs::write(d.join("iox2_abc.static"), b"").unwrap();
        std::fs::write(d.join("other.dynamic"), b"").unwrap();
        let bound = Duration::from_millis(100);
        let names = DynamicNames::of_global_config();
        assert_eq!(
            (names.prefix.as_str(), names.suffix.as_str()),
            ("iox2_", ".dynamic")
        );
        check_stale(d, &names, bound).unwrap();
        let stale = d.join("iox2_dead.dynamic");
        std::fs::write(&stale, b"").unwrap();
        let started = Instant::now();
        let err = check_stale(d, &names, bound).unwrap_err().to_string();
        assert!(started.elapsed() >= bound);
        assert!(err.contains(&format!("rm {}", stale.display())), "{err}");
        assert_eq!(empty_dynamic_files(d, &names), vec![stale.clone()]);
        // A file that is filled within the bound is a run starting, not a leftover.
        let filler = std::thread::spawn({
            let stale = stale.clone();
            move || {
                std::thread::sleep(Duration::from_millis(20));
                std::fs::write(stale, b"now sized").unwrap();
            }
        });
        check_stale(d, &names, Duration::from_secs(5)).unwrap();
        filler.join().unwrap();
    }

    #[test]
    fn a_private_prefix_is_looked_for_under_its_own_name() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let private = DynamicNames {
            prefix: "mhtest_".into(),
            suffix: ".dynamic".into(),
        };
        std::fs::write(d.join("iox2_other.dynamic"), b"").unwrap();
        std::fs::write(d.join("mhtest_dead.dynamic"), b"").unwrap();
        assert_eq!(
            empty_dynamic_files(d, &private),
            vec![d.join("mhtest_dead.dynamic")]
        );
    }
}
