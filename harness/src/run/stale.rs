//! iceoryx2 files a killed run can leave behind in a state iceoryx2's own
//! dead-node cleanup cannot handle: an empty `iox2_*.dynamic` in `/dev/shm`
//! (the process died between creating it and sizing it) makes every later
//! run hang inside that cleanup. They are found before a run starts, with a
//! bounded wait (a run starting right now has such a file for microseconds).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Where iceoryx2 keeps its shared memory, and the prefix of its files (its defaults).
pub const SHM_DIR: &str = "/dev/shm";
/// The prefix of iceoryx2's files.
pub const IOX2_PREFIX: &str = "iox2_";

/// The empty `iox2_*.dynamic` files in `dir` right now.
pub fn empty_dynamic_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .flatten()
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name.starts_with(IOX2_PREFIX) && name.ends_with(".dynamic")
        })
        .filter(|e| e.metadata().is_ok_and(|m| m.is_file() && m.len() == 0))
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

/// Waits up to `bound` for every empty `iox2_*.dynamic` file in `dir` to be
/// filled or removed; the error names those still empty and the fix.
pub fn check_stale(dir: &Path, bound: Duration) -> anyhow::Result<()> {
    let started = Instant::now();
    loop {
        let stale = empty_dynamic_files(dir);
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
        check_stale(d, bound).unwrap();
        let stale = d.join("iox2_dead.dynamic");
        std::fs::write(&stale, b"").unwrap();
        let started = Instant::now();
        let err = check_stale(d, bound).unwrap_err().to_string();
        assert!(started.elapsed() >= bound);
        assert!(err.contains(&format!("rm {}", stale.display())), "{err}");
        assert_eq!(empty_dynamic_files(d), vec![stale.clone()]);
        // A file that is filled within the bound is a run starting, not a leftover.
        let filler = std::thread::spawn({
            let stale = stale.clone();
            move || {
                std::thread::sleep(Duration::from_millis(20));
                std::fs::write(stale, b"now sized").unwrap();
            }
        });
        check_stale(d, Duration::from_secs(5)).unwrap();
        filler.join().unwrap();
    }
}
