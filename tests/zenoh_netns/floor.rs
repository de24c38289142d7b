//! The network's own floor: `mannhil floor-echo` on host A answers the
//! run-path pings of `mannhil bench --floor-peer` on host B across the veth
//! pair, beside the loopback floors and runs the bench measures on B: a
//! floor before each of its two runs, so the echo answers twice.

use mannhil_e2e::netns::two_hosts_or_skip;
use mannhil_e2e::{read_json, text, wait_bounded};
use serial_test::file_serial;

use super::LIMIT;

#[test]
#[file_serial(rt)]
fn the_bench_measures_the_network_floor_against_an_echo_on_the_other_host() {
    let Some(hosts) = two_hosts_or_skip(7) else {
        return;
    };
    let endpoint = format!("tcp/{}:7450", hosts.addr_a);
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
                "2",
            ],
        )
        .spawn()
        .expect("floor-echo starts");
    let dir = tempfile::tempdir().unwrap();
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
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ];
    let bench = wait_bounded(hosts.mannhil(&hosts.b, &args).spawn().unwrap(), LIMIT);
    let echo = wait_bounded(echo, LIMIT);
    let (stdout, stderr) = text(&bench);
    assert!(bench.status.success(), "bench: {stdout}\n{stderr}");
    assert!(echo.status.success(), "floor-echo: {:?}", text(&echo));
    assert!(
        stdout.contains("floor zenoh_peer_run_path paced 1000 Hz"),
        "{stdout}"
    );
    let json = read_json(&out.join("bench.json"));
    let floor = &json["groups"][0]["floor"];
    let p50 = |f: &serde_json::Value| f["round_trip"]["p50"].as_u64().unwrap();
    for f in ["iceoryx2", "udp", "paced", "zenoh", "zenoh_peer"] {
        let row = &floor[f];
        eprintln!(
            "floor {:<22} p50 {:>8} ns  p99 {:>8} ns over {} round trips",
            row["transport"].as_str().unwrap(),
            p50(row),
            row["round_trip"]["p99"],
            row["iterations"]
        );
    }
    assert_eq!(floor["zenoh_peer"]["iterations"], 2000, "{floor}");
    // A veth hop adds to loopback; both are Zenoh's blocking wake-ups mostly.
    assert!(p50(&floor["zenoh_peer"]) > p50(&floor["paced"]), "{floor}");
}
