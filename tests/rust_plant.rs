//! The example Rust plant (`examples/rust_plant.rs`, on the `mannhil-sdk`
//! crate alone) closes the loop with `mannhil run --plant external` in
//! lockstep and gives the built-in plant's trajectory byte for byte.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

use mannhil_e2e::{config, mannhil, read_json, repo, run, text, wait_bounded};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

/// Builds the example once and returns its path.
fn example() -> std::path::PathBuf {
    let status = Command::new(env!("CARGO"))
        .args(["build", "-q", "--release", "--example", "rust_plant"])
        .current_dir(repo())
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building examples/rust_plant.rs failed");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo().join("target"));
    target.join("release/examples/rust_plant")
}

#[test]
#[file_serial(rt)]
fn the_example_rust_plant_in_lockstep_equals_the_built_in_plant_byte_for_byte() {
    let plant = example();
    let cfg = config("ex1_mann_n4.toml");
    let (sim, ext) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let simulated = run(
        &[
            "simulate",
            cfg.to_str().unwrap(),
            "--set",
            "run.duration_s=4",
            "--out",
        ]
        .into_iter()
        .chain([sim.path().to_str().unwrap()])
        .collect::<Vec<_>>(),
        LIMIT,
    );
    assert!(simulated.status.success(), "{:?}", text(&simulated));
    let mut controller = Command::new(mannhil())
        .args(["run", cfg.to_str().unwrap(), "--plant", "external"])
        .args([
            "--set",
            "run.clock=lockstep",
            "--set",
            "run.duration_s=4",
            "--out",
        ])
        .arg(ext.path())
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mannhil starts");
    let stderr = BufReader::new(controller.stderr.take().unwrap());
    let mut lines = stderr.lines().map_while(Result::ok);
    let run_id = lines
        .by_ref()
        .find_map(|l| {
            l.split_once("--run-id ")
                .map(|(_, rest)| rest.split_whitespace().next().unwrap().to_string())
        })
        .expect("mannhil run prints the run id");
    std::thread::spawn(move || lines.for_each(drop));
    let plant_run = Command::new(&plant)
        .args([
            "--run-id",
            &run_id,
            "--clock",
            "lockstep",
            "--duration-s",
            "4",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the example plant starts");
    let plant_out = wait_bounded(plant_run, LIMIT);
    let done = wait_bounded(controller, LIMIT);
    assert!(plant_out.status.success(), "{:?}", text(&plant_out));
    assert!(done.status.success(), "{:?}", text(&done));
    let report = read_json(&ext.path().join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    assert_eq!(report["steps"], 4000, "{report}");
    let expected = std::fs::read(sim.path().join("trajectory.csv")).unwrap();
    let got = std::fs::read(ext.path().join("trajectory.csv")).unwrap();
    assert!(expected == got, "the trajectories differ");
}
