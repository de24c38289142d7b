//! Bad configs are rejected with exit code 2 and a message naming the key and value.

use std::time::Duration;

use mannhil_e2e::{config, run, text};

fn rejected(extra: &[&str], expected: &str) {
    let cfg = config("ex1_mann_n4.toml");
    let mut args = vec![
        "simulate",
        cfg.to_str().unwrap(),
        "--out",
        "/dev/null/never",
    ];
    args.extend_from_slice(extra);
    let output = run(&args, Duration::from_secs(60));
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{extra:?}: {stderr}");
    assert!(
        stderr.contains(expected),
        "{extra:?}: expected {expected:?} in stderr, got:\n{stderr}"
    );
}

#[test]
fn out_of_range_values_name_the_key_and_value() {
    rejected(
        &["--set", "controller.N=0"],
        "controller.N must be >= 1, got 0",
    );
    rejected(
        &["--set", "plant.example=9"],
        "plant.example must be 0 (none), 1, 2, 3 or 4, got 9",
    );
    rejected(
        &["--set", "run.rate_hz=-5"],
        "run.rate_hz must be in (0, 1e6], got -5",
    );
    rejected(
        &["--set", "controller.gamma_w=nan"],
        "controller.gamma_w must be finite and >= 0, got NaN",
    );
    rejected(
        &["--set", "controller.K_r=inf"],
        "controller.K_r must be finite and > 0, got inf",
    );
}

#[test]
fn unknown_keys_and_wrong_types_name_the_key() {
    rejected(&["--set", "controller.gama_w=3"], "unknown field `gama_w`");
    rejected(&["--set", "controller.N=four"], "controller.N");
    rejected(&["--set", "run.clock=sometimes"], "run.clock");
    rejected(
        &["--set", "nonsense"],
        "--set \"nonsense\" must look like section.key=value",
    );
}

#[test]
fn a_missing_file_and_bad_toml_are_reported() {
    let output = run(
        &["simulate", "configs/does-not-exist.toml"],
        Duration::from_secs(60),
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output).1.contains("does-not-exist.toml"));
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[controller\nN = 3").unwrap();
    let output = run(
        &["simulate", bad.to_str().unwrap()],
        Duration::from_secs(60),
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(
        text(&output).1.contains("is not valid TOML"),
        "{:?}",
        text(&output)
    );
}
