//! An FMU of a physical plant has no integrator of the tracking error: the
//! B747 airframe (states alpha and q, `tests/fmu/c/b747_airframe.c`) with
//! the controller integrating `e_I` itself (`controller.integrate_error`,
//! configs/fmu_airframe_mann.toml), offline, in lockstep and in real time.
//! The realtime run is serialised across test binaries and bounded in time.

use std::path::{Path, PathBuf};
use std::time::Duration;

use mannhil_e2e::fmu::{build, check_with_fmpy};
use mannhil_e2e::{config, read_json, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

/// The airframe as an FMI 3 Co-Simulation FMU in `dir`, checked by fmpy.
fn airframe(dir: &Path) -> PathBuf {
    let fmu = build("b747_airframe", 3, &dir.join("airframe.fmu"), &[]);
    check_with_fmpy(&fmu, "b747_airframe").expect("fmpy accepts the airframe FMU");
    fmu
}

/// `mannhil ARGS` on configs/fmu_airframe_mann.toml with the FMU at `fmu`,
/// into `out`; its exit code and stderr.
fn mannhil(command: &str, fmu: &Path, out: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let cfg = config("fmu_airframe_mann.toml");
    let key = format!("plant.fmu={}", fmu.display());
    let mut args = vec![command, cfg.to_str().unwrap(), "--set", &key];
    args.extend_from_slice(&["--out", out.to_str().unwrap(), "--no-report"]);
    args.extend_from_slice(extra);
    let output = run(&args, LIMIT);
    (output.status.code(), text(&output).1)
}

#[test]
#[file_serial(rt)]
fn the_controller_integrates_the_error_of_an_fmu_without_one() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = airframe(dir.path());
    let (offline, lockstep) = (dir.path().join("sim"), dir.path().join("lock"));
    let short = ["--set", "run.duration_s=8"];
    let (code, stderr) = mannhil("simulate", &fmu, &offline, &short);
    assert_eq!(code, Some(0), "{stderr}");
    let metrics = read_json(&offline.join("metrics.json"));
    let peak = metrics["peak_deviation_deg"].as_f64().unwrap();
    assert!(
        peak > 0.0 && peak < 1.0,
        "it tracks the 3° step: peak {peak}°"
    );
    let mut lock = short.to_vec();
    lock.extend(["--set", "run.clock=lockstep"]);
    let (code, stderr) = mannhil("run", &fmu, &lockstep, &lock);
    assert_eq!(code, Some(0), "{stderr}");
    let read = |d: &Path| std::fs::read(d.join("trajectory.csv")).unwrap();
    assert!(
        read(&offline) == read(&lockstep),
        "lockstep equals simulate byte for byte"
    );
    let header = String::from_utf8(read(&offline)).unwrap();
    assert!(
        header.starts_with("t,x_0,x_1,x_2,"),
        "e_I is the model's state 0"
    );
    let realtime = dir.path().join("rt");
    let (code, stderr) = mannhil("run", &fmu, &realtime, &["--set", "run.duration_s=2"]);
    assert_eq!(code, Some(0), "{stderr}");
    let plant = read_json(&realtime.join("plant.json"));
    assert_eq!(plant["ending"], "complete", "{plant}");
}

#[test]
fn without_integrate_error_the_missing_state_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = airframe(dir.path());
    let off = ["--set", "controller.integrate_error=false"];
    let (code, stderr) = mannhil("simulate", &fmu, &dir.path().join("s"), &off);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("plant.a must be 2x2"), "{stderr}");
}
