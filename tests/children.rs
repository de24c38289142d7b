//! The children of `mannhil run` belong to their parent: they run the config
//! the parent resolved (never re-reading the user's file) and die with it.
//! Real pinned processes: serialised across test binaries (`file_serial(rt)`)
//! and bounded in time.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use mannhil_e2e::{config, mannhil, read_json, repo, spawn, text, wait_bounded, wait_for_child};
use serial_test::file_serial;

/// Whether `pid` has ended (gone, or a zombie nobody reaped yet).
fn ended(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().next())
            .is_some_and(|state| state == "Z" || state == "X"),
    }
}

#[test]
#[file_serial(rt)]
fn the_children_die_with_a_killed_parent() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let mut parent = spawn(&[
        "run",
        cfg.to_str().unwrap(),
        "--set",
        "run.duration_s=60",
        "--set",
        "run.spin_us=100",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let limit = Duration::from_secs(20);
    let controller = wait_for_child(parent.id(), " controller ", limit);
    let plant = wait_for_child(parent.id(), " plant ", limit);
    parent.kill().unwrap();
    parent.wait().unwrap();
    let killed = Instant::now();
    while !(ended(controller) && ended(plant)) {
        assert!(
            killed.elapsed() < Duration::from_secs(5),
            "children {controller} and {plant} outlived their SIGKILLed parent"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    remove_what_the_killed_children_left();
}

/// A parent SIGKILLed mid-run writes no `report.json`; `mannhil report DIR`
/// rebuilds it from what was streamed, marked incomplete and saying so.
#[test]
#[file_serial(rt)]
fn the_report_of_a_killed_run_is_rebuilt_from_what_it_streamed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cfg = config("ex1_mann_n4.toml");
    let args = ["run", cfg.to_str().unwrap(), "--set", "run.duration_s=60"];
    let mut parent = spawn(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
    wait_for_child(parent.id(), " controller ", Duration::from_secs(20));
    let started = Instant::now();
    let ticks = out.join("ticks.csv");
    while std::fs::read_to_string(&ticks).map_or(0, |t| t.lines().count()) < 2000 {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "no ticks streamed"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    parent.kill().unwrap();
    parent.wait().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    remove_what_the_killed_children_left();
    assert!(
        !out.join("report.json").exists(),
        "the parent died before it"
    );
    let output = Command::new(mannhil())
        .args(["report", out.to_str().unwrap()])
        .output()
        .unwrap();
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("recovered"), "{stdout}");
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["complete"], false);
    assert!(
        report["errors"][0].as_str().unwrap().contains("rebuilt"),
        "{report}"
    );
    let steps = report["steps"].as_u64().unwrap();
    assert!(steps >= 1999, "every streamed tick counts: {steps}");
    assert_eq!(
        report["latency_ns"]["compute"]["count"].as_u64(),
        Some(steps)
    );
    let d = &report["deadline"];
    // Every tick up to the last is met or missed, the ticks the controller
    // never saw (skipped, lost) among the misses.
    let rows = std::fs::read_to_string(out.join("misses.csv")).unwrap();
    assert_eq!(
        d["misses"].as_u64().unwrap(),
        rows.lines().count() as u64 - 1,
        "{d}"
    );
    assert!(
        d["met"].as_u64().unwrap() + d["misses"].as_u64().unwrap() >= steps,
        "{d}"
    );
    assert!(out.join("report.html").is_file());
}

/// The children were SIGKILLed at any point of their start, perhaps between
/// creating an iceoryx2 `.dynamic` file and sizing it; such a file stays
/// empty and every later run refuses to start until it is removed (the
/// harness names it and the fix, `rm`). A file still empty after 3 s is
/// this test's leftover, not a run starting (that fills it within
/// microseconds), so the test removes it for the tests after it.
fn remove_what_the_killed_children_left() {
    let empty = || -> Vec<std::path::PathBuf> {
        let Ok(entries) = std::fs::read_dir("/dev/shm") else {
            return Vec::new();
        };
        entries
            .flatten()
            .filter(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                name.starts_with("iox2_") && name.ends_with(".dynamic")
            })
            .filter(|e| e.metadata().is_ok_and(|m| m.is_file() && m.len() == 0))
            .map(|e| e.path())
            .collect()
    };
    let first = empty();
    if first.is_empty() {
        return;
    }
    std::thread::sleep(Duration::from_secs(3));
    for left in empty().into_iter().filter(|p| first.contains(p)) {
        eprintln!("removing {} (empty since the kill)", left.display());
        let _ = std::fs::remove_file(left);
    }
}

#[test]
#[file_serial(rt)]
fn the_children_run_the_config_the_parent_read_from_a_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cfg = config("ex1_mann_n4.toml");
    // `<(…)` is a pipe: once the parent has read it, it is empty.
    let script = format!(
        "exec {} run <(sed 's/^duration_s = .*/duration_s = 0.3/' {}) --set run.rate_hz=500 --set run.clock=lockstep --out {}",
        mannhil().display(),
        cfg.display(),
        out.display()
    );
    let child = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let output = wait_bounded(child, Duration::from_secs(60));
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["plant"]["ticks"], 150, "0.3 s at 500 Hz: {report}");
    let recorded = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(recorded.contains("duration_s = 0.3"), "{recorded}");
}

/// A run started from a directory whose `config/iceoryx2.toml` gives
/// iceoryx2 a private prefix and root: the run uses them, and an empty
/// dynamic-config file under that prefix (what a killed run can leave) is
/// found and named with its fix before the run starts, as under the default.
#[test]
#[file_serial(rt)]
fn a_private_iceoryx2_config_is_checked_for_leftovers_under_its_own_names() {
    let dir = tempfile::tempdir().unwrap();
    let id = std::process::id();
    let prefix = format!("mhtest{id}_");
    let root = dir.path().join("iox2-root");
    std::fs::create_dir_all(dir.path().join("config")).unwrap();
    std::fs::write(
        dir.path().join("config/iceoryx2.toml"),
        format!(
            "[global]\nprefix = \"{prefix}\"\nroot-path = \"{}/\"\n",
            root.display()
        ),
    )
    .unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let run_here = |out: &str| {
        let output = Command::new(mannhil())
            .args(["run", cfg.to_str().unwrap(), "--set", "run.duration_s=0.3"])
            .args(["--set", "run.clock=lockstep", "--no-report", "--out", out])
            .current_dir(dir.path())
            .output()
            .expect("mannhil runs");
        let (stdout, stderr) = text(&output);
        (output.status.code(), format!("{stdout}\n{stderr}"))
    };
    let (code, said) = run_here("clean");
    assert_eq!(code, Some(0), "{said}");
    assert!(root.is_dir(), "iceoryx2 used the private root\n{said}");
    let stale = std::path::PathBuf::from(format!("/dev/shm/{prefix}left_by_a_kill.dynamic"));
    std::fs::write(&stale, b"").unwrap();
    let started = Instant::now();
    let (code, said) = run_here("after");
    // The private prefix's files are this test's alone.
    for entry in std::fs::read_dir("/dev/shm")
        .into_iter()
        .flatten()
        .flatten()
    {
        if entry.file_name().to_string_lossy().starts_with(&prefix) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    assert_eq!(code, Some(3), "{said}");
    assert!(said.contains(&format!("rm {}", stale.display())), "{said}");
    assert!(
        started.elapsed() < Duration::from_secs(30),
        "found before the run, not hung on"
    );
}
