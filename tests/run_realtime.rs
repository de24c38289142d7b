//! `mannhil run` end to end: real processes, real iceoryx2, real cores.
//!
//! Every test here starts pinned, spinning processes, so they are serialised
//! across test binaries (`file_serial(rt)`) and bounded in time. The machine
//! is a noisy 2-vCPU VM: the tests assert correctness and accounting, never
//! latency figures.

use std::time::Duration;

use mannhil_e2e::{cmdline_of, config, read_json, run, spawn, text, wait_bounded, wait_for_child};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

fn simulate(cfg: &str, extra: &[&str], out: &std::path::Path) {
    let cfg = config(cfg);
    let mut args = vec![
        "simulate",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let output = run(&args, LIMIT);
    assert!(output.status.success(), "{:?}", text(&output));
}

fn run_args<'a>(cfg: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["run", cfg, "--out", out];
    args.extend_from_slice(extra);
    args
}

#[test]
#[file_serial(rt)]
fn lockstep_runs_equal_simulate_byte_for_byte_in_poll_and_event_mode() {
    let sim = tempfile::tempdir().unwrap();
    simulate(
        "ex2_mann_n5.toml",
        &["--set", "run.duration_s=6"],
        sim.path(),
    );
    let expected = std::fs::read(sim.path().join("trajectory.csv")).unwrap();
    let cfg = config("ex2_mann_n5.toml");
    for wait in ["poll", "event"] {
        let out = tempfile::tempdir().unwrap();
        let wait_key = format!("run.wait={wait}");
        let args = run_args(
            cfg.to_str().unwrap(),
            out.path().to_str().unwrap(),
            &[
                "--set",
                "run.clock=lockstep",
                "--set",
                "run.duration_s=6",
                "--set",
                &wait_key,
            ],
        );
        let output = run(&args, LIMIT);
        assert!(output.status.success(), "{wait}: {:?}", text(&output));
        let got = std::fs::read(out.path().join("trajectory.csv")).unwrap();
        assert!(
            got == expected,
            "{wait}: lockstep trajectory differs from simulate"
        );
        let report = read_json(&out.path().join("report.json"));
        assert_eq!(report["complete"], true);
        assert_eq!(report["steps"], 6000);
        assert_eq!(report["deadline"]["misses"], 0, "lockstep has no deadlines");
        assert_eq!(
            report["latency_ns"]["warm_step"]["count"], 0,
            "lockstep has no slack to warm the step in"
        );
        assert_eq!(report["transport"]["state_seq"]["lost"], 0);
        assert_eq!(report["transport"]["control_seq"]["in_order"], 6000);
    }
}

