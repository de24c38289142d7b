//! `plant.model = "fmu"` end to end, with FMUs the tests build themselves
//! (C sources in tests/fmu/, independent of the plant crate; see
//! tests/support/fmu.rs) and check with fmpy before trusting them.
//!
//! Tests that start the real-time processes are serialised across test
//! binaries (`file_serial(rt)`) and bounded in time; none asserts a latency figure.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mannhil_e2e::fmu::{build, check_with_fmpy};
use mannhil_e2e::{compare_trajectories, config, read_json, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `--set plant.fmu=PATH` plus `extra`.
fn with_fmu(fmu: &Path, extra: &[&str]) -> Vec<String> {
    let mut v = vec!["--set".to_string(), format!("plant.fmu={}", fmu.display())];
    v.extend(extra.iter().map(|e| e.to_string()));
    v
}

fn mannhil(args: &[String]) -> std::process::Output {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&refs, LIMIT)
}

/// Runs `mannhil ARGS` with `TMPDIR=tmp` (where the FMU is unpacked), bounded.
fn mannhil_with_tmpdir(args: &[String], tmp: &Path) -> std::process::Output {
    let child = std::process::Command::new(mannhil_e2e::mannhil())
        .args(args)
        .env("TMPDIR", tmp)
        .current_dir(mannhil_e2e::repo())
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("mannhil starts");
    mannhil_e2e::wait_bounded(child, LIMIT)
}

/// What the processes left in their temporary directory.
fn leftovers(tmp: &Path) -> Vec<String> {
    std::fs::read_dir(tmp)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

fn simulate(cfg: &Path, out: &Path, extra: &[String]) -> String {
    let mut args = vec![
        "simulate".into(),
        s(cfg).into(),
        "--out".into(),
        s(out).into(),
    ];
    args.extend_from_slice(extra);
    let output = mannhil(&args);
    assert!(output.status.success(), "{:?}", text(&output));
    std::fs::read_to_string(out.join("trajectory.csv")).unwrap()
}

#[test]
fn the_test_fmus_pass_fmpy() {
    let dir = tempfile::tempdir().unwrap();
    for (model, version) in [("b747", 2), ("b747", 3), ("pendulum", 2), ("pendulum", 3)] {
        let fmu = build(
            model,
            version,
            &dir.path().join(format!("{model}{version}.fmu")),
            &[],
        );
        match check_with_fmpy(&fmu, model) {
            Ok(report) => eprintln!("{report}"),
            Err(report) => panic!("fmpy rejects {model} FMI {version}: {report}"),
        }
    }
}

#[test]
#[file_serial(rt)]
fn lockstep_and_simulate_with_each_fmu_equal_the_builtin_plant_to_1e9() {
    let dir = tempfile::tempdir().unwrap();
    let six = ["--set".to_string(), "run.duration_s=6".to_string()];
    let builtin = simulate(
        &config("ex1_mann_n4.toml"),
        &dir.path().join("builtin"),
        &six,
    );
    for version in [2, 3] {
        let fmu = build(
            "b747",
            version,
            &dir.path().join(format!("b747_{version}.fmu")),
            &[],
        );
        let extra = with_fmu(&fmu, &["--set", "run.duration_s=6"]);
        let sim = simulate(
            &config("fmu_b747_mann.toml"),
            &dir.path().join(format!("sim{version}")),
            &extra,
        );
        let (worst, at) = compare_trajectories(&sim, &builtin, 1e-9);
        eprintln!("FMI {version} simulate vs built-in: {worst:e} at {at}");
        let out = dir.path().join(format!("run{version}"));
        let mut args = vec![
            "run".into(),
            s(&config("fmu_b747_mann.toml")).into(),
            "--out".into(),
            s(&out).into(),
        ];
        args.extend(extra.clone());
        args.extend(["--set".into(), "run.clock=lockstep".into()]);
        let output = mannhil(&args);
        assert!(output.status.success(), "{:?}", text(&output));
        let lockstep = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let (worst, at) = compare_trajectories(&lockstep, &builtin, 1e-9);
        eprintln!("FMI {version} lockstep vs built-in: {worst:e} at {at}");
        let report = read_json(&out.join("report.json"));
        assert_eq!(report["complete"], true, "{report}");
        assert_eq!(report["steps"], 6000);
        assert_eq!(
            report["latency_ns"]["plant_step"]["count"], 6000,
            "every doStep timed"
        );
        assert_eq!(report["plant"]["fmu_warnings"], 0);
    }
}

#[test]
#[file_serial(rt)]
fn a_realtime_run_at_1khz_for_5s_with_the_fmu_completes_with_consistent_counts() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("b747", 3, &dir.path().join("b747.fmu"), &[]);
    let out = dir.path().join("run");
    let mut args = vec![
        "run".into(),
        s(&config("fmu_b747_mann.toml")).into(),
        "--out".into(),
        s(&out).into(),
    ];
    args.extend(with_fmu(&fmu, &["--set", "run.duration_s=5"]));
    let tmp = tempfile::tempdir().unwrap();
    let output = mannhil_with_tmpdir(&args, tmp.path());
    let left = leftovers(tmp.path());
    assert!(
        left.is_empty(),
        "the unpacked FMU was not removed: {left:?}"
    );
    assert!(output.status.success(), "{:?}", text(&output));
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    let ticks = report["plant"]["ticks"].as_u64().unwrap();
    assert_eq!(ticks, 5000, "{report}");
    assert_eq!(
        report["latency_ns"]["plant_step"]["count"], ticks,
        "one doStep per tick"
    );
    let steps = report["steps"].as_u64().unwrap();
    let skipped = report["plant"]["skipped"].as_u64().unwrap();
    let lost = report["transport"]["state_seq"]["lost"].as_u64().unwrap();
    assert_eq!(steps + skipped + lost, ticks, "{report}");
    let d = &report["deadline"];
    let misses = d["misses"].as_u64().unwrap();
    assert_eq!(d["met"].as_u64().unwrap() + misses, ticks, "{d}");
    assert_eq!(misses, report["plant"]["misses"].as_u64().unwrap());
    let p = &report["latency_ns"]["plant_step"];
    assert!(p["p50"].as_u64().unwrap() <= p["max"].as_u64().unwrap());
}

