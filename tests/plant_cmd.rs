//! `--plant-cmd`: mannhil starts a plant nobody in the project wrote (the
//! mass-spring-damper of `examples/python/mass_spring_damper.py`, on the
//! Python plant SDK), hands it the run id, keeps its output, and reports its
//! failures; the controller integrates the tracking error itself
//! (`controller.integrate_error`) and clamps to the plant's declared limits.

use std::time::Duration;

use mannhil_e2e::{config, last_row, plant_python, read_json, repo, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

fn msd_cmd() -> String {
    format!(
        "{} {}",
        plant_python().display(),
        repo()
            .join("examples/python/mass_spring_damper.py")
            .display()
    )
}

/// `mannhil run configs/msd_mann.toml` in lockstep with `extra` arguments.
fn msd_run(extra: &[&str]) -> (std::process::Output, tempfile::TempDir) {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("msd_mann.toml");
    let mut args = vec!["run", cfg.to_str().unwrap(), "--set", "run.clock=lockstep"];
    args.extend_from_slice(extra);
    args.extend(["--no-report", "--out", out.path().to_str().unwrap()]);
    (run(&args, LIMIT), out)
}

#[test]
#[file_serial(rt)]
fn a_third_party_python_plant_tracks_its_step_with_the_controllers_own_integral() {
    let cmd = msd_cmd();
    let (output, out) = msd_run(&["--plant-cmd", &cmd]);
    assert!(output.status.success(), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    assert_eq!(report["steps"], 4000);
    let offer = &report["plant_offer"];
    assert_eq!(offer["id"], "msd m=1 c=0.4 k=4 k3=2", "{offer}");
    assert_eq!(offer["extra_names"][0], "spring_force_n", "{offer}");
    assert_eq!(offer["limits"][1][0], 20.0, "{offer}");
    let log = std::fs::read_to_string(out.path().join("plant-cmd.log")).unwrap();
    assert!(log.contains("complete; 4000 ticks"), "{log}");
    // The last row: position near the 0.5 m command, e_I (x_0) finite, u within ±20 N.
    let col = last_row(out.path());
    eprintln!(
        "msd after 20 s: x = {} m (s = {}), e_I = {}, u = {} N",
        col("x_1"),
        col("s"),
        col("x_0"),
        col("u_0")
    );
    assert!((col("x_1") - 0.5).abs() < 0.02, "position {}", col("x_1"));
    // The plant's extra signal is a column: its spring force k x + k3 x³.
    let (x, force) = (col("x_1"), col("spring_force_n"));
    assert!(
        (force - (4.0 * x + 2.0 * x.powi(3))).abs() < 1e-9,
        "{force} at x = {x}"
    );
    assert!(col("x_0").is_finite());
    assert!(col("u_0").abs() <= 20.0, "u {}", col("u_0"));
}

#[test]
#[file_serial(rt)]
fn the_python_plant_over_zenoh_runs_the_same_trajectory_as_over_iceoryx2() {
    let cmd = msd_cmd();
    let (shm, shm_dir) = msd_run(&["--plant-cmd", &cmd, "--set", "run.duration_s=2"]);
    assert!(shm.status.success(), "{:?}", text(&shm));
    let (net, net_dir) = msd_run(&[
        "--plant-cmd",
        &cmd,
        "--set",
        "run.duration_s=2",
        "--set",
        "run.transport=zenoh",
    ]);
    assert!(net.status.success(), "{:?}", text(&net));
    let report = read_json(&net_dir.path().join("report.json"));
    assert_eq!(report["transport"]["kind"], "zenoh", "{report}");
    assert_eq!(report["complete"], true, "{report}");
    let log = std::fs::read_to_string(net_dir.path().join("plant-cmd.log")).unwrap();
    // 2 s at the config's 200 Hz.
    assert_eq!(report["steps"], 400, "{report}");
    assert!(log.contains("complete; 400 ticks"), "{log}");
    let read = |d: &tempfile::TempDir| std::fs::read(d.path().join("trajectory.csv")).unwrap();
    assert!(
        read(&shm_dir) == read(&net_dir),
        "the lockstep trajectory over Zenoh differs from the one over iceoryx2"
    );
}

#[test]
#[file_serial(rt)]
fn a_plant_sending_the_wrong_number_of_outputs_is_refused_naming_n() {
    let cmd = msd_cmd();
    // Without the controller's own integral, the design expects x = [e_I, x, v].
    let (output, out) = msd_run(&[
        "--set",
        "controller.integrate_error=false",
        "--plant-cmd",
        &cmd,
    ]);
    assert_eq!(output.status.code(), Some(1), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    let errors = report["errors"].to_string();
    assert!(
        errors.contains("n mismatch: plant says 2, controller expects 3"),
        "{errors}"
    );
    let log = std::fs::read_to_string(out.path().join("plant-cmd.log")).unwrap();
    assert!(
        log.contains("the controller refused the run: n mismatch"),
        "{log}"
    );
}

#[test]
#[file_serial(rt)]
fn a_plant_command_that_fails_is_reported_with_its_status_and_output() {
    let (output, out) = msd_run(&[
        "--set",
        "run.startup_timeout_s=2",
        "--plant-cmd",
        "echo no simulator here >&2; exit 7",
    ]);
    // The user's plant never came: the run failed (1), not the harness (3).
    assert_eq!(output.status.code(), Some(1), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    let errors = report["errors"].to_string();
    assert!(errors.contains("exited with status 7"), "{errors}");
    assert!(errors.contains("no simulator here"), "{errors}");
    assert!(errors.contains("no plant offered run"), "{errors}");
}

#[test]
#[file_serial(rt)]
fn a_plant_that_refuses_its_input_with_exit_2_makes_the_run_exit_2() {
    let (output, _out) = msd_run(&[
        "--set",
        "run.startup_timeout_s=2",
        "--plant-cmd",
        "echo 'plant: --gain: -1 is not >= 0' >&2; exit 2",
    ]);
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("the plant refused its input"), "{stderr}");
    assert!(
        stderr.contains("--gain: -1 is not >= 0"),
        "the plant's own words: {stderr}"
    );
}

#[test]
#[file_serial(rt)]
fn a_plant_that_exits_is_reported_as_exited_with_its_status_never_as_hung() {
    let exit_plant = format!(
        "{} {}",
        plant_python().display(),
        mannhil_e2e::fixture("exit_plant.py").display()
    );
    for clock in ["realtime", "lockstep"] {
        let out = tempfile::tempdir().unwrap();
        let cfg = config("msd_mann.toml");
        let clock_set = format!("run.clock={clock}");
        let args = [
            "run",
            cfg.to_str().unwrap(),
            "--set",
            &clock_set,
            "--set",
            "run.duration_s=5",
            "--plant-cmd",
            &exit_plant,
            "--no-report",
            "--out",
            out.path().to_str().unwrap(),
        ];
        let output = run(&args, LIMIT);
        assert_eq!(
            output.status.code(),
            Some(1),
            "{clock}: {:?}",
            text(&output)
        );
        let report = read_json(&out.path().join("report.json"));
        let errors = report["errors"].to_string();
        assert!(errors.contains("exited with status 3"), "{clock}: {errors}");
        assert!(
            errors.contains("leaving with status 3 at tick 300"),
            "{clock}: the end of its output: {errors}"
        );
        assert!(
            errors.contains("the plant process is gone: nothing from it for "),
            "{clock}: {errors}"
        );
        assert!(
            !errors.contains("hangs"),
            "{clock}: it did not hang: {errors}"
        );
    }
}

#[test]
fn check_refuses_an_external_plant_it_cannot_start() {
    let cfg = config("msd_mann.toml");
    let out = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "check",
            cfg.to_str().unwrap(),
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    assert_eq!(output.status.code(), Some(2), "{:?}", text(&output));
    assert!(
        text(&output).1.contains("--plant-cmd"),
        "{:?}",
        text(&output)
    );
}

#[test]
#[file_serial(rt)]
fn a_loop_that_cannot_keep_its_rate_says_so_with_the_rate_it_ran() {
    // The built-in plant at the documented maximum, and the Python plant at
    // 100 kHz: both fall behind for good within the first ticks.
    let msd = msd_cmd();
    let cases: [(&str, &str, &[&str]); 2] = [
        ("ex1_mann_n4.toml", "run.rate_hz=1e6", &[]),
        ("msd_mann.toml", "run.rate_hz=1e5", &["--plant-cmd", &msd]),
    ];
    for (name, rate, plant) in cases {
        let out = tempfile::tempdir().unwrap();
        let cfg = config(name);
        let mut args = vec!["run", cfg.to_str().unwrap(), "--set", rate];
        args.extend_from_slice(&["--set", "run.duration_s=10"]);
        args.extend_from_slice(plant);
        args.extend(["--no-report", "--out", out.path().to_str().unwrap()]);
        let output = run(&args, LIMIT);
        assert_eq!(output.status.code(), Some(1), "{name}: {:?}", text(&output));
        let report = read_json(&out.path().join("report.json"));
        let errors = report["errors"].to_string();
        assert!(
            errors.contains("the loop cannot keep run.rate_hz = "),
            "{name}: {errors}"
        );
        assert!(
            errors.contains(" ticks/s, skipping all for "),
            "{name}: {errors}"
        );
        assert!(!errors.contains("hangs"), "{name}: nothing hung: {errors}");
    }
}

#[test]
#[file_serial(rt)]
fn a_plant_command_on_a_built_in_config_is_an_external_plant_of_any_id() {
    // configs/ex1_mann_n4.toml names the built-in B747 (example 1); the
    // command is the Python B747 with example 2, which says so in its id.
    let cmd = format!("{} -m mannhil_plant --example 2", plant_python().display());
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let args = [
        "run",
        cfg.to_str().unwrap(),
        "--set",
        "run.clock=lockstep",
        "--set",
        "run.duration_s=1",
        "--plant-cmd",
        &cmd,
        "--no-report",
        "--out",
        out.path().to_str().unwrap(),
    ];
    let output = run(&args, LIMIT);
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("plant       external `")
            && stdout.contains("(designed on the b747 model)"),
        "the heading says the plant is the command\n{stdout}"
    );
    assert!(
        stdout.contains(r#"the plant offered "mannhil-b747 example=2 substeps=10", n 3, m 1"#),
        "the summary says what the plant offered\n{stdout}"
    );
}