#[test]
#[file_serial(rt)]
fn a_realtime_run_at_1khz_writes_a_complete_report_with_each_process_on_its_core() {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let args = run_args(
        cfg.to_str().unwrap(),
        out.path().to_str().unwrap(),
        &["--set", "run.duration_s=3"],
    );
    let child = spawn(&args);
    let parent = child.id();
    let plant = wait_for_child(parent, " plant ", Duration::from_secs(20));
    let controller = wait_for_child(parent, " controller ", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(800));
    let allowed = |pid: u32| {
        std::fs::read_to_string(format!("/proc/{pid}/status"))
            .unwrap()
            .lines()
            .find(|l| l.starts_with("Cpus_allowed_list:"))
            .map(|l| l.split(':').nth(1).unwrap().trim().to_string())
            .unwrap()
    };
    let last_cpu = |pid: u32| -> String {
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
        let after_name = &stat[stat.rfind(')').unwrap() + 2..];
        after_name.split_whitespace().nth(36).unwrap().to_string()
    };
    assert_eq!(allowed(plant), "0", "plant {}", cmdline_of(plant));
    assert_eq!(
        allowed(controller),
        "1",
        "controller {}",
        cmdline_of(controller)
    );
    assert_eq!(last_cpu(plant), "0");
    assert_eq!(last_cpu(controller), "1");
    let output = wait_bounded(child, LIMIT);
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("round_trip"),
        "the summary table is printed: {stdout}"
    );
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    let steps = report["steps"].as_u64().unwrap();
    let skipped = report["plant"]["skipped"].as_u64().unwrap();
    let lost = report["transport"]["state_seq"]["lost"].as_u64().unwrap();
    assert_eq!(
        steps + skipped + lost,
        3000,
        "every tick was computed, skipped whole after a stall, or its state overwritten in the ring: {report}"
    );
    for row in [
        "wake_jitter",
        "state_one_way",
        "compute",
        "compute_cpu",
        "receipt_checks",
        "hedge_observe",
        "mem_read",
        "forward",
        "publish",
        "mem_write",
        "nn_grad",
        "step_total",
        "round_trip",
        "transport_legs",
    ] {
        let r = &report["latency_ns"][row];
        for key in ["count", "mean", "p50", "p90", "p99", "p999", "p9999", "max"] {
            assert!(
                r.get(key).is_some(),
                "latency_ns.{row}.{key} missing: {report}"
            );
        }
        assert!(r["p50"].as_u64().unwrap() <= r["max"].as_u64().unwrap());
    }
    assert_eq!(report["latency_ns"]["compute"]["count"], steps);
    // compute is its five parts, tick by tick: the means add up but for
    // the histograms' rounding (3 significant digits).
    let span = &report["compute_span"];
    let compute_mean = span["compute_mean_ns"].as_f64().unwrap();
    let parts: f64 = span["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["mean_ns"].as_f64().unwrap())
        .sum();
    assert_eq!(span["parts"].as_array().unwrap().len(), 5, "{span}");
    assert!(
        (compute_mean - parts).abs() <= 0.01 * compute_mean + 5.0,
        "the parts add up to compute: {span}"
    );
    // Every wait with slack runs one warm step, off the span.
    let warm_steps = report["latency_ns"]["warm_step"]["count"].as_u64().unwrap();
    assert!(
        warm_steps * 2 >= steps && warm_steps <= steps,
        "{}",
        report["latency_ns"]["warm_step"]
    );
    // In a realtime poll run every wait with slack takes one usage mark;
    // the reads after slow spans are few.
    let probes = &report["probes"];
    let marks = probes["usage_marks"].as_u64().unwrap();
    assert!(marks * 2 >= steps && marks <= steps + 1, "{probes}");
    assert!(
        probes["usage_read"]["p50_ns"].as_u64().unwrap() > 0,
        "{probes}"
    );
    assert!(
        stdout.contains("compute mean "),
        "the breakdown is printed: {stdout}"
    );
    // Each tick's legs are its round trip less a turnaround: never longer,
    // tick by tick, so no percentile of them is either.
    let (legs, rt) = (
        &report["latency_ns"]["transport_legs"],
        &report["latency_ns"]["round_trip"],
    );
    assert_eq!(legs["count"], rt["count"], "{report}");
    for q in ["p50", "p99", "max"] {
        assert!(legs[q].as_u64() <= rt[q].as_u64(), "{q}: {legs} vs {rt}");
    }
    let d = &report["deadline"];
    let misses = d["misses"].as_u64().unwrap();
    let by_cause: u64 = d["by_cause"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(
        by_cause, misses,
        "every miss is attributed to one cause: {d}"
    );
    assert_eq!(
        d["explained_by_stall"].as_u64().unwrap() + d["unexplained"].as_u64().unwrap(),
        misses
    );
    let met = d["met"].as_u64().unwrap();
    assert_eq!(
        met + misses,
        3000,
        "every tick either met its deadline or missed: {d}"
    );
    assert_eq!(
        misses,
        report["plant"]["misses"].as_u64().unwrap(),
        "the controller accounts for every miss the plant counted"
    );
    assert!(
        report["latency_ns"]["round_trip"]["count"]
            .as_u64()
            .unwrap()
            <= met
    );
    assert_eq!(report["processes"]["plant"]["core"], 0);
    assert_eq!(report["processes"]["controller"]["core"], 1);
    assert_eq!(report["processes"]["plant"]["pid"], plant);
    for key in [
        "kernel",
        "preempt_rt",
        "cpu_model",
        "cores",
        "clock_source",
        "scheduler",
    ] {
        assert!(report["host"].get(key).is_some(), "host.{key} missing");
    }
    let hlog = std::fs::read_to_string(out.path().join("latency.hlog")).unwrap();
    assert!(
        hlog.contains("Tag=round_trip"),
        "the interval log has a tagged round-trip histogram"
    );
    let rows = std::fs::read_to_string(out.path().join("trajectory.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows as u64, steps + 1);
}

fn kill_child_mid_run(role: &str) {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let args = run_args(
        cfg.to_str().unwrap(),
        out.path().to_str().unwrap(),
        &["--set", "run.duration_s=30"],
    );
    let child = spawn(&args);
    let victim = wait_for_child(child.id(), role, Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(1500));
    let killed_at = std::time::Instant::now();
    // SAFETY: sending SIGKILL to a child process we found.
    unsafe { libc::kill(victim as i32, libc::SIGKILL) };
    let output = wait_bounded(child, Duration::from_secs(30));
    let took = killed_at.elapsed();
    let (stdout, stderr) = text(&output);
    assert_eq!(
        output.status.code(),
        Some(1),
        "{role} killed: {stdout}\n{stderr}"
    );
    assert!(
        took < Duration::from_secs(8),
        "the run ended {took:?} after the kill"
    );
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], false);
    let errors = report["errors"].to_string();
    assert!(
        errors.contains(role.trim()),
        "the report names the dead {role}: {errors}"
    );
}

/// After a killed run, a new one starts cleanly (no stale iceoryx2 resources).
fn a_new_run_starts_cleanly() {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_nn_n4.toml");
    let args = run_args(
        cfg.to_str().unwrap(),
        out.path().to_str().unwrap(),
        &["--set", "run.clock=lockstep", "--set", "run.duration_s=2"],
    );
    let output = run(&args, LIMIT);
    assert!(
        output.status.success(),
        "a run after the kill: {:?}",
        text(&output)
    );
}

#[test]
#[file_serial(rt)]
fn killing_the_plant_mid_run_is_detected_and_reported_and_the_next_run_is_clean() {
    kill_child_mid_run(" plant ");
    a_new_run_starts_cleanly();
}

#[test]
#[file_serial(rt)]
fn killing_the_controller_mid_run_is_detected_and_reported_and_the_next_run_is_clean() {
    kill_child_mid_run(" controller ");
    a_new_run_starts_cleanly();
}

#[test]
#[file_serial(rt)]
fn ctrl_c_mid_run_leaves_a_readable_report_marked_incomplete() {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let args = run_args(
        cfg.to_str().unwrap(),
        out.path().to_str().unwrap(),
        &["--set", "run.duration_s=30"],
    );
    let child = spawn(&args);
    wait_for_child(child.id(), " controller ", Duration::from_secs(20));
    // Interrupt once the loop has run for a while (its start-up may take
    // longer after a killed run left resources to clean up).
    let trajectory = out.path().join("trajectory.csv");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&trajectory).map_or(0, |t| t.lines().count()) < 1000
        && started.elapsed() < Duration::from_secs(20)
    {
        std::thread::sleep(Duration::from_millis(100));
    }
    // SAFETY: SIGINT to the mannhil run process we started.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let output = wait_bounded(child, Duration::from_secs(30));
    assert_eq!(output.status.code(), Some(1), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], false);
    assert!(report["errors"].to_string().contains("Ctrl-C"), "{report}");
    let steps = report["steps"].as_u64().unwrap();
    assert!(
        steps > 500 && steps < 30_000,
        "steps gathered before Ctrl-C: {steps}"
    );
    assert_eq!(
        report["latency_ns"]["compute"]["count"].as_u64().unwrap(),
        steps
    );
    let rows = std::fs::read_to_string(out.path().join("trajectory.csv"))
        .unwrap()
        .lines()
        .count() as u64;
    assert_eq!(rows, steps + 1, "every step gathered is in the trajectory");
    let metrics = read_json(&out.path().join("metrics.json"));
    assert_eq!(metrics["steps"].as_u64().unwrap(), steps);
}