/// Runs `mannhil run` with a bad FMU setup: exit 2, the message, and no
/// process started (no plant.json / controller.json in the run directory).
fn assert_rejected(cfg: &Path, extra: Vec<String>, expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut args = vec!["run".into(), s(cfg).into(), "--out".into(), s(&out).into()];
    args.extend(extra);
    let started = Instant::now();
    let output = mannhil(&args);
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: expected {e:?} in: {stderr}");
    }
    for f in ["plant.json", "controller.json", "report.json"] {
        assert!(
            !out.join(f).exists(),
            "{f} written although the input was bad"
        );
    }
    eprintln!("rejected in {:?}: {}", started.elapsed(), stderr.trim());
}

#[test]
fn bad_fmu_input_exits_2_with_a_clear_message_before_any_process_starts() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("fmu_b747_mann.toml");
    let good = build("b747", 3, &dir.path().join("good.fmu"), &[]);
    let se_only = build(
        "b747",
        3,
        &dir.path().join("se.fmu"),
        &["--interface", "ScheduledExecution"],
    );
    let other_platform = build(
        "b747",
        2,
        &dir.path().join("win.fmu"),
        &["--platform", "win64"],
    );
    let not_zip = dir.path().join("text.fmu");
    std::fs::write(&not_zip, "not an archive").unwrap();
    let missing = dir.path().join("missing.fmu");
    let set = |items: &[&str]| -> Vec<String> {
        items
            .iter()
            .flat_map(|i| ["--set".to_string(), i.to_string()])
            .collect()
    };
    assert_rejected(
        &cfg,
        with_fmu(&missing, &[]),
        &["missing.fmu", "no such file"],
    );
    assert_rejected(
        &cfg,
        with_fmu(&not_zip, &[]),
        &["text.fmu", "not a zip archive"],
    );
    assert_rejected(
        &cfg,
        with_fmu(&se_only, &[]),
        &["neither a Co-Simulation nor a Model Exchange interface"],
    );
    assert_rejected(
        &cfg,
        with_fmu(&other_platform, &[]),
        &["no binary for this platform", "win64"],
    );
    let cases: [(&[&str], &[&str]); 4] = [
        (
            &[r#"plant.mapping.states=["e_I", "alpah", "q"]"#],
            &["plant.mapping.states[1]", "\"alpah\"", "nearest: alpha"],
        ),
        (
            &[r#"plant.mapping.inputs=["q"]"#],
            &["plant.mapping.inputs[0]", "causality output, needs input"],
        ),
        (
            &["plant.mapping.parameters.substeps=2.5"],
            &[
                "plant.mapping.parameters.substeps",
                "integer parameter, got 2.5",
            ],
        ),
        (
            &[
                "plant.a=[[0.0, 1.0], [0.0, 0.0]]",
                "plant.b=[[0.0], [1.0]]",
                "plant.b_r=[0.0, 0.0]",
            ],
            &["plant.a must be 3x3 to match plant.mapping, got 2x2"],
        ),
    ];
    for (items, expected) in cases {
        let mut extra = with_fmu(&good, &[]);
        extra.extend(set(items));
        assert_rejected(&cfg, extra, expected);
    }
}

#[test]
#[file_serial(rt)]
fn an_fmu_error_at_tick_k_ends_the_run_naming_the_tick_and_keeps_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("b747", 3, &dir.path().join("b747.fmu"), &[]);
    let k = 1234;
    let out = dir.path().join("run");
    let mut args = vec![
        "run".into(),
        s(&config("fmu_b747_mann.toml")).into(),
        "--out".into(),
        s(&out).into(),
    ];
    args.extend(with_fmu(
        &fmu,
        &["--set", "run.duration_s=3", "--set", "run.clock=lockstep"],
    ));
    args.extend([
        "--set".into(),
        format!("plant.mapping.parameters.fail_at_step={k}"),
    ]);
    args.extend([
        "--set".into(),
        "plant.mapping.parameters.warn_at_step=10".into(),
    ]);
    let tmp = tempfile::tempdir().unwrap();
    let output = mannhil_with_tmpdir(&args, tmp.path());
    let left = leftovers(tmp.path());
    assert!(
        left.is_empty(),
        "the unpacked FMU was not removed: {left:?}"
    );
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["complete"], false);
    assert_eq!(report["ending"]["plant"], "plant_failed", "{report}");
    assert_eq!(report["plant"]["ticks"], k, "{report}");
    assert_eq!(
        report["plant"]["fmu_warnings"], 1,
        "the warning was counted: {report}"
    );
    let errors = report["errors"].to_string();
    for e in [
        format!("tick {k}"),
        "doStep".into(),
        "Error".into(),
        "injected failure at step 1234".into(),
    ] {
        assert!(errors.contains(&e), "expected {e:?} in {errors}");
    }
    // simulate stops the same way, with the same message.
    let mut args = vec![
        "simulate".into(),
        s(&config("fmu_b747_mann.toml")).into(),
        "--out".into(),
        s(&dir.path().join("sim")).into(),
    ];
    args.extend(with_fmu(&fmu, &["--set", "run.duration_s=3"]));
    args.extend([
        "--set".into(),
        format!("plant.mapping.parameters.fail_at_step={k}"),
    ]);
    let output = mannhil(&args);
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("tick {k}")) && stderr.contains("injected failure"),
        "{stderr}"
    );
}

