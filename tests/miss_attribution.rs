//! Miss attribution end to end, both ways. A controller that does not run
//! for a while (here: `SIGSTOP`, then `SIGCONT`) is a process that did not
//! run, exactly what a host stall is: the run goes on, the plant is not said
//! to hang, and every miss of the stop, including the states that queued up
//! in the ring behind it, is explained by that pause. A controller that needs
//! 20 ms of CPU per 1 ms tick misses on any host: none of its misses is
//! excused, however the host schedules it. Real pinned processes: serialised
//! across test binaries (`file_serial(rt)`) and bounded in time.

use std::process::Command;
use std::time::Duration;

use mannhil_e2e::{config, read_json, run, spawn, text, wait_bounded, wait_for_child};
use serial_test::file_serial;

/// How long the controller is stopped: more than the 10 peer time-outs
/// (of 50 ms here) after which a silent plant counts as hung.
const STOPPED: Duration = Duration::from_millis(800);

/// Sends `SIG<name>` to `pid`; whether it was delivered.
fn signal(pid: u32, name: &str) -> bool {
    Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .expect("kill runs")
        .success()
}

/// The misses of `misses.csv` as (tick, cause, stall kind or ""), in
/// settling order.
fn misses(csv: &str) -> Vec<(u64, String, String)> {
    csv.lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            (f[0].parse().unwrap(), f[1].to_string(), f[2].to_string())
        })
        .collect()
}

/// The longest run of consecutive ticks in `ticks` (sorted), as a slice range.
fn longest_streak(ticks: &[u64]) -> std::ops::Range<usize> {
    let (mut best, mut start) = (0..0, 0);
    for i in 1..=ticks.len() {
        if i == ticks.len() || ticks[i] != ticks[i - 1] + 1 {
            if i - start > best.len() {
                best = start..i;
            }
            start = i;
        }
    }
    best
}

#[test]
#[file_serial(rt)]
fn a_stopped_controller_is_a_pause_that_explains_its_misses() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let out = dir.path().join("run");
    let parent = spawn(&[
        "run",
        cfg.to_str().unwrap(),
        "--set",
        "run.duration_s=4",
        "--set",
        "run.peer_timeout_ms=50",
        "--out",
        out.to_str().unwrap(),
    ]);
    let controller = wait_for_child(parent.id(), " controller ", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(1500));
    let stopped = signal(controller, "STOP");
    std::thread::sleep(STOPPED);
    let resumed = signal(controller, "CONT");
    let output = wait_bounded(parent, Duration::from_secs(60));
    let (stdout, stderr) = text(&output);
    assert!(
        stopped && resumed,
        "the controller {controller} was gone before the stop\n{stdout}\n{stderr}"
    );
    assert_eq!(
        output.status.code(),
        Some(0),
        "the run completes\n{stdout}\n{stderr}"
    );
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["ending"]["controller"], "complete", "{report}");
    let csv = std::fs::read_to_string(out.join("misses.csv")).unwrap();
    let mut missed = misses(&csv);
    missed.sort_by_key(|m| m.0);
    let ticks: Vec<u64> = missed.iter().map(|m| m.0).collect();
    let stop = &missed[longest_streak(&ticks)];
    assert!(
        stop.len() as u128 >= STOPPED.as_millis() * 9 / 10,
        "the 800 ms stop at 1 kHz misses about 800 ticks in a row, got a longest streak of {}",
        stop.len()
    );
    // The plant keeps its clock during the stop; a tick it skipped because it
    // woke late itself (another process on its core) is its own miss, not
    // the stop's, and is left out here.
    let unexplained: Vec<_> = stop
        .iter()
        .filter(|m| m.2.is_empty() && m.1 != "plant_woke_late")
        .collect();
    assert!(
        unexplained.is_empty(),
        "every miss of the controller's stop is explained by its pause, but {} are not: {:?}",
        unexplained.len(),
        &unexplained[..unexplained.len().min(10)]
    );
    let causes: std::collections::BTreeSet<&str> = stop.iter().map(|m| m.1.as_str()).collect();
    assert!(
        causes.contains("no_control"),
        "the states lost in the ring during the stop: {causes:?}"
    );
    // A stop is a voluntary switch in a loop that never blocks by itself.
    let blocked = stop.iter().filter(|m| m.2 == "blocked").count();
    assert!(
        blocked * 2 > stop.len(),
        "the stop's misses are told as a stop (blocked), not the host's: {blocked} of {}",
        stop.len()
    );
}

#[test]
#[file_serial(rt)]
fn a_plant_blocked_in_its_own_step_is_an_overrun_not_a_host_stall() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let plant = format!(
        "{} {}",
        mannhil_e2e::plant_python().display(),
        mannhil_e2e::fixture("slow_step_plant.py").display()
    );
    let cfg = config("msd_mann.toml");
    let output = run(
        &[
            "run",
            cfg.to_str().unwrap(),
            "--set",
            "run.duration_s=3",
            "--plant-cmd",
            &plant,
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(120),
    );
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");
    let csv = std::fs::read_to_string(out.join("misses.csv")).unwrap();
    let overruns: Vec<_> = misses(&csv)
        .into_iter()
        .filter(|m| m.1 == "plant_step_overrun")
        .collect();
    // 50 ms at 200 Hz: the plant skips the ~10 ticks its step ran past.
    assert!(
        overruns.len() >= 8,
        "the blocked step's misses are the plant's overrun: {overruns:?}\n{csv}"
    );
    assert!(
        overruns.iter().all(|m| m.2.is_empty()),
        "its own step is never a stall: {overruns:?}"
    );
    let report = read_json(&out.join("report.json"));
    let step_max = report["latency_ns"]["plant_step"]["max"].as_u64().unwrap();
    assert!(
        step_max >= 50_000_000,
        "the 50 ms step reaches the plant_step row: max {step_max} ns"
    );
    assert!(
        stdout.contains("plant_step_overrun"),
        "the summary names it\n{stdout}"
    );
}

#[test]
#[file_serial(rt)]
fn a_controller_computing_past_its_deadline_is_never_excused() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let out = dir.path().join("check");
    // A million memory locations: ~20 ms of compute per 1 ms tick.
    let output = run(
        &[
            "check",
            cfg.to_str().unwrap(),
            "--set",
            "run.duration_s=2",
            "--set",
            "controller.n_s=1000000",
            "--set",
            "budget.max_unexplained_rate=0.5",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(120),
    );
    let (stdout, stderr) = text(&output);
    assert_eq!(
        output.status.code(),
        Some(1),
        "over budget: more than half of the misses unexplained\n{stdout}\n{stderr}"
    );
    let report = read_json(&out.join("ex1_mann_n4/report.json"));
    let deadline = &report["deadline"];
    let (misses, unexplained) = (
        deadline["misses"].as_u64().unwrap(),
        deadline["unexplained"].as_u64().unwrap(),
    );
    assert!(
        misses >= 1900,
        "nearly every tick of 2000 misses: {deadline}"
    );
    assert!(
        unexplained * 2 > misses,
        "the controller's own misses are not the host's: {unexplained} of {misses} unexplained"
    );
    assert!(
        stdout.contains("max_unexplained_rate"),
        "the gate names its key\n{stdout}"
    );
}
