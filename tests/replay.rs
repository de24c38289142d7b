//! `mannhil replay` end to end: a real-time run whose controller is stopped
//! for a while (misses, lost states) replays byte for byte; a tampered
//! trajectory is caught (exit 1); a run that cannot be replayed is refused
//! with its reason (exit 2). Serialised with the other pinned runs.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use mannhil_e2e::{config, read_json, run, spawn, text, wait_bounded, wait_for_child};
use serial_test::file_serial;

/// Replays `dir` with `extra` arguments; its exit code, stdout and stderr.
fn replay(dir: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let mut args = vec!["replay", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let output = run(&args, Duration::from_secs(60));
    let (stdout, stderr) = text(&output);
    (output.status.code(), stdout, stderr)
}

/// A copy of the run directory `from` in `to`, with `edit` applied.
fn tampered(from: &Path, to: &Path, edit: impl FnOnce(&Path)) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        if entry.file_type().unwrap().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
    edit(to);
}

/// Rewrites the JSON file `path` with `edit`.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut value = read_json(path);
    edit(&mut value);
    std::fs::write(path, serde_json::to_string(&value).unwrap()).unwrap();
}

/// A tampered copy's name, how it is tampered, and the reason it is refused for.
type Refusal = (&'static str, fn(&Path), &'static str);

#[test]
#[file_serial(rt)]
fn a_run_with_a_stopped_controller_replays_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cfg = config("ex1_mann_n4.toml");
    let parent = spawn(&[
        "run",
        cfg.to_str().unwrap(),
        "--set",
        "run.duration_s=4",
        "--out",
        out.to_str().unwrap(),
        "--no-report",
    ]);
    let controller = wait_for_child(parent.id(), " controller ", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(1500));
    let kill = |sig: &str| {
        Command::new("kill")
            .args([sig, &controller.to_string()])
            .status()
            .unwrap()
            .success()
    };
    let stopped = kill("-STOP");
    std::thread::sleep(Duration::from_millis(150));
    let resumed = kill("-CONT");
    let output = wait_bounded(parent, Duration::from_secs(60));
    let (stdout, stderr) = text(&output);
    assert!(
        stopped && resumed,
        "the controller was there to stop\n{stdout}\n{stderr}"
    );
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");

    let (code, stdout, stderr) = replay(&out, &["--stretch", "3"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("identical to the run's trajectory.csv, byte for byte"),
        "{stdout}"
    );
    let report = read_json(&out.join("replay/replay.json"));
    assert_eq!(report["identical"], true, "{report}");
    let timelines = report["timelines"].as_array().unwrap();
    let held = |i: usize| timelines[i]["held_ticks"].as_u64().unwrap();
    assert_eq!(timelines[1]["timeline"], "ideal");
    assert!(
        held(0) >= 100,
        "the 150 ms stop held the plant for about 150 ticks: {report}"
    );
    assert!(
        report["unseen_ticks"].as_u64().unwrap() > 0,
        "states were lost in the stop: {report}"
    );
    assert_eq!(held(1), 0, "the ideal run holds nothing");
    assert!(held(2) >= 2 * held(0), "stretched three times: {report}");
    let rows = report["rows"].as_u64().unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(rows as usize, csv.lines().count() - 1);

    // The run's page replays it too, and draws where the two runs part.
    let output = run(&["report", out.to_str().unwrap()], Duration::from_secs(60));
    assert!(output.status.success(), "{:?}", text(&output));
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    let cost = &page[page.find(r#"id="cost""#).expect("a Timing's cost section")..];
    assert!(
        cost.contains("equal trajectory.csv byte for byte"),
        "{}",
        &cost[..400]
    );
    let chart = &cost[cost.find("data-points=\"").unwrap() + 13..];
    let points: usize = chart[..chart.find('"').unwrap()].parse().unwrap();
    assert!(points > 100, "the Δα chart is drawn: {points} points");

    // One digit changed in the run's trajectory is found.
    let changed = dir.path().join("changed");
    tampered(&out, &changed, |d| {
        let mut lines: Vec<String> = csv.lines().map(String::from).collect();
        lines[2000] = lines[2000].replacen('1', "2", 1);
        std::fs::write(d.join("trajectory.csv"), lines.join("\n") + "\n").unwrap();
    });
    let (code, stdout, stderr) = replay(&changed, &[]);
    assert_eq!(code, Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("differs") && stderr.contains("line 2001"),
        "{stderr}"
    );

    // Runs that cannot be replayed are refused with the reason.
    let refusals: [Refusal; 3] = [
        (
            "no-holds",
            |d| {
                edit_json(&d.join("plant.json"), |v| {
                    v["holds"] = serde_json::Value::Null
                })
            },
            "no holds",
        ),
        (
            "lost",
            |d| {
                edit_json(&d.join("report.json"), |v| {
                    v["recording"]["lost"] = 7.into()
                })
            },
            "7 records",
        ),
        (
            "no-ticks",
            |d| std::fs::remove_file(d.join("ticks.csv")).unwrap(),
            "run.record = false",
        ),
    ];
    for (name, edit, reason) in refusals {
        let copy = dir.path().join(name);
        tampered(&out, &copy, edit);
        let (code, stdout, stderr) = replay(&copy, &[]);
        assert_eq!(code, Some(2), "{name}: {stdout}\n{stderr}");
        assert!(stderr.contains(reason), "{name}: {stderr}");
    }
}

#[test]
fn what_is_not_a_run_directory_is_refused_naming_what_it_lacks() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, stderr) = replay(dir.path(), &[]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("not a recorded real-time run directory (no report.json)"),
        "{stderr}"
    );
    let (code, _, stderr) = replay(dir.path(), &["--stretch", "1"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--stretch"), "{stderr}");
}

#[test]
#[file_serial(rt)]
fn check_gates_the_timing_cost_and_fails_a_run_it_cannot_replay() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("check_ex1_mann_1k.toml");
    let check = |extra: &[&str]| {
        let out = dir.path().join("check");
        let mut args = vec!["check", cfg.to_str().unwrap(), "--set", "run.duration_s=12"];
        args.extend_from_slice(&["--out", out.to_str().unwrap(), "--no-report"]);
        args.extend_from_slice(extra);
        let output = run(&args, Duration::from_secs(120));
        let (stdout, stderr) = text(&output);
        (output.status.code(), stdout, stderr)
    };
    let (code, stdout, stderr) = check(&["--set", "budget.max_settling_increase_s=60"]);
    assert!(code == Some(0) || code == Some(1), "{stdout}\n{stderr}");
    let line = |name: &str| {
        stdout
            .lines()
            .find(|l| l.contains(name))
            .unwrap_or("")
            .to_string()
    };
    let peak = line("max_peak_increase_pct:");
    assert!(
        peak.contains("%") && peak.contains("+10.00 %"),
        "the peak is measured and gated: {stdout}"
    );
    assert!(
        !line("max_settling_increase_s:").contains("no samples"),
        "{stdout}"
    );
    let (code, stdout, stderr) = check(&["--set", "run.record=false"]);
    assert_eq!(
        code,
        Some(1),
        "a gated cost that cannot be replayed fails\n{stdout}\n{stderr}"
    );
    let peak = line_of(&stdout, "over budget: max_peak_increase_pct");
    assert!(
        peak.contains("not replayed") && peak.contains("run.record = false"),
        "{stdout}"
    );
}

/// The first line of `text` holding `needle`.
fn line_of(text: &str, needle: &str) -> String {
    text.lines()
        .find(|l| l.contains(needle))
        .unwrap_or("")
        .to_string()
}
