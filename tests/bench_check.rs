//! `mannhil check` and `mannhil bench` end to end: exit codes, JUnit XML that
//! parses with the right counts, failure messages that name the cause, the
//! bench table with its floor rows and ratios, baselines. Runs that pin
//! processes are serialised across test binaries (`file_serial(rt)`) and
//! bounded in time; on a shared, noisy 2-vCPU machine only structure and exit
//! codes are asserted, never latency values.

use std::path::Path;
use std::time::Duration;

use mannhil_e2e::{config, run, text};
use quick_junit::{NonSuccessKind, Report, TestCaseStatus};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(180);

/// Example 1's MANN config with `budget` appended, written to `dir/name.toml`.
fn scenario(dir: &Path, name: &str, budget: &str) -> String {
    let base = std::fs::read_to_string(config("ex1_mann_n4.toml")).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("{base}\n[budget]\n{budget}\n")).unwrap();
    path.to_str().unwrap().to_string()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
#[file_serial(rt)]
fn check_writes_junit_and_markdown_and_an_impossible_budget_fails_naming_the_cause() {
    let dir = tempfile::tempdir().unwrap();
    let ok = scenario(dir.path(), "generous", "max_unexplained_rate = 1.0");
    let impossible = scenario(dir.path(), "impossible", "compute_p999_ns = 1");
    let (junit, md, out) = (
        dir.path().join("ci/check.junit.xml"),
        dir.path().join("ci/check.md"),
        dir.path().join("runs"),
    );
    let output = run(
        &[
            "check",
            &ok,
            &impossible,
            "--set",
            "run.duration_s=1",
            "--junit",
            s(&junit),
            "--markdown",
            s(&md),
            "--out",
            s(&out),
        ],
        LIMIT,
    );
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("1 scenario(s) exceeded their budget"),
        "{stderr}"
    );

    let report = Report::deserialize_from_str(&std::fs::read_to_string(&junit).unwrap())
        .expect("the JUnit XML parses");
    assert_eq!(
        (report.tests, report.failures, report.errors),
        (2, 1, 0),
        "{stdout}"
    );
    let suite = &report.test_suites[0];
    assert_eq!(suite.test_cases.len(), 2);
    let generous = &suite.test_cases[0];
    assert_eq!(generous.name.as_str(), "generous");
    assert!(matches!(generous.status, TestCaseStatus::Success { .. }));
    let failed = &suite.test_cases[1];
    assert_eq!(failed.name.as_str(), "impossible");
    match &failed.status {
        TestCaseStatus::NonSuccess { kind, message, .. } => {
            assert_eq!(*kind, NonSuccessKind::Failure);
            let message = message.as_ref().expect("a failure message").as_str();
            assert!(message.contains("compute_p999_ns"), "{message}");
            assert!(message.contains("> 1 ns allowed"), "{message}");
            assert!(message.contains("x the median"), "{message}");
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    let system_out = failed.system_out.as_ref().expect("system-out").as_str();
    assert!(system_out.contains("round_trip"), "{system_out}");

    let md = std::fs::read_to_string(&md).unwrap();
    assert!(md.contains("| generous | pass |"), "{md}");
    assert!(md.contains("| impossible | FAIL |"), "{md}");
    for name in ["generous", "impossible"] {
        assert!(out.join(name).join("report.json").is_file());
    }
}

fn rejected(args: &[&str], expected: &str) {
    let output = run(args, Duration::from_secs(60));
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        stderr.contains(expected),
        "{args:?}: expected {expected:?} in stderr, got:\n{stderr}"
    );
}

#[test]
fn bad_arguments_exit_2_with_a_clear_message() {
    let cfg = config("check_ex1_mann_1k.toml");
    let cfg = cfg.to_str().unwrap();
    rejected(
        &["check", cfg, "--set", "budget.compute_p999=5"],
        "budget.compute_p999",
    );
    rejected(
        &["check", cfg, "--set", "budget.max_miss_rate=2"],
        "budget.max_miss_rate must be in [0, 1], got 2",
    );
    rejected(
        &["check", cfg, "--set", "budget.compute_p999_ns=0"],
        "budget.compute_p999_ns must be >= 1, got 0",
    );
    rejected(&["check", "no/such/config.toml"], "no/such/config.toml");
    rejected(&["check"], "CONFIGS");
    rejected(&["bench", "--rates", "1x"], "is not a rate");
    rejected(&["bench", "--sizes", "0:1"], "N must be an integer >= 1");
    rejected(&["bench", "--wait", "sleep"], "is not a wait mode");
    rejected(&["bench", "--threshold=0"], "must be a number > 0");
    rejected(
        &["bench", "--baseline", "no/such/baseline.json"],
        "no/such/baseline.json",
    );
    rejected(
        &[
            "bench",
            "--set",
            "plant.example=9",
            "--out",
            "/dev/null/never",
        ],
        "plant.example must be 0 (none), 1, 2, 3 or 4, got 9",
    );
}

/// The `transport_legs` p50 of a bench row, from its run's report.json.
fn json_legs_p50(out: &std::path::Path, row: &serde_json::Value) -> f64 {
    let dir = out.join(row["dir"].as_str().unwrap().rsplit('/').next().unwrap());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    report["latency_ns"]["transport_legs"]["p50"]
        .as_f64()
        .unwrap()
}

