//! Three plants, one trajectory: in lockstep, the built-in plant, the example
//! Rust plant (`examples/rust_plant.rs`, on the `mannhil-sdk` crate alone)
//! and the bundled Python plant (`plant/python`, on the Python SDK), each
//! started by `mannhil run --plant-cmd`, give `mannhil simulate`'s
//! trajectory byte for byte.

use std::time::Duration;

use mannhil_e2e::{cargo, config, plant_python, read_json, repo, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(180);

/// Builds the example once and returns its path.
fn example() -> std::path::PathBuf {
    let status = cargo()
        .args(["build", "-q", "--release", "--example", "rust_plant"])
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building examples/rust_plant.rs failed");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo().join("target"));
    target.join("release/examples/rust_plant")
}

/// `mannhil ARGS… --set run.duration_s=4 --out <tmp>` for ex1; its trajectory.
fn trajectory(args: &[&str]) -> Vec<u8> {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let mut all = vec![args[0], cfg.to_str().unwrap(), "--set", "run.duration_s=4"];
    all.extend_from_slice(&args[1..]);
    all.extend(["--no-report", "--out", out.path().to_str().unwrap()]);
    let output = run(&all, LIMIT);
    assert!(output.status.success(), "{args:?}: {:?}", text(&output));
    if args[0] == "run" {
        let report = read_json(&out.path().join("report.json"));
        assert_eq!(report["complete"], true, "{report}");
        assert_eq!(report["steps"], 4000, "{report}");
    }
    std::fs::read(out.path().join("trajectory.csv")).unwrap()
}

#[test]
#[file_serial(rt)]
fn the_built_in_the_rust_sdk_and_the_python_sdk_plants_agree_with_simulate_byte_for_byte() {
    let rust_plant = example();
    let rust_cmd = rust_plant.to_str().unwrap().to_string();
    let python_cmd = format!(
        "cd {} && {} -m mannhil_plant --example 1 --substeps 10",
        repo().join("plant/python").display(),
        plant_python().display()
    );
    let expected = trajectory(&["simulate"]);
    let lockstep = ["--set", "run.clock=lockstep"];
    let builtin = trajectory(&["run", lockstep[0], lockstep[1]]);
    let rust = trajectory(&["run", lockstep[0], lockstep[1], "--plant-cmd", &rust_cmd]);
    let python = trajectory(&["run", lockstep[0], lockstep[1], "--plant-cmd", &python_cmd]);
    assert!(
        builtin == expected,
        "the built-in plant's trajectory differs"
    );
    assert!(rust == expected, "the Rust SDK plant's trajectory differs");
    assert!(
        python == expected,
        "the Python SDK plant's trajectory differs"
    );
}
