//! A command whose stdout is closed by its reader (`mannhil … | head`) stops
//! quietly with exit 0 (README, exit codes): no panic message, not 101.
//! The pipe's reader is closed before mannhil starts, so its first write
//! fails, however little it prints.

use std::os::fd::{FromRawFd, OwnedFd};
use std::process::{Command, Stdio};
use std::time::Duration;

use mannhil_e2e::{config, mannhil, repo, text, wait_bounded};

/// The write end of a pipe whose read end is already closed.
fn closed_pipe() -> Stdio {
    let mut fds = [0; 2];
    // SAFETY: `fds` has room for the two descriptors pipe(2) returns.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // SAFETY: both are ours: the read end is closed, the write end owned once.
    unsafe {
        libc::close(fds[0]);
        Stdio::from(OwnedFd::from_raw_fd(fds[1]))
    }
}

fn assert_quiet_exit_0(args: &[&str]) {
    let child = Command::new(mannhil())
        .args(args)
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mannhil starts");
    let output = wait_bounded(child, Duration::from_secs(60));
    let (_, stderr) = text(&output);
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(!stderr.contains("Broken pipe"), "{args:?}: {stderr}");
    assert_eq!(output.status.code(), Some(0), "{args:?}: {stderr}");
}

#[test]
fn a_closed_stdout_ends_a_command_quietly_with_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let out = dir.path().join("sim");
    assert_quiet_exit_0(&[
        "simulate",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "run.duration_s=0.2",
    ]);
    assert!(out.join("metrics.json").is_file(), "the files are written");
    assert_quiet_exit_0(&["--help"]);
    assert_quiet_exit_0(&["bench", "--help"]);
}
