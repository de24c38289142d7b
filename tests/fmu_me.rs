//! Model-Exchange-only FMUs as the plant, end to end: the B747 built with
//! tests/fmu/c/fmi{2,3}_me.c (`scripts/build-test-fmu.sh … --interface
//! ModelExchange`), which mannhil integrates with its own RK4 (fmu/me.rs).
//! Each FMU is checked with fmpy before it is trusted.
//!
//! The realtime test is serialised across test binaries (`file_serial(rt)`)
//! and bounded in time; it asserts no latency figure.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mannhil_e2e::fmu::{build, check_with_fmpy};
use mannhil_e2e::{compare_trajectories, config, read_json, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The Model-Exchange-only B747 as an FMI `version` FMU in `dir`.
fn me_fmu(dir: &Path, version: u32) -> PathBuf {
    let out = dir.join(format!("b747_me_{version}.fmu"));
    build("b747", version, &out, &["--interface", "ModelExchange"])
}

/// `mannhil ARGS`, bounded; asserts success and returns stdout.
fn mannhil_ok(args: &[&str]) -> String {
    let output = run(args, LIMIT);
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{args:?}: {stderr}");
    stdout
}

/// `mannhil simulate CFG --out OUT EXTRA…`; returns trajectory.csv.
fn simulate(cfg: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["simulate", s(cfg), "--out", s(out)];
    args.extend_from_slice(extra);
    mannhil_ok(&args);
    std::fs::read_to_string(out.join("trajectory.csv")).unwrap()
}

/// The B747 FMU config with the FMU at `fmu` and `extra` overrides.
fn with_fmu<'a>(fmu: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["--set", fmu];
    v.extend_from_slice(extra);
    v
}

/// `plant.fmu=PATH`.
fn fmu_key(fmu: &Path) -> String {
    format!("plant.fmu={}", fmu.display())
}

#[test]
fn the_me_fmus_pass_fmpy_and_inspect_says_model_exchange() {
    let dir = tempfile::tempdir().unwrap();
    for version in [2, 3] {
        let fmu = me_fmu(dir.path(), version);
        match check_with_fmpy(&fmu, "b747") {
            Ok(report) => {
                eprintln!("{report}");
                assert!(report.contains("(Model Exchange)"), "{report}");
            }
            Err(report) => panic!("fmpy rejects the ME B747 FMI {version}: {report}"),
        }
        let stdout = mannhil_ok(&["fmu", "inspect", s(&fmu)]);
        for want in [
            "co-simulation: no, model exchange: yes (b747)",
            "runs as             Model Exchange (mannhil integrates it",
            "continuous states   3   event indicators: 1",
            "der(alpha)",
        ] {
            assert!(stdout.contains(want), "expected {want:?} in:\n{stdout}");
        }
    }
}

/// The phase of example 1's uncertainty in each row: `f / (C_f0 x'x)` is 1, 50, 100.
fn phase_factors(csv: &str) -> Vec<(f64, f64)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, f, x) = (col("t"), col("f"), [col("x_0"), col("x_1"), col("x_2")]);
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            let xtx: f64 = x.iter().map(|&i| v[i] * v[i]).sum();
            (v[t], if xtx > 0.0 { v[f] / (0.1 * xtx) } else { 0.0 })
        })
        .collect()
}

#[test]
fn simulate_with_the_me_fmu_is_bit_identical_to_the_builtin_plant_events_included() {
    let dir = tempfile::tempdir().unwrap();
    let thirty = ["--set", "run.duration_s=30"];
    let builtin = simulate(
        &config("ex1_mann_n4.toml"),
        &dir.path().join("builtin"),
        &thirty,
    );
    for version in [2, 3] {
        let key = fmu_key(&me_fmu(dir.path(), version));
        let started = Instant::now();
        let sim = simulate(
            &config("fmu_b747_mann.toml"),
            &dir.path().join(format!("sim{version}")),
            &with_fmu(&key, &thirty),
        );
        let took = started.elapsed();
        let (worst, at) = compare_trajectories(&sim, &builtin, 0.0);
        eprintln!(
            "FMI {version} ME simulate (30 s, 30000 ticks, {took:?}) vs built-in: \
             largest difference {worst:e} {at}"
        );
        assert_eq!(sim, builtin, "bit for bit");
        // The time events at 5 s and 25 s switch f at the same tick as the built-in plant.
        let phases = phase_factors(&sim);
        for (tick, factor) in [(4999, 1.0), (5000, 50.0), (24999, 50.0), (25000, 100.0)] {
            let (t, got) = phases[tick];
            assert!(
                (got - factor).abs() < 1e-9 * factor,
                "tick {tick} (t = {t}): f / (C_f0 x'x) = {got}, want {factor}"
            );
        }
    }
}

