//! The Zenoh transport between two hosts: network namespaces this test
//! makes (joined by a veth pair, addresses it assigns, removed afterwards),
//! the plant as `mannhil plant-node` on host A and the controller as
//! `mannhil run --plant remote` on host B. No traffic leaves the machine.
//! Real-time cases share the `rt` lock with the other pinned runs. The
//! impaired paths (a delaying or lossy relay between the hosts) are in
//! `impaired.rs`, TLS in `tls.rs`, the bench's network floor in `floor.rs`.

mod floor;
mod impaired;
mod tls;

use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};

use mannhil_e2e::netns::{TwoHosts, two_hosts_or_skip};
use mannhil_e2e::{config, read_json, run, text, wait_bounded};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(90);

/// The overrides both hosts share.
fn common(clock: &str, seconds: f64) -> Vec<String> {
    vec![
        "run.transport=zenoh".into(),
        format!("run.clock={clock}"),
        format!("run.duration_s={seconds}"),
        "run.startup_timeout_s=8".into(),
    ]
}

fn with_sets<'a>(mut args: Vec<&'a str>, sets: &'a [String]) -> Vec<&'a str> {
    for s in sets {
        args.extend(["--set", s.as_str()]);
    }
    args
}

/// The plant node's own endpoint on host A.
fn on_a(hosts: &TwoHosts, protocol: &str) -> String {
    format!("{protocol}/{}:7447", hosts.addr_a)
}

/// Starts the plant node on host A, listening on A's address over TCP.
fn plant_node(hosts: &TwoHosts, sets: &[String], run_id: &str, out: &Path) -> Child {
    plant_node_on(hosts, sets, run_id, out, &on_a(hosts, "tcp"))
}

/// Starts the plant node on host A, listening on `listen`.
fn plant_node_on(
    hosts: &TwoHosts,
    sets: &[String],
    run_id: &str,
    out: &Path,
    listen: &str,
) -> Child {
    let base = config("ex1_mann_n4.toml");
    let mut args = with_sets(vec!["plant-node", base.to_str().unwrap()], sets);
    args.extend([
        "--run-id",
        run_id,
        "--listen",
        listen,
        "--out",
        out.to_str().unwrap(),
    ]);
    hosts
        .mannhil(&hosts.a, &args)
        .spawn()
        .expect("plant-node starts")
}

/// Starts the controller on host B, connecting to A over TCP.
fn start_controller(hosts: &TwoHosts, sets: &[String], run_id: &str, out: &Path) -> Child {
    start_controller_to(hosts, sets, run_id, out, &on_a(hosts, "tcp"))
}

/// Starts the controller on host B, connecting to `endpoint`.
fn start_controller_to(
    hosts: &TwoHosts,
    sets: &[String],
    run_id: &str,
    out: &Path,
    endpoint: &str,
) -> Child {
    let connect = format!("run.zenoh.connect=[\"{endpoint}\"]");
    let base = config("ex1_mann_n4.toml");
    let mut args = with_sets(vec!["run", base.to_str().unwrap()], sets);
    args.extend(["--set", &connect, "--plant", "remote", "--run-id", run_id]);
    args.extend(["--no-report", "--out", out.to_str().unwrap()]);
    hosts.mannhil(&hosts.b, &args).spawn().expect("run starts")
}

/// Runs the controller on host B and waits for it.
fn controller(hosts: &TwoHosts, sets: &[String], run_id: &str, out: &Path) -> std::process::Output {
    wait_bounded(start_controller(hosts, sets, run_id, out), LIMIT)
}