#[test]
#[file_serial(rt)]
fn a_tiny_sweep_prints_floor_rows_and_ratios_and_compares_with_its_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let baseline = dir.path().join("baseline.json");
    let tiny = [
        "bench",
        "--rates",
        "1k",
        "--sizes",
        "4:1",
        "--duration",
        "1",
        "--floor-iterations",
        "2000",
        "--zenoh",
        "--out",
        s(&out),
    ];
    let mut first = tiny.to_vec();
    first.extend(["--save-baseline", s(&baseline)]);
    let output = run(&first, LIMIT);
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");
    for row in [
        "floor iceoryx2 432 B",
        "floor udp 432 B",
        "mann N=4 n_s=1 @1k poll",
        "floor zenoh_run_path paced 1000 Hz",
        "zenoh mann N=4 n_s=1 @1k poll",
        "legs/floor",
    ] {
        assert!(stdout.contains(row), "{row:?} missing from:\n{stdout}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    let group = &json["groups"][0];
    assert!(
        group["floor"]["iceoryx2"]["round_trip"]["p50"]
            .as_u64()
            .unwrap()
            > 0
    );
    assert!(group["floor"]["udp"]["round_trip"]["p99"].as_u64().unwrap() > 0);
    assert!(
        group["floor"]["zenoh"]["repeats"][0]["round_trip"]["p50"]
            .as_u64()
            .unwrap()
            > 0
    );
    for row in group["rows"].as_array().unwrap() {
        assert!(row["overhead_p50"].as_f64().unwrap() > 0.0, "{row}");
        assert!(row["overhead_p99"].as_f64().unwrap() > 0.0, "{row}");
        // The same step timed in process in this invocation, and compute's
        // parts beside it.
        assert!(row["isolated_step_ns"].as_f64().unwrap() > 0.0, "{row}");
        assert!(
            row["compute_over_isolated"].as_f64().unwrap() > 0.0,
            "{row}"
        );
        assert!(row["parts_p50"]["publish"].as_u64().is_some(), "{row}");
    }
    // Each run's path floored in repeats before and right after it; the
    // ratio divides by the quietest repeat of both.
    for g in json["groups"].as_array().unwrap() {
        let row = &g["rows"][0];
        let path = if row["plant"] == "zenoh" {
            "zenoh"
        } else {
            "paced"
        };
        let (before, after) = (&g["floor"][path]["repeats"], &row["floor_after"]["repeats"]);
        let repeats: Vec<&serde_json::Value> = before
            .as_array()
            .unwrap()
            .iter()
            .chain(after.as_array().unwrap())
            .collect();
        assert_eq!(repeats.len(), 6, "3 repeats before, 3 after: {row}");
        assert!(
            repeats
                .iter()
                .all(|f| f["transport"] == before[0]["transport"])
        );
        let n = |f: &serde_json::Value, key: &str| f.pointer(key).unwrap().as_u64().unwrap();
        let quietest = repeats
            .iter()
            .min_by_key(|f| {
                let late = n(f, "/late") * 100 > n(f, "/iterations");
                (late, n(f, "/round_trip/p99"), n(f, "/round_trip/p50"))
            })
            .unwrap();
        let chosen = &row["floor"]["measured"];
        assert_eq!(chosen, *quietest, "{row}");
        let legs = json_legs_p50(&out, row);
        let floor = n(chosen, "/round_trip/p50") as f64;
        let ratio = row["overhead_p50"].as_f64().unwrap();
        assert!(
            (ratio - legs / floor).abs() < 1e-9,
            "{ratio} vs {legs}/{floor}: {row}"
        );
        assert!(row["flags"].is_array(), "{row}");
    }
    // A floor right before each run: the Zenoh run has its own group.
    assert_eq!(json["groups"][1]["rows"][0]["plant"], "zenoh");
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for column in [
        "floor_repeats",
        "floor_p50_min",
        "floor_p99_max",
        "floor_late",
        "flags",
        "compute_over_isolated",
        "receipt_checks_p50",
        "publish_p50",
    ] {
        assert!(header.contains(&column), "{column} missing: {header:?}");
    }
    let kinds: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [
            "floor_iceoryx2",
            "floor_udp",
            "floor_run_path_paced",
            "floor_zenoh_run_path_paced",
            "harness",
            "floor_run_path_paced_after",
            "floor_iceoryx2",
            "floor_udp",
            "floor_run_path_paced",
            "floor_zenoh_run_path_paced",
            "harness",
            "floor_zenoh_run_path_paced_after",
        ],
        "{csv}"
    );
    assert!(
        group["floor"]["paced"]["repeats"][0]["period_ns"]
            .as_u64()
            .unwrap()
            == 1_000_000
    );
    assert!(out.join("round_trip_percentiles_1000hz.svg").is_file());
    assert!(out.join("1k_mann_N4_ns1_poll/report.json").is_file());

    // Every ratio exceeds a threshold of 1e-6: a regression, exit 1.
    let mut second = tiny.to_vec();
    second.extend(["--baseline", s(&baseline), "--threshold", "0.000001"]);
    let output = run(&second, LIMIT);
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stdout.contains("REGRESSION"), "{stdout}");
    assert!(stdout.contains("mann N=4 n_s=1 @1k poll"), "{stdout}");
}

#[test]
#[file_serial(rt)]
fn scaling_fits_the_step_time_and_plots_it() {
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        &["bench", "--scaling", "--quick", "--out", s(dir.path())],
        LIMIT,
    );
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("ns per N·(n+n_s) term"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("scaling.json")).unwrap())
            .unwrap();
    assert_eq!(json["points"].as_array().unwrap().len(), 4 * 3);
    let fits = json["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 2);
    for fit in fits {
        assert!(fit["fit"]["r2"].as_f64().unwrap().is_finite(), "{fit}");
    }
    assert!(dir.path().join("scaling.svg").is_file());
}
