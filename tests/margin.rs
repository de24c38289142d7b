//! `mannhil margin` end to end: the table for a MANN and its NN, the files
//! it writes, and bad input named with exit 2. Offline (no pinned processes).

use std::time::Duration;

use mannhil_e2e::{config, run, text};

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
