//! The streamed recording (docs/files.md `recording.mcap`) end to end: what
//! a SIGKILL leaves on disk, and that memory stays flat while a run records.
//!
//! Every test here starts pinned, spinning processes, so they are serialised
//! across test binaries (`file_serial(rt)`) and bounded in time.

use std::path::Path;
use std::time::{Duration, Instant};

use mannhil_e2e::{config, read_json, ros2_cdr, spawn, text, wait_bounded, wait_for_child};
use serial_test::file_serial;

/// The parent closes an MCAP chunk this often (`CHUNK_PERIOD`).
const CHUNK_S: f64 = 0.5;

/// The `(topic, fields)` of every message readable from `path`, each decoded
/// through its channel's own `ros2msg` schema, stopping at the first record
/// a crash cut short; and whether the file was finished.
fn mcap_messages(path: &Path) -> (Vec<(String, serde_json::Value)>, bool) {
    let bytes = std::fs::read(path).unwrap();
    let finished = bytes.ends_with(mcap::MAGIC) && mcap::Summary::read(&bytes).is_ok();
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let mut out = Vec::new();
    for message in mcap::MessageStream::new_with_options(&bytes, options).unwrap() {
        let Ok(message) = message else { break };
        let channel = &message.channel;
        assert_eq!(channel.message_encoding, "cdr", "{}", channel.topic);
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "ros2msg", "{}", schema.name);
        let text = std::str::from_utf8(&schema.data).unwrap();
        let fields = ros2_cdr::decode(text, &message.data)
            .unwrap_or_else(|e| panic!("a {} message: {e}", channel.topic));
        out.push((channel.topic.clone(), fields));
    }
    (out, finished)
}

fn trajectory_ticks(messages: &[(String, serde_json::Value)]) -> Vec<u64> {
    messages
        .iter()
        .filter(|(topic, _)| topic == "/trajectory")
        .map(|(_, j)| j["tick"].as_u64().unwrap())
        .collect()
}

/// Every `/ticks` message holds its `ticks.csv` row, field for column.
fn assert_ticks_match_the_csv(messages: &[(String, serde_json::Value)], csv: &Path) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let columns: Vec<&str> = lines.next().unwrap().split(',').collect();
    let ticks: Vec<&serde_json::Value> = messages
        .iter()
        .filter(|(topic, _)| topic == "/ticks")
        .map(|(_, m)| m)
        .collect();
    assert_eq!(ticks.len(), text.lines().count() - 1, "a message per row");
    for (message, row) in ticks.iter().zip(lines) {
        for (column, cell) in columns.iter().zip(row.split(',')) {
            assert_eq!(message[*column].to_string(), cell, "{column} of {row}");
        }
    }
}

/// Complete rows (ended by a newline) of a CSV, header excluded.
fn csv_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    text.matches('\n').count().saturating_sub(1)
}

fn start(out: &Path, sets: &[&str]) -> std::process::Child {
    let cfg = config("ex1_mann_n4.toml");
    let mut args = vec!["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()];
    for set in sets {
        args.extend(["--set", set]);
    }
    spawn(&args)
}

#[test]
#[file_serial(rt)]
fn a_sigkilled_parent_leaves_an_mcap_readable_to_its_last_chunk() {
    let out = tempfile::tempdir().unwrap();
    let mut parent = start(out.path(), &["run.duration_s=30"]);
    wait_for_child(parent.id(), " controller ", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(2500));
    parent.kill().unwrap();
    parent.wait().unwrap();
    // PR_SET_PDEATHSIG takes the children with it; give the kernel a moment.
    std::thread::sleep(Duration::from_millis(300));
    let (messages, finished) = mcap_messages(&out.path().join("recording.mcap"));
    assert!(!finished, "a killed parent cannot have written the summary");
    let ticks = trajectory_ticks(&messages);
    assert!(ticks.windows(2).all(|w| w[0] < w[1]), "steps in tick order");
    let rows = csv_rows(&out.path().join("trajectory.csv"));
    let per_chunk = (1000.0 * CHUNK_S) as usize;
    assert!(
        ticks.len() + 2 * per_chunk >= rows && ticks.len() > 500,
        "the MCAP holds {} steps, trajectory.csv {rows}: more than the last chunk ({per_chunk} steps) lost",
        ticks.len()
    );
    assert!(
        messages.iter().any(|(topic, _)| topic == "/ticks"),
        "timing rows too"
    );
}

#[test]
#[file_serial(rt)]
fn a_sigkilled_controller_leaves_a_finished_mcap_with_every_step_it_sent() {
    let out = tempfile::tempdir().unwrap();
    let parent = start(out.path(), &["run.duration_s=30"]);
    let victim = wait_for_child(parent.id(), " controller ", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(2000));
    // SAFETY: sending SIGKILL to a child process we found.
    unsafe { libc::kill(victim as i32, libc::SIGKILL) };
    let output = wait_bounded(parent, Duration::from_secs(30));
    assert_eq!(output.status.code(), Some(1), "{:?}", text(&output));
    let (messages, finished) = mcap_messages(&out.path().join("recording.mcap"));
    assert!(finished, "the parent survived and finished the file");
    let ticks = trajectory_ticks(&messages);
    let rows = csv_rows(&out.path().join("trajectory.csv"));
    assert!(ticks.len() > 500, "{} steps recorded", ticks.len());
    assert_eq!(ticks.len(), rows, "trajectory.csv and the MCAP agree");
    assert_eq!(csv_rows(&out.path().join("ticks.csv")), rows);
    assert_ticks_match_the_csv(&messages, &out.path().join("ticks.csv"));
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["recording"]["steps"], rows as u64);
    assert_eq!(report["recording"]["lost"], 0);
}

/// VmRSS of `pid`, kB.
fn rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

#[test]
#[file_serial(rt)]
fn memory_stays_flat_while_a_10khz_run_records() {
    let out = tempfile::tempdir().unwrap();
    let parent = start(out.path(), &["run.duration_s=12", "run.rate_hz=10000"]);
    let controller = wait_for_child(parent.id(), " controller ", Duration::from_secs(20));
    let started = Instant::now();
    let sample = |at: f64| {
        while started.elapsed().as_secs_f64() < at {
            std::thread::sleep(Duration::from_millis(20));
        }
        (rss_kb(parent.id()), rss_kb(controller))
    };
    let early = sample(4.0);
    let late = sample(11.0);
    let output = wait_bounded(parent, Duration::from_secs(60));
    let report = read_json(&out.path().join("report.json"));
    let steps = report["recording"]["steps"].as_u64().unwrap();
    // The buffers this replaced grew by ~1.5 MB per second here.
    let grew = |(a, b): (u64, u64)| b.saturating_sub(a);
    assert!(
        steps > 50_000,
        "{steps} steps recorded: {:?}",
        text(&output)
    );
    for (who, e, l) in [("parent", early.0, late.0), ("controller", early.1, late.1)] {
        assert!(
            e > 0 && grew((e, l)) < 2048,
            "{who} RSS went from {e} kB to {l} kB over 7 s of recording"
        );
    }
}
