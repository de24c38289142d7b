//! `mannhil margin` end to end: the table for a MANN and its NN, the files
//! it writes, bad input named with exit 2, and `check --margins` holding a
//! real-time run's weakly-hard profile to them (serialised: pinned processes).

use std::time::Duration;

use mannhil_e2e::{config, run, text};
use serial_test::file_serial;

#[test]
fn the_delay_margins_of_the_mann_and_the_nn_are_tabled_and_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let (mann, nn) = (config("ex1_mann_n4.toml"), config("ex1_nn_n4.toml"));
    let args = [
        "margin",
        mann.to_str().unwrap(),
        nn.to_str().unwrap(),
        "--faults",
        "delay,bursts",
        "--out",
        out.to_str().unwrap(),
    ];
    let output = run(&args, Duration::from_secs(300));
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("MANN N=4 n_s=1: stable") && stdout.contains("NN N=4: stable"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("margin.json")).unwrap()).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(
        rows.len(),
        2 * (1 + 3),
        "delay, and bursts under three strategies, twice"
    );
    for r in rows {
        let (stable, within) = (
            r["stable_max"].as_f64().unwrap(),
            r["within_max"].as_f64().unwrap(),
        );
        assert!(within <= stable, "{r}");
        assert!(
            stable > 0.0,
            "a 1 kHz loop survives a period of delay and one miss: {r}"
        );
    }
    let md = std::fs::read_to_string(out.join("margin.md")).unwrap();
    assert!(md.starts_with("| fault | on a miss |"), "{md}");
    let svg = std::fs::read_to_string(out.join("margin.svg")).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("peak deviation"),
        "a plot"
    );
}

#[test]
fn bad_margin_input_exits_2_naming_the_flag_or_key() {
    let mann = config("ex1_mann_n4.toml");
    let m = mann.to_str().unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["margin", m, "--faults", "latency"], "--faults"),
        (&["margin", m, "--growth-limit", "-1"], "--growth-limit"),
        (&["margin", m, "--burst-every", "0"], "--burst-every"),
        (&["margin", m, "--set", "run.rate_hz=-5"], "run.rate_hz"),
    ];
    for (args, named) in cases {
        let output = run(args, Duration::from_secs(60));
        let (stdout, stderr) = text(&output);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{args:?}\n{stdout}\n{stderr}"
        );
        assert!(stderr.contains(named), "{args:?} names {named}: {stderr}");
    }
    let output = run(
        &["margin", "/nonexistent/run.toml"],
        Duration::from_secs(60),
    );
    assert_eq!(output.status.code(), Some(2));
}

#[test]
#[file_serial(rt)]
fn check_holds_a_run_to_the_margins_of_its_controller() {
    let dir = tempfile::tempdir().unwrap();
    let (margins, runs) = (dir.path().join("m"), dir.path().join("runs"));
    let mann = config("ex1_mann_n4.toml");
    let m = [
        "margin",
        mann.to_str().unwrap(),
        "--faults",
        "misses,bursts",
        "--out",
    ];
    let output = run(
        &[&m[..], &[margins.to_str().unwrap()]].concat(),
        Duration::from_secs(300),
    );
    assert!(output.status.success(), "{:?}", text(&output));
    let file = margins.join("margin.json");
    let check = |file: &std::path::Path| {
        let args = [
            "check",
            mann.to_str().unwrap(),
            "--set",
            "run.duration_s=2",
            "--no-report",
        ];
        let extra = [
            "--margins",
            file.to_str().unwrap(),
            "--out",
            runs.to_str().unwrap(),
        ];
        run(&[&args[..], &extra[..]].concat(), Duration::from_secs(120))
    };
    let output = check(&file);
    let (stdout, stderr) = text(&output);
    assert!(
        stdout.contains("margin_misses_in_100: ") && stdout.contains("margin_miss_rate: "),
        "{stdout}\n{stderr}"
    );
    assert!(
        !stdout.contains("margin_misses_in_100: – "),
        "measured: {stdout}"
    );
    // A margin table of another rate does not apply: reported, not gated.
    let json = std::fs::read_to_string(&file)
        .unwrap()
        .replace("\"rate_hz\": 1000.0", "\"rate_hz\": 500.0");
    let other = dir.path().join("other.json");
    std::fs::write(&other, json).unwrap();
    let (stdout, _) = text(&check(&other));
    let line = stdout
        .lines()
        .find(|l| l.contains("margin_misses_in_100:"))
        .unwrap_or_default();
    assert!(line.ends_with("(reported, not gated)"), "{stdout}");
    // Not a margin table: exit 2 naming the flag, before anything runs.
    std::fs::write(&other, "{}").unwrap();
    let output = check(&other);
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--margins") && stderr.contains("margin.json"),
        "{stderr}"
    );
}