#[test]
fn a_lockstep_run_with_the_me_fmu_equals_simulate_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("fmu_b747_mann.toml");
    for version in [2, 3] {
        let key = fmu_key(&me_fmu(dir.path(), version));
        let extra = with_fmu(&key, &["--set", "run.duration_s=6"]);
        let sim = simulate(&cfg, &dir.path().join(format!("sim{version}")), &extra);
        let out = dir.path().join(format!("run{version}"));
        let mut args = vec!["run", s(&cfg), "--out", s(&out)];
        args.extend_from_slice(&extra);
        args.extend(["--set", "run.clock=lockstep"]);
        mannhil_ok(&args);
        let lockstep = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        assert_eq!(
            lockstep, sim,
            "FMI {version}: lockstep differs from simulate"
        );
        let report = read_json(&out.join("report.json"));
        assert_eq!(report["complete"], true, "{report}");
        assert_eq!(report["steps"], 6000);
        assert_eq!(report["plant"]["fmu_warnings"], 0);
    }
}

#[test]
#[file_serial(rt)]
fn a_2s_realtime_run_with_the_me_fmu_completes() {
    let dir = tempfile::tempdir().unwrap();
    let key = fmu_key(&me_fmu(dir.path(), 3));
    let out = dir.path().join("run");
    let cfg = config("fmu_b747_mann.toml");
    let mut args = vec!["run", s(&cfg), "--out", s(&out)];
    args.extend(with_fmu(&key, &["--set", "run.duration_s=2"]));
    let started = Instant::now();
    mannhil_ok(&args);
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    let ticks = report["plant"]["ticks"].as_u64().unwrap();
    assert_eq!(ticks, 2000, "{report}");
    let p = &report["latency_ns"]["plant_step"];
    assert_eq!(p["count"], ticks, "every period timed");
    eprintln!(
        "realtime 2 s with the ME FMU in {:?}: plant step p50 {} ns, max {} ns, {} misses",
        started.elapsed(),
        p["p50"],
        p["max"],
        report["deadline"]["misses"]
    );
}

#[test]
fn linearize_of_the_me_fmu_reproduces_the_nominal_model() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("fmu_b747_mann.toml");
    let written: toml::Table = std::fs::read_to_string(&cfg).unwrap().parse().unwrap();
    let plant = written["plant"].as_table().unwrap();
    let flat = |v: &toml::Value| -> Vec<f64> {
        let mut out = Vec::new();
        for e in v.as_array().unwrap() {
            match e {
                toml::Value::Array(row) => out.extend(row.iter().map(|x| x.as_float().unwrap())),
                x => out.push(x.as_float().unwrap()),
            }
        }
        out
    };
    for version in [2, 3] {
        let fmu = me_fmu(dir.path(), version);
        let stdout = mannhil_ok(&["fmu", "linearize", s(&fmu), "--config", s(&cfg)]);
        assert!(stdout.contains("# method: start-values"), "{stdout}");
        assert!(stdout.contains("Model Exchange"), "{stdout}");
        let got: toml::Table = stdout.parse().unwrap();
        let mut worst = 0.0f64;
        for key in ["a", "b", "b_r"] {
            let (g, w) = (flat(&got[key]), flat(&plant[key]));
            assert_eq!(g.len(), w.len(), "{key}");
            worst = (g.iter().zip(&w)).fold(worst, |m, (x, y)| m.max((x - y).abs()));
        }
        eprintln!("FMI {version} ME linearize vs nominal: max error {worst:.2e}");
        assert!(worst <= 1e-6, "{stdout}");
    }
}

