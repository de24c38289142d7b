//! The bench across the veth pair: on host A, `mannhil floor-echo` answers
//! the run-path pings of `mannhil bench --floor-peer` and
//! `mannhil plant-node --serve` runs the plant of its `--plant-peer` run;
//! on host B the bench runs the same point over iceoryx2, over Zenoh on
//! loopback and over Zenoh to A, side by side: a floor before each of the
//! three runs and the network's again after the last, so the echo answers
//! four times.

use mannhil_e2e::netns::two_hosts_or_skip;
use mannhil_e2e::{read_json, text, wait_bounded};
use serial_test::file_serial;

use super::LIMIT;

#[test]
#[file_serial(rt)]
fn the_bench_runs_and_floors_the_network_beside_loopback_against_a_node_on_the_other_host() {
    let Some(hosts) = two_hosts_or_skip(7) else {
        return;
    };
    let endpoint = format!("tcp/{}:7450", hosts.addr_a);
    let plant_endpoint = format!("tcp/{}:7447", hosts.addr_a);
    let dir = tempfile::tempdir().unwrap();
    let node_out = dir.path().join("node");
    let base = mannhil_e2e::config("ex1_mann_n4.toml");
    let node = hosts
        .mannhil(
            &hosts.a,
            &[
                "plant-node",
                base.to_str().unwrap(),
                "--set",
                "run.transport=zenoh",
                "--serve",
                "--runs",
                "1",
                "--listen",
                &plant_endpoint,
                "--out",
                node_out.to_str().unwrap(),
            ],
        )
        .spawn()
        .expect("plant-node --serve starts");
    let echo = hosts
        .mannhil(
            &hosts.a,
            &[
                "floor-echo",
                "--listen",
                &endpoint,
                "--core",
                "0",
                "--rounds",
                "4",
            ],
        )
        .spawn()
        .expect("floor-echo starts");
    let out = dir.path().join("bench");
    let args = [
        "bench",
        "--rates",
        "1k",
        "--duration",
        "2",
        "--floor-iterations",
        "2000",
        "--zenoh",
        "--floor-peer",
        &endpoint,
        "--plant-peer",
        &plant_endpoint,
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ];
    let bench = wait_bounded(hosts.mannhil(&hosts.b, &args).spawn().unwrap(), LIMIT);
    let (stdout, stderr) = text(&bench);
    eprintln!("bench:\n{stdout}\n{stderr}");
    let echo = wait_bounded(echo, LIMIT);
    let node = wait_bounded(node, LIMIT);
    assert!(bench.status.success(), "bench: {stdout}\n{stderr}");
    assert!(echo.status.success(), "floor-echo: {:?}", text(&echo));
    assert!(node.status.success(), "plant-node: {:?}", text(&node));
    assert!(
        stdout.contains("floor zenoh_peer_run_path paced 1000 Hz"),
        "{stdout}"
    );
    let json = read_json(&out.join("bench.json"));
    let floor = &json["groups"][0]["floor"];
    let p50 = |f: &serde_json::Value| f["round_trip"]["p50"].as_u64().unwrap();
    // A run-path floor comes in repeats; its first stands for it here.
    let first = |f: &str| floor[f].get("repeats").map_or(&floor[f], |r| &r[0]);
    for f in ["iceoryx2", "udp", "paced", "zenoh", "zenoh_peer"] {
        let row = first(f);
        eprintln!(
            "floor {:<22} p50 {:>8} ns  p99 {:>8} ns over {} round trips",
            row["transport"].as_str().unwrap(),
            p50(row),
            row["round_trip"]["p99"],
            row["iterations"]
        );
    }
    assert_eq!(first("zenoh_peer")["iterations"], 1000, "{floor}");
    // A veth hop adds to loopback; both are Zenoh's blocking wake-ups mostly.
    assert!(p50(first("zenoh_peer")) > p50(first("paced")), "{floor}");
    served_run_checks(&json, &node_out);
}

/// The `zenoh-peer` row ran against A's plant: complete, every tick there
/// (the node's plant.json under the run's id), its legs slower than the
/// shared-memory run's.
fn served_run_checks(json: &serde_json::Value, node_out: &std::path::Path) {
    let rows: Vec<&serde_json::Value> = json["groups"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|g| g["rows"].as_array().unwrap())
        .collect();
    let plants: Vec<&str> = rows.iter().map(|r| r["plant"].as_str().unwrap()).collect();
    assert_eq!(plants, ["builtin", "zenoh", "zenoh-peer"], "{json}");
    let peer = rows[2];
    assert_eq!(peer["complete"], true, "{peer}");
    assert_eq!(
        peer["floor_after"]["repeats"][0]["transport"], "zenoh_peer_run_path",
        "{peer}"
    );
    let runs: Vec<_> = std::fs::read_dir(node_out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    assert_eq!(runs.len(), 1, "one served run: {runs:?}");
    let plant = read_json(&runs[0].join("plant.json"));
    assert_eq!(plant["ending"], "complete", "{plant}");
    assert_eq!(plant["ticks"], 2000, "{plant}");
    let steps = peer["steps"].as_u64().unwrap();
    assert!(steps > 1800 && steps <= 2000, "{peer}");
    let rt = |r: &serde_json::Value| r["round_trip"]["p50"].as_u64().unwrap();
    assert!(
        rt(peer) > rt(rows[0]),
        "network {peer} vs shared memory {}",
        rows[0]
    );
}
