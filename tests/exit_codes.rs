//! The README's exit-code table, checked per subcommand and class: 0
//! success, 1 the run failed (or a budget / baseline was exceeded), 2 bad
//! input, 3 the harness failed. The real-time cases start pinned processes
//! and are serialised (`file_serial(rt)`) and short.

use std::path::Path;
use std::time::Duration;

use mannhil_e2e::{config, run, text};
use serial_test::file_serial;

fn expect(code: i32, args: &[&str]) {
    let output = run(args, Duration::from_secs(120));
    let (stdout, stderr) = text(&output);
    assert_eq!(
        output.status.code(),
        Some(code),
        "{args:?}\n{stdout}\n{stderr}"
    );
}

fn cfg() -> String {
    config("ex1_mann_n4.toml").to_str().unwrap().to_string()
}

/// An output directory whose `name` is a directory, so writing it fails
/// midway (a harness failure, not bad input).
fn blocked(dir: &Path, name: &str) -> String {
    std::fs::create_dir_all(dir.join(name)).unwrap();
    std::fs::write(dir.join(name).join("keep"), "").unwrap();
    dir.to_str().unwrap().to_string()
}

const SHORT: [&str; 2] = ["--set", "run.duration_s=0.2"];
const DIVERGES: [&str; 2] = ["--set", "controller.gamma_w=1e12"];

#[test]
fn simulate_follows_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let (c, d) = (cfg(), dir.path().join("ok"));
    let d = d.to_str().unwrap();
    expect(0, &["simulate", &c, "--out", d, SHORT[0], SHORT[1]]);
    expect(
        1,
        &[
            "simulate",
            &c,
            "--out",
            d,
            DIVERGES[0],
            DIVERGES[1],
            "--set",
            "run.duration_s=20",
        ],
    );
    expect(2, &["simulate", &c, "--out", d, "--set", "controller.N=0"]);
    let bad = blocked(&dir.path().join("bad"), "trajectory.csv");
    expect(3, &["simulate", &c, "--out", &bad, SHORT[0], SHORT[1]]);
}

#[test]
#[file_serial(rt)]
fn run_follows_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let (c, d) = (cfg(), dir.path().join("ok"));
    let d = d.to_str().unwrap();
    let lockstep = ["--set", "run.clock=lockstep"];
    expect(
        0,
        &[
            "run",
            &c,
            "--out",
            d,
            SHORT[0],
            SHORT[1],
            lockstep[0],
            lockstep[1],
        ],
    );
    expect(
        1,
        &[
            "run",
            &c,
            "--out",
            d,
            DIVERGES[0],
            DIVERGES[1],
            "--set",
            "run.duration_s=20",
            lockstep[0],
            lockstep[1],
        ],
    );
    expect(2, &["run", &c, "--out", d, "--set", "run.rate_hz=0"]);
    let bad = blocked(&dir.path().join("bad"), "report.json");
    expect(
        3,
        &[
            "run",
            &c,
            "--out",
            &bad,
            SHORT[0],
            SHORT[1],
            lockstep[0],
            lockstep[1],
        ],
    );
}

#[test]
#[file_serial(rt)]
fn check_follows_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let (c, d) = (cfg(), dir.path().join("ok"));
    let d = d.to_str().unwrap();
    let lenient = ["--set", "budget.max_unexplained_rate=1"];
    expect(
        0,
        &[
            "check", &c, "--out", d, SHORT[0], SHORT[1], lenient[0], lenient[1],
        ],
    );
    expect(
        1,
        &[
            "check",
            &c,
            "--out",
            d,
            SHORT[0],
            SHORT[1],
            lenient[0],
            lenient[1],
            "--set",
            "budget.compute_p99_ns=1",
        ],
    );
    expect(
        2,
        &["check", &c, "--out", d, "--set", "budget.max_miss_rate=2"],
    );
    let bad = dir.path().join("bad");
    blocked(&bad.join("ex1_mann_n4"), "report.json");
    expect(
        3,
        &[
            "check",
            &c,
            "--out",
            bad.to_str().unwrap(),
            SHORT[0],
            SHORT[1],
            lenient[0],
            lenient[1],
        ],
    );
}

#[test]
#[file_serial(rt)]
fn an_external_plant_that_never_comes_fails_the_run_with_1() {
    let dir = tempfile::tempdir().unwrap();
    let msd = config("msd_mann.toml");
    let d = dir.path().to_str().unwrap();
    let args = [
        "run",
        msd.to_str().unwrap(),
        "--out",
        d,
        "--set",
        "run.startup_timeout_s=1",
        "--no-report",
    ];
    let output = run(&args, Duration::from_secs(60));
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stderr.contains("no plant offered run"), "{stderr}");
    let report = mannhil_e2e::read_json(&dir.path().join("report.json"));
    assert_eq!(report["ending"]["controller"], "no_plant", "{report}");
}

#[test]
#[file_serial(rt)]
fn check_stopped_by_a_signal_says_no_budget_was_judged_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let c = cfg();
    let d = dir.path().to_str().unwrap();
    let args = ["check", &c, "--out", d, "--set", "run.duration_s=30"];
    let child = mannhil_e2e::spawn(&args);
    mannhil_e2e::wait_for_child(child.id(), " controller ", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: SIGINT to the mannhil check process we started.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let output = mannhil_e2e::wait_bounded(child, Duration::from_secs(60));
    let (stdout, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("interrupted by SIGINT (Ctrl-C): 0 of 1 scenarios judged"),
        "{stderr}"
    );
    assert!(
        stdout.contains("1 ended before a budget could be judged"),
        "{stdout}"
    );
    assert!(
        !stdout.contains("over budget:"),
        "no budget was judged\n{stdout}"
    );
}

#[test]
fn bench_and_paper_refuse_bad_input_with_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    expect(2, &["bench", "--rates", "-5", "--out", d]);
    expect(
        2,
        &["bench", "--baseline", "/nonexistent/base.json", "--out", d],
    );
    expect(2, &["bench", "--out", "/proc/mannhil-bench"]);
    expect(2, &["paper", "--seeds", "0", "--out", d]);
    expect(2, &["paper", "--out", "/proc/mannhil-paper"]);
}

#[test]
fn plant_node_refuses_bad_input_with_2() {
    let config = mannhil_e2e::config("ex1_mann_n4.toml");
    let node = |args: &[&str]| {
        let mut all = vec!["plant-node", config.to_str().unwrap()];
        all.extend_from_slice(args);
        all.extend(["--listen", "tcp/127.0.0.1:7999"]);
        expect(2, &all);
    };
    let zenoh = ["--set", "run.transport=zenoh"];
    node(&["--serve"]);
    node(&[&zenoh[..], &["--serve", "--run-id", "2a"]].concat());
    node(&[&zenoh[..], &["--runs", "2", "--run-id", "2a"]].concat());
    node(&[&zenoh[..], &["--serve", "--runs", "0"]].concat());
}