/// The terminating run's overrides: `terminate_at_s = at`, 3 s.
fn terminating<'a>(key: &'a str, at: &'a str) -> Vec<&'a str> {
    with_fmu(key, &["--set", "run.duration_s=3", "--set", at])
}

#[test]
fn an_fmu_asking_to_terminate_ends_the_run_as_a_plant_failure() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("fmu_b747_mann.toml");
    // At a period end, the event ends tick 1499; inside a sub-step, the sub-step
    // is split there and the FMU sees the event's own time.
    let cases = [
        ("1.5", 1499, "reached at t = 1.5 s"),
        ("1.50035", 1500, "reached at t = 1.50035 s"),
    ];
    for version in [2, 3] {
        let key = fmu_key(&me_fmu(dir.path(), version));
        for (at, tick, reached) in cases {
            let set = format!("plant.mapping.parameters.terminate_at_s={at}");
            let extra = terminating(&key, &set);
            let out = dir.path().join(format!("run{version}_{at}"));
            let mut args = vec!["run", s(&cfg), "--out", s(&out)];
            args.extend_from_slice(&extra);
            args.extend(["--set", "run.clock=lockstep"]);
            let output = run(&args, LIMIT);
            let (_, stderr) = text(&output);
            assert_eq!(output.status.code(), Some(1), "{stderr}");
            let report = read_json(&out.join("report.json"));
            assert_eq!(report["ending"]["plant"], "plant_failed", "{report}");
            assert_eq!(report["plant"]["ticks"], tick, "{report}");
            let call = if version == 2 {
                "fmi2NewDiscreteStates"
            } else {
                "fmi3UpdateDiscreteStates"
            };
            let errors = report["errors"].to_string();
            for want in [call, "terminateSimulation", reached] {
                assert!(errors.contains(want), "expected {want:?} in {errors}");
            }
            let sim_out = dir.path().join(format!("sim{version}_{at}"));
            let mut args = vec!["simulate", s(&cfg), "--out", s(&sim_out)];
            args.extend_from_slice(&extra);
            let output = run(&args, LIMIT);
            let (_, stderr) = text(&output);
            assert_eq!(output.status.code(), Some(1), "{stderr}");
            assert!(
                stderr.contains(&format!("tick {tick}")) && stderr.contains(reached),
                "{stderr}"
            );
        }
    }
}

#[test]
fn a_state_event_is_handled_at_the_end_of_the_sub_step_where_its_indicator_changed_sign() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("fmu_b747_mann.toml");
    let (level, dt) = (0.02, 1e-4); // reset_at_alpha; h / plant.substeps
    for version in [2, 3] {
        let key = fmu_key(&me_fmu(dir.path(), version));
        let extra = with_fmu(
            &key,
            &[
                "--set",
                "run.duration_s=3",
                "--set",
                "plant.mapping.parameters.reset_at_alpha=0.02",
            ],
        );
        let csv = simulate(&cfg, &dir.path().join(format!("sim{version}")), &extra);
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (t, e_i, alpha, cmd) = (col("t"), col("x_0"), col("x_1"), col("s"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
            .collect();
        let k = rows.iter().position(|r| r[alpha] > level).unwrap();
        let (before, after) = (&rows[k - 1], &rows[k]);
        // alpha crossed the level inside [t_{k-1}, t_k]: linearly interpolated.
        let crossed = before[t]
            + (level - before[alpha]) / (after[alpha] - before[alpha]) * (after[t] - before[t]);
        // e_I was reset to 0 and then grew at alpha - s for what was left of the period.
        assert!(before[e_i] < -0.05, "e_I before the event: {}", before[e_i]);
        let rate = 0.5 * (before[alpha] + after[alpha]) - after[cmd];
        let reset_at = after[t] - after[e_i] / rate;
        let substeps_in = (reset_at - before[t]) / dt;
        eprintln!(
            "FMI {version}: alpha crossed {level} at {crossed:.6} s; e_I reset at \
             {reset_at:.6} s ({substeps_in:.4} sub-steps into the period)"
        );
        assert!(
            (substeps_in - substeps_in.round()).abs() < 0.02,
            "the reset is at a sub-step end"
        );
        assert!(
            reset_at >= crossed && reset_at < crossed + dt,
            "handled at the first sub-step end after the crossing"
        );
    }
}