#[test]
#[file_serial(rt)]
fn two_runs_at_once_do_not_interfere() {
    let sim = tempfile::tempdir().unwrap();
    simulate(
        "ex1_mann_n4.toml",
        &["--set", "run.duration_s=3"],
        sim.path(),
    );
    let expected = std::fs::read(sim.path().join("trajectory.csv")).unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let dirs: Vec<_> = (0..2).map(|_| tempfile::tempdir().unwrap()).collect();
    let children: Vec<_> = dirs
        .iter()
        .map(|d| {
            spawn(&run_args(
                cfg.to_str().unwrap(),
                d.path().to_str().unwrap(),
                &[
                    "--set",
                    "run.clock=lockstep",
                    "--set",
                    "run.wait=event",
                    "--set",
                    "run.duration_s=3",
                ],
            ))
        })
        .collect();
    for child in children {
        let output = wait_bounded(child, LIMIT);
        assert!(output.status.success(), "{:?}", text(&output));
    }
    let ids: Vec<String> = dirs
        .iter()
        .map(|d| {
            let got = std::fs::read(d.path().join("trajectory.csv")).unwrap();
            assert!(
                got == expected,
                "a concurrent lockstep run differs from simulate"
            );
            read_json(&d.path().join("report.json"))["run_id"].to_string()
        })
        .collect();
    assert_ne!(ids[0], ids[1], "each run has its own services");
}
