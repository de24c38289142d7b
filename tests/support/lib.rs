//! Helpers shared by the end-to-end tests in `tests/`: where the real
//! `mannhil` binary is, where the repository and its fixtures are,
//! and running the binary with a bounded time.

pub mod fmu;
pub mod netns;
pub mod relay;
pub mod ros2_cdr;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The repository root (this package's manifest directory).
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A reference fixture in `tests/fixtures/` (provenance in its README).
pub fn fixture(relative: &str) -> PathBuf {
    let path = repo().join("tests/fixtures").join(relative);
    assert!(path.is_file(), "fixture {} is missing", path.display());
    path
}

/// A config in `configs/`.
pub fn config(name: &str) -> PathBuf {
    repo().join("configs").join(name)
}

/// The `mannhil` binary, built once per test process in this test's profile.
pub fn mannhil() -> &'static Path {
    static BINARY: OnceLock<PathBuf> = OnceLock::new();
    BINARY.get_or_init(|| {
        let release = !cfg!(debug_assertions);
        let mut build = cargo();
        build.args(["build", "-q", "-p", "harness", "--bin", "mannhil"]);
        if release {
            build.arg("--release");
        }
        let status = build
            .current_dir(repo())
            .status()
            .expect("cargo must be runnable");
        assert!(status.success(), "building mannhil failed");
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| repo().join("target"));
        target
            .join(if release { "release" } else { "debug" })
            .join("mannhil")
    })
}

/// Whether `key` is one of the variables cargo sets for the crate it runs
/// (not the user's cargo configuration, e.g. `CARGO_HOME`, `CARGO_TARGET_DIR`).
fn test_process_variable(key: &str) -> bool {
    const SET_FOR_CRATES: [&str; 8] = [
        "CARGO_MANIFEST_",
        "CARGO_PKG_",
        "CARGO_CRATE_",
        "CARGO_BIN_",
        "CARGO_TARGET_TMPDIR",
        "CARGO_PRIMARY_PACKAGE",
        "CARGO_RUSTC_CURRENT_DIR",
        "OUT_DIR",
    ];
    SET_FOR_CRATES.iter().any(|p| key.starts_with(p))
}

/// `cargo` in the repository root, as a shell would run it. What cargo set
/// for this test process (its package's name, manifest, …) does not reach
/// it: some build scripts (ring's) rerun when those variables differ from the
/// shell's, and everything above them would be rebuilt here, then again by
/// the next build from a shell.
pub fn cargo() -> Command {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(repo());
    for (key, _) in std::env::vars_os() {
        let key = key.to_string_lossy();
        if test_process_variable(&key) {
            cmd.env_remove(key.as_ref());
        }
    }
    cmd
}

/// Runs `mannhil ARGS` in the repository root and waits at most `limit`,
/// killing it (and failing the test) if it takes longer.
pub fn run(args: &[&str], limit: Duration) -> Output {
    wait_bounded(spawn(args), limit)
}

/// Text of stdout and stderr.
pub fn text(output: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// Compares two docs/files.md trajectory CSVs: same header and rows, every value
/// within `tolerance`. Returns the largest difference and where it was.
pub fn compare_trajectories(a: &str, b: &str, tolerance: f64) -> (f64, String) {
    let mut a_lines = a.lines();
    let mut b_lines = b.lines();
    let header = a_lines.next().expect("a has a header");
    assert_eq!(
        header,
        b_lines.next().expect("b has a header"),
        "headers differ"
    );
    let columns: Vec<&str> = header.split(',').collect();
    let (mut worst, mut at) = (0.0f64, String::new());
    let mut rows = 0;
    loop {
        match (a_lines.next(), b_lines.next()) {
            (None, None) => break,
            (Some(ra), Some(rb)) => {
                for ((va, vb), col) in ra.split(',').zip(rb.split(',')).zip(&columns) {
                    let (va, vb): (f64, f64) = (va.parse().unwrap(), vb.parse().unwrap());
                    let d = (va - vb).abs();
                    assert!(
                        d <= tolerance,
                        "row {rows} column {col}: {va} vs {vb} (|Δ| = {d:e})"
                    );
                    if d > worst {
                        worst = d;
                        at = format!("row {rows} column {col}");
                    }
                }
                rows += 1;
            }
            _ => panic!("the trajectories differ in length after {rows} rows"),
        }
    }
    (worst, at)
}

/// Reads and parses a JSON file the run left.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is not JSON: {e}", path.display()))
}

/// Starts `mannhil ARGS` in the background (stdout and stderr piped).
pub fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(mannhil())
        .args(args)
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mannhil starts")
}

/// Waits for `child` at most `limit`, killing it and failing the test past that.
pub fn wait_bounded(mut child: std::process::Child, limit: Duration) -> Output {
    let started = Instant::now();
    loop {
        if child.try_wait().expect("wait on mannhil").is_some() {
            return child.wait_with_output().expect("collect output");
        }
        if started.elapsed() > limit {
            child.kill().ok();
            let output = child.wait_with_output().expect("collect output");
            panic!(
                "mannhil took longer than {limit:?}\nstdout:\n{}\nstderr:\n{}",
                String::from_utf8_lossy(&output.stdout),
                String::from_utf8_lossy(&output.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The pids of the direct children of `pid` (from `/proc/<pid>/task/*/children`).
pub fn children_of(pid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return out;
    };
    for task in tasks.flatten() {
        if let Ok(text) = std::fs::read_to_string(task.path().join("children")) {
            out.extend(
                text.split_whitespace()
                    .filter_map(|p| p.parse::<u32>().ok()),
            );
        }
    }
    out
}

/// The command line of `pid`, arguments joined by spaces.
pub fn cmdline_of(pid: u32) -> String {
    std::fs::read(format!("/proc/{pid}/cmdline"))
        .map(|b| {
            b.split(|c| *c == 0)
                .map(|a| String::from_utf8_lossy(a).into_owned())
                .collect::<Vec<_>>()
                .join(" ")
        })
        .unwrap_or_default()
}

/// Waits until `mannhil run` (pid `parent`) has a child whose command line
/// contains `role` (`" plant "`, `" controller "`); its pid.
pub fn wait_for_child(parent: u32, role: &str, limit: Duration) -> u32 {
    let started = Instant::now();
    loop {
        if let Some(pid) = children_of(parent)
            .into_iter()
            .find(|p| cmdline_of(*p).contains(role))
        {
            return pid;
        }
        assert!(
            started.elapsed() < limit,
            "no {role:?} child of {parent} within {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The python of the plant SDK's venv (`scripts/python-plant-env.sh`: made
/// once, reused while plant/python's requirements stay the same).
pub fn plant_python() -> &'static Path {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| {
        let output = Command::new(repo().join("scripts/python-plant-env.sh"))
            .stderr(Stdio::inherit())
            .output()
            .expect("scripts/python-plant-env.sh runs");
        assert!(
            output.status.success(),
            "scripts/python-plant-env.sh failed"
        );
        PathBuf::from(String::from_utf8(output.stdout).unwrap().trim())
    })
}

/// The last row of `dir/trajectory.csv`, looked up by column name.
pub fn last_row(dir: &Path) -> impl Fn(&str) -> f64 {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    let header: Vec<String> = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    move |name: &str| {
        let i = header.iter().position(|h| h == name);
        last[i.unwrap_or_else(|| panic!("trajectory.csv has no column {name}"))]
    }
}