#[test]
fn inspect_lists_every_variable_of_the_model_description() {
    let dir = tempfile::tempdir().unwrap();
    for version in [2, 3] {
        let fmu = build(
            "b747",
            version,
            &dir.path().join(format!("b{version}.fmu")),
            &[],
        );
        let output = mannhil(&["fmu".into(), "inspect".into(), s(&fmu).into()]);
        let (stdout, stderr) = text(&output);
        assert!(output.status.success(), "{stderr}");
        assert!(
            stdout.contains(&format!("FMI version         {version}.0")),
            "{stdout}"
        );
        let xml = std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join(format!("tests/fmu/b747_fmi{version}.xml")),
        )
        .unwrap();
        let mut seen = 0;
        for element in xml
            .split('<')
            .filter(|e| e.contains(" valueReference=\"") && e.contains(" name=\""))
        {
            let attr = |k: &str| {
                element
                    .split(&format!(" {k}=\""))
                    .nth(1)
                    .map(|r| r.split('"').next().unwrap().to_string())
            };
            let (name, vr, causality) = (
                attr("name").unwrap(),
                attr("valueReference").unwrap(),
                attr("causality").unwrap(),
            );
            let line = stdout
                .lines()
                .find(|l| l.split_whitespace().next() == Some(&name))
                .unwrap_or_else(|| panic!("{name} missing: {stdout}"));
            let words: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(
                (words[1], words[2]),
                (vr.as_str(), causality.as_str()),
                "{line}"
            );
            seen += 1;
        }
        assert!(stdout.contains(&format!("{seen} variables")), "{stdout}");
    }
}
