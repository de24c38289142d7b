//! `mannhil simulate` end to end: the fixture, determinism, the files it writes.

use std::time::Duration;

use mannhil_e2e::{compare_trajectories, config, fixture, run, text};

const LIMIT: Duration = Duration::from_secs(120);

#[test]
fn example_one_mann_reproduces_the_oracle_fixture_to_1e9() {
    let out = tempfile::tempdir().unwrap();
    fixture("oracle/ex1_mann_N4_init.json");
    // mannhil runs in the repository root: a --set path is relative to it.
    let output = run(
        &[
            "simulate",
            config("ex1_mann_n4.toml").to_str().unwrap(),
            "--set",
            "run.duration_s=12",
            "--set",
            "controller.init_weights=tests/fixtures/oracle/ex1_mann_N4_init.json",
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(output.status.success(), "{:?}", text(&output));
    let ours = std::fs::read_to_string(out.path().join("trajectory.csv")).unwrap();
    let oracle = std::fs::read_to_string(fixture("oracle/ex1_mann_N4_12s.csv")).unwrap();
    let (worst, at) = compare_trajectories(&ours, &oracle, 1e-9);
    eprintln!("largest difference from the oracle: {worst:e} at {at}");
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_does_not() {
    let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (dir, seed) in dirs.iter().zip([7, 7, 8]) {
        let output = run(
            &[
                "simulate",
                config("ex2_mann_n5.toml").to_str().unwrap(),
                "--set",
                "run.duration_s=8",
                "--set",
                &format!("controller.seed={seed}"),
                "--out",
                dir.path().to_str().unwrap(),
            ],
            LIMIT,
        );
        assert!(output.status.success(), "{:?}", text(&output));
    }
    let read = |i: usize| std::fs::read(dirs[i].path().join("trajectory.csv")).unwrap();
    assert_eq!(read(0), read(1), "seed 7 twice must give identical bytes");
    assert_ne!(read(0), read(2), "seeds 7 and 8 must differ");
}

#[test]
fn simulate_writes_spec_metrics_and_a_summary() {
    let out = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "simulate",
            config("ex1_nn_n4.toml").to_str().unwrap(),
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("peak deviation"), "{stdout}");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("metrics.json")).unwrap())
            .unwrap();
    for key in [
        "peak_deviation_deg",
        "settling_time_s",
        "settling_time_2_s",
        "max_tracking_error",
        "diverged",
    ] {
        assert!(
            metrics.get(key).is_some(),
            "metrics.json lacks {key}: {metrics}"
        );
    }
    let peak = metrics["peak_deviation_deg"].as_f64().unwrap();
    assert!(peak > 0.1 && peak < 2.0, "implausible peak {peak}");
    assert_eq!(metrics["diverged"], false);
    let rows = std::fs::read_to_string(out.path().join("trajectory.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(
        rows, 50_001,
        "header plus one row per tick of 50 s at 1 kHz"
    );
}

#[test]
fn a_linear_plant_with_the_b747_matrices_and_a_csv_step_equal_the_presets() {
    let dir = tempfile::tempdir().unwrap();
    let schedule = dir.path().join("step.csv");
    std::fs::write(&schedule, "t_s,amplitude_deg\n0.0,3.0\n").unwrap();
    let preset = dir.path().join("preset");
    let custom = dir.path().join("custom");
    let cfg = config("ex1_mann_n4.toml");
    let common = ["--set", "run.duration_s=6"];
    let mut args = vec![
        "simulate",
        cfg.to_str().unwrap(),
        "--out",
        preset.to_str().unwrap(),
    ];
    args.extend_from_slice(&common);
    let output = run(&args, LIMIT);
    assert!(output.status.success(), "{:?}", text(&output));
    let file_key = format!("command.file={:?}", schedule.to_str().unwrap());
    let mut args = vec![
        "simulate",
        cfg.to_str().unwrap(),
        "--out",
        custom.to_str().unwrap(),
    ];
    args.extend_from_slice(&common);
    args.extend_from_slice(&[
        "--set",
        "plant.model=linear",
        "--set",
        "plant.a=[[0, 1, 0], [0, -0.32, 0.86], [0, -0.93, -0.43]]",
        "--set",
        "plant.b=[[0], [-0.02], [-1.16]]",
        "--set",
        "plant.b_r=[-1, 0, 0]",
        "--set",
        "command.kind=csv",
        "--set",
        &file_key,
    ]);
    let output = run(&args, LIMIT);
    assert!(output.status.success(), "{:?}", text(&output));
    let read = |d: &std::path::Path| std::fs::read(d.join("trajectory.csv")).unwrap();
    assert!(
        read(&preset) == read(&custom),
        "the same plant and command must give the same bytes"
    );
}

#[test]
fn a_linear_plant_without_its_matrices_is_rejected_naming_the_key() {
    let cfg = config("ex1_mann_n4.toml");
    let output = run(
        &[
            "simulate",
            cfg.to_str().unwrap(),
            "--set",
            "plant.model=linear",
        ],
        LIMIT,
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(
        text(&output)
            .1
            .contains("plant.a is required with plant.model = \"linear\""),
        "{:?}",
        text(&output)
    );
}

#[test]
fn a_run_that_ends_before_the_first_change_has_no_peak_or_settling_time() {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let output = run(
        &[
            "simulate",
            cfg.to_str().unwrap(),
            "--set",
            "run.duration_s=3",
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(output.status.success(), "{:?}", text(&output));
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("metrics.json")).unwrap())
            .unwrap();
    assert!(metrics["peak_deviation_deg"].is_null(), "{metrics}");
    assert!(metrics["settling_time_s"].is_null(), "{metrics}");
    assert_eq!(metrics["steps"], 3000);
}