#[test]
#[file_serial(rt)]
fn lockstep_across_namespaces_equals_simulate_byte_for_byte() {
    let Some(hosts) = two_hosts_or_skip(1) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (a, b, sim) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("sim"),
    );
    let sets = common("lockstep", 5.0);
    let node = plant_node(&hosts, &sets, "5eed01", &a);
    let out = controller(&hosts, &sets, "5eed01", &b);
    let node = wait_bounded(node, LIMIT);
    assert!(out.status.success(), "controller: {:?}", text(&out));
    assert!(node.status.success(), "plant-node: {:?}", text(&node));
    let base = config("ex1_mann_n4.toml");
    let offline = run(
        &[
            "simulate",
            base.to_str().unwrap(),
            "--set",
            "run.duration_s=5",
            "--no-report",
            "--out",
            sim.to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(offline.status.success(), "{:?}", text(&offline));
    let ours = std::fs::read(b.join("trajectory.csv")).unwrap();
    let reference = std::fs::read(sim.join("trajectory.csv")).unwrap();
    assert_eq!(ours.len(), reference.len(), "trajectory lengths differ");
    assert!(
        ours == reference,
        "the Zenoh lockstep run differs from simulate"
    );
    let report = read_json(&b.join("report.json"));
    assert_eq!(report["transport"]["kind"], "zenoh");
    assert_eq!(report["complete"], true);
}

#[test]
#[file_serial(rt)]
fn realtime_at_1khz_across_namespaces_with_a_clock_offset_near_zero() {
    let Some(hosts) = two_hosts_or_skip(2) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let sets = common("realtime", 5.0);
    let node = plant_node(&hosts, &sets, "5eed02", &a);
    let out = controller(&hosts, &sets, "5eed02", &b);
    let node = wait_bounded(node, LIMIT);
    assert!(
        node.status.code().is_some(),
        "plant-node: {:?}",
        text(&node)
    );
    let report = read_json(&b.join("report.json"));
    assert_eq!(report["complete"], true, "{:?}", text(&out));
    // The publishers drop a state rather than queue it late (Zenoh's
    // congestion control `Drop`), which two cores shared with two spinners
    // provoke now and then, and the plant skips ticks whole after a stall of
    // its own: every tick is stepped, skipped or its state counted lost, and
    // every lost state is a miss blamed on the network.
    let plant = read_json(&a.join("plant.json"));
    let skipped = plant["skipped"].as_u64().unwrap();
    let steps = report["steps"].as_u64().unwrap();
    let lost = report["transport"]["state_seq"]["lost"].as_u64().unwrap();
    assert_eq!(steps + skipped + lost, 5000, "{plant} {:?}", text(&out));
    assert!(lost < 500, "{lost} of 5000 states lost");
    let network = report["deadline"]["by_cause"]["network"].as_u64().unwrap();
    assert!(
        network >= lost,
        "{network} network misses for {lost} lost states"
    );
    let offset = &report["transport"]["clock_offset"];
    let (theta, bound) = (
        offset["offset_ns"].as_f64().unwrap(),
        offset["uncertainty_ns"].as_f64().unwrap(),
    );
    let rt = report["latency_ns"]["round_trip"]["p50"].as_u64().unwrap();
    eprintln!(
        "one host, one clock: offset {theta:.0} ns ± {bound:.0} ns over {} exchanges, drift {:.1} ns/s; round trip p50 {rt} ns",
        offset["exchanges"],
        offset["drift_ns_per_s"].as_f64().unwrap()
    );
    // Same CLOCK_MONOTONIC on both sides: the true offset is 0, which the
    // NTP bound must contain, and the bound itself is a network delay.
    assert!(theta.abs() <= bound, "offset {theta} outside ± {bound}");
    assert!(bound < 2e6, "uncertainty {bound} ns");
    assert!(offset["exchanges"].as_u64().unwrap() > 4000);
}

#[test]
#[file_serial(rt)]
fn a_pulled_cable_is_detected_and_the_report_kept() {
    let Some(hosts) = two_hosts_or_skip(3) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let sets = common("realtime", 30.0);
    let node = plant_node(&hosts, &sets, "5eed03", &a);
    let started = Instant::now();
    let child = start_controller(&hosts, &sets, "5eed03", &b);
    // Pull the cable once the loop has run for a while.
    while !b.join("controller.json").exists() && started.elapsed() < Duration::from_secs(6) {
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_secs(2));
    hosts.pull_cable().unwrap();
    let pulled = Instant::now();
    let out = wait_bounded(child, LIMIT);
    let ended_after = pulled.elapsed();
    let node = wait_bounded(node, LIMIT);
    eprintln!("the run ended {ended_after:?} after the cable was pulled");
    assert!(!out.status.success(), "{:?}", text(&out));
    // Nothing on the wire tells a pulled cable from a plant that is late:
    // Zenoh's lease (run.zenoh.lease_ms, 1 s) ends the peer's liveliness, the
    // controller looks every peer timeout (200 ms), then closes within 250 ms.
    assert!(
        ended_after < Duration::from_millis(2_400),
        "took {ended_after:?}"
    );
    let report = read_json(&b.join("report.json"));
    assert_eq!(report["complete"], false);
    let steps = report["steps"].as_u64().unwrap();
    assert!(steps > 1000 && steps < 30_000, "steps {steps}");
    // Every tick due while the link was silent is a miss of the network.
    let d = &report["deadline"];
    let network = d["by_cause"]["network"].as_u64().unwrap();
    assert!(network >= 1_000, "{d}");
    assert!(d["max_streak"].as_u64().unwrap() >= 1_000, "{d}");
    assert!(!node.status.success(), "plant-node: {:?}", text(&node));
}
