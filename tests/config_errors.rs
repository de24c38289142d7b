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
    rejected(
        &["--set", "controller.gama_w=3"],
        "controller.gama_w: unknown field `gama_w`",
    );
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

/// `mannhil ARGS` must exit 2 with `expected` in stderr, within seconds: no
/// process was started (a started run would take far longer or exit 1/3).
fn refused(args: &[&str], expected: &[&str]) {
    let started = std::time::Instant::now();
    let output = run(args, Duration::from_secs(30));
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: expected {e:?} in:\n{stderr}");
    }
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "{args:?} took {:?}: it started work before refusing",
        started.elapsed()
    );
}

#[test]
fn limits_of_the_clock_and_the_machine_are_checked_up_front() {
    let cfg = config("ex1_mann_n4.toml");
    let cfg = cfg.to_str().unwrap();
    for (set, named) in [
        ("run.duration_s=1e300", "run.duration_s = 1e300 needs"),
        (
            "run.startup_timeout_s=1e300",
            "run.startup_timeout_s = 1e300 needs",
        ),
        (
            "run.deadline_periods=1e300",
            "run.deadline_periods = 1e300 needs",
        ),
        (
            "run.peer_timeout_ms=1e300",
            "run.peer_timeout_ms = 1e300 needs",
        ),
    ] {
        refused(
            &["run", cfg, "--set", set],
            &[named, "nanosecond clocks can hold"],
        );
    }
    refused(
        &[
            "simulate",
            cfg,
            "--set",
            "controller.N=1000000",
            "--set",
            "controller.n_s=1000000",
        ],
        &[
            "controller.",
            "= 1000000 needs about",
            "available on this machine",
        ],
    );
}

#[test]
fn cores_are_checked_before_any_process_starts() {
    let cfg = config("ex1_mann_n4.toml");
    let cfg = cfg.to_str().unwrap();
    refused(
        &[
            "run",
            cfg,
            "--set",
            "run.plant_core=1",
            "--set",
            "run.controller_core=1",
        ],
        &[
            "run.plant_core must differ from run.controller_core",
            "got 1 = run.controller_core",
        ],
    );
    refused(
        &["check", cfg, "--set", "run.plant_core=4096"],
        &[
            "run.plant_core must be one of this machine's online cores",
            "got 4096",
        ],
    );
}

#[test]
fn model_mismatches_name_their_key() {
    rejected(
        &["--set", "plant.output_index=99"],
        "plant.output_index must be <",
    );
    rejected(
        &["--set", "controller.K_r=1e-300"],
        "controller.K_r = 1e-300",
    );
    let dir = tempfile::tempdir().unwrap();
    for (name, body, expected) in [
        (
            "nan.csv",
            "t_s,amplitude_deg\n0,1\n1,NaN\n",
            "row 3: amplitude_deg must be finite, got NaN",
        ),
        (
            "inf.csv",
            "t_s,amplitude_deg\ninf,1\n",
            "row 2: t_s must be finite, got inf",
        ),
        (
            "unsorted.csv",
            "t_s,amplitude_deg\n2,1\n1,1\n",
            "row 3: t_s must not decrease",
        ),
        (
            "header.csv",
            "t_s,amplitude_deg\n",
            "has no rows after the header",
        ),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, body).unwrap();
        let file = format!("command.file={}", path.display());
        rejected(
            &["--set", "command.kind=csv", "--set", &file],
            &format!("command.file {}: {expected}", path.display()),
        );
    }
}

#[test]
fn a_missing_file_says_its_cause_once() {
    let output = run(
        &["simulate", "configs/does-not-exist.toml"],
        Duration::from_secs(30),
    );
    let stderr = text(&output).1;
    assert_eq!(output.status.code(), Some(2));
    let cause = std::fs::read("/nonexistent/mannhil")
        .unwrap_err()
        .to_string();
    assert_eq!(stderr.matches(&cause).count(), 1, "{stderr}");
}

