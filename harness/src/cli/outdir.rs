//! `--out` directories: created up front (a directory that cannot be made is
//! bad input), owned by one mannhil process at a time, and never allowed to
//! overwrite a file mannhil did not write.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};

use super::CliError;
use crate::config::WRITTEN_MARKER;

/// The lock file in every `--out` directory; holds the owner's pid.
pub const LOCK_FILE: &str = ".mannhil.lock";

/// An output directory this process owns until it is dropped: an exclusive
/// `flock` on [`LOCK_FILE`], released by the kernel however the process ends.
#[derive(Debug)]
pub struct OutDir {
    path: PathBuf,
    _lock: File,
}

impl OutDir {
    /// Creates `out` and takes it for this process; refuses (exit 2) when it
    /// cannot be created or written, or another mannhil process holds it.
    pub fn claim(out: &Path) -> Result<OutDir, CliError> {
        let bad =
            |what: String| CliError::input(anyhow::anyhow!("--out {}: {what}", out.display()));
        std::fs::create_dir_all(out)
            .map_err(|e| bad(format!("cannot create the directory: {e}")))?;
        let mut lock = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(out.join(LOCK_FILE))
            .map_err(|e| bad(format!("cannot write into the directory: {e}")))?;
        // SAFETY: flock on a file descriptor we own.
        if unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            let mut owner = String::new();
            let _ = lock.read_to_string(&mut owner);
            return Err(bad(format!(
                "another mannhil process (pid {}) is writing its results there; wait for it to end or choose another --out",
                owner.trim()
            )));
        }
        let _ = lock.set_len(0);
        let _ = lock.rewind();
        let _ = writeln!(lock, "{}", std::process::id());
        Ok(OutDir {
            path: out.to_path_buf(),
            _lock: lock,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Refuses (exit 2) to write the outputs `names` into `dir` when one of them
/// is one of the user's `inputs` (e.g. `simulate exp/config.toml --out exp`)
/// or is a `config.toml` mannhil did not write (no [`WRITTEN_MARKER`] line).
pub fn protect_inputs(dir: &Path, inputs: &[&Path], names: &[&str]) -> Result<(), CliError> {
    let inputs: Vec<PathBuf> = inputs
        .iter()
        .filter_map(|p| std::fs::canonicalize(p).ok())
        .collect();
    for name in names {
        let target = dir.join(name);
        let Ok(canonical) = std::fs::canonicalize(&target) else {
            continue;
        };
        if let Some(input) = inputs.iter().find(|i| **i == canonical) {
            return Err(CliError::input(anyhow::anyhow!(
                "--out {} would overwrite your input {} with mannhil's {name}; choose another --out",
                dir.display(),
                input.display()
            )));
        }
        if name.ends_with(".toml") && !written_by_mannhil(&target) {
            return Err(CliError::input(anyhow::anyhow!(
                "--out {}: {} exists and mannhil did not write it (its first line is not `{WRITTEN_MARKER} …`); it is kept: move it or choose another --out",
                dir.display(),
                target.display()
            )));
        }
    }
    Ok(())
}

fn written_by_mannhil(path: &Path) -> bool {
    let mut head = [0u8; 128];
    let Ok(mut file) = File::open(path) else {
        return false;
    };
    let k = file.read(&mut head).unwrap_or(0);
    head[..k].starts_with(WRITTEN_MARKER.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_owner_at_a_time() {
        let dir = tempfile::tempdir().unwrap();
        let first = OutDir::claim(dir.path()).unwrap();
        let err = OutDir::claim(dir.path()).unwrap_err();
        assert_eq!(err.code(), 2);
        let text = err.to_string();
        assert!(
            text.contains(&format!("pid {}", std::process::id())),
            "{text}"
        );
        drop(first);
        OutDir::claim(dir.path()).unwrap();
    }

    #[test]
    fn an_uncreatable_out_is_bad_input() {
        let err = OutDir::claim(Path::new("/proc/mannhil-out")).unwrap_err();
        assert_eq!(err.code(), 2);
        assert!(
            err.to_string().starts_with("--out /proc/mannhil-out"),
            "{err}"
        );
    }

    #[test]
    fn user_files_are_never_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        let user = dir.path().join("config.toml");
        std::fs::write(&user, "# my notes\n[run]\nduration_s = 1\n").unwrap();
        let err = protect_inputs(dir.path(), &[&user], &["config.toml"]).unwrap_err();
        assert!(
            err.to_string().contains("would overwrite your input"),
            "{err}"
        );
        let err = protect_inputs(dir.path(), &[], &["config.toml"]).unwrap_err();
        assert!(
            err.to_string().contains("mannhil did not write it"),
            "{err}"
        );
        std::fs::write(&user, format!("{WRITTEN_MARKER} (…)\n")).unwrap();
        protect_inputs(dir.path(), &[], &["config.toml"]).unwrap();
        assert!(protect_inputs(dir.path(), &[&user], &["config.toml"]).is_err());
    }
}