#[test]
fn unusable_outputs_are_bad_input_before_the_work() {
    let cfg = config("ex1_mann_n4.toml");
    let cfg = cfg.to_str().unwrap();
    refused(
        &["simulate", cfg, "--out", "/proc/mannhil-out"],
        &["--out /proc/mannhil-out"],
    );
    refused(
        &["run", cfg, "--out", "/proc/mannhil-out"],
        &["--out /proc/mannhil-out"],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("check");
    let out = out.to_str().unwrap();
    refused(
        &["check", cfg, "--out", out, "--junit", "/proc/mannhil.xml"],
        &["--junit /proc/mannhil.xml"],
    );
    refused(
        &["check", cfg, "--out", out, "--markdown", "/proc/mannhil.md"],
        &["--markdown /proc/mannhil.md"],
    );
}

#[test]
fn the_users_config_is_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let exp = dir.path().join("exp");
    std::fs::create_dir(&exp).unwrap();
    let user = exp.join("config.toml");
    let original = std::fs::read_to_string(config("ex1_mann_n4.toml")).unwrap() + "# my notes\n";
    std::fs::write(&user, &original).unwrap();
    let (u, e) = (user.to_str().unwrap(), exp.to_str().unwrap());
    for command in ["simulate", "run"] {
        refused(
            &[command, u, "--out", e, "--set", "run.duration_s=0.01"],
            &["would overwrite your input"],
        );
    }
    let other = dir.path().join("other.toml");
    std::fs::copy(config("ex1_mann_n4.toml"), &other).unwrap();
    refused(
        &["simulate", other.to_str().unwrap(), "--out", e],
        &["mannhil did not write it"],
    );
    assert_eq!(std::fs::read_to_string(&user).unwrap(), original);
}

#[test]
fn two_writers_of_one_out_cannot_both_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let cfg = cfg.to_str().unwrap();
    let first = mannhil_e2e::spawn(&[
        "simulate",
        cfg,
        "--out",
        out,
        "--set",
        "run.duration_s=100000",
    ]);
    let lock = dir.path().join(".mannhil.lock");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&lock).unwrap_or_default().trim() != first.id().to_string() {
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "the first simulate never took --out"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = first.id().to_string();
    refused(
        &["simulate", cfg, "--out", out],
        &["another mannhil process", &format!("pid {pid}")],
    );
    // SAFETY: a pid we spawned; SIGTERM asks it to stop and write what it has.
    unsafe { libc::kill(first.id() as i32, libc::SIGTERM) };
    let output = mannhil_e2e::wait_bounded(first, Duration::from_secs(30));
    let stderr = text(&output).1;
    assert!(stderr.contains("interrupted by SIGTERM"), "{stderr}");
    assert!(!stderr.contains("Ctrl-C"), "{stderr}");
}

#[test]
fn zenoh_settings_are_checked_before_the_work() {
    rejected(
        &["--set", "run.zenoh.connect=[\"127.0.0.1:7447\"]"],
        "run.zenoh.connect",
    );
    rejected(
        &["--set", "run.zenoh.tls.root_ca=/nonexistent/ca.pem"],
        "run.zenoh.tls.root_ca must name a readable file",
    );
    rejected(
        &[
            "--set",
            "run.zenoh.tls.root_ca=Cargo.toml",
            "--set",
            "run.zenoh.tls.certificate=Cargo.toml",
        ],
        "run.zenoh.tls.certificate needs tls.private_key",
    );
}

#[test]
fn simulate_refuses_an_external_plant_and_says_what_to_run() {
    let cfg = config("msd_mann.toml");
    let output = run(
        &[
            "simulate",
            cfg.to_str().unwrap(),
            "--out",
            "/dev/null/never",
        ],
        Duration::from_secs(60),
    );
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("plant.model = \"external\"")
            && stderr.contains("--set run.clock=lockstep"),
        "{stderr}"
    );
}
