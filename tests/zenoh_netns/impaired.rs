//! The path between the hosts impaired by a user-space relay inside host B
//! (this kernel's `tc` has no `netem`): the controller connects to the relay
//! on B's loopback, the relay forwards to the plant node on A. Over TCP it
//! delays every chunk; over UDP it also drops and duplicates datagrams.

use std::net::SocketAddr;
use std::time::Duration;

use mannhil_e2e::netns::{TwoHosts, two_hosts_or_skip};
use mannhil_e2e::relay::{Impairment, Relay};
use mannhil_e2e::{read_json, text, wait_bounded};
use serde_json::Value;
use serial_test::file_serial;

use super::{LIMIT, common, on_a, plant_node_on, start_controller_to};

/// Where the relay listens inside host B.
const RELAY: &str = "127.0.0.1:7448";

/// One 1 kHz real-time run of `seconds` with the plant node listening on
/// `listen` and the controller connecting to `through` (the relay); the
/// controller's report, with the plant node's `plant.json` as its `node`.
fn run_through(hosts: &TwoHosts, tag: &str, seconds: f64, listen: &str, through: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let sets = common("realtime", seconds);
    let node = plant_node_on(hosts, &sets, tag, &a, listen);
    let out = wait_bounded(start_controller_to(hosts, &sets, tag, &b, through), LIMIT);
    let node = wait_bounded(node, LIMIT);
    assert!(
        node.status.code().is_some(),
        "plant-node: {:?}",
        text(&node)
    );
    assert!(
        b.join("report.json").is_file(),
        "no report: {:?}",
        text(&out)
    );
    let mut report = read_json(&b.join("report.json"));
    report["node"] = read_json(&a.join("plant.json"));
    report
}

fn upstream(hosts: &TwoHosts) -> SocketAddr {
    format!("{}:7447", hosts.addr_a).parse().unwrap()
}

fn count(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

#[test]
#[file_serial(rt)]
fn injected_delay_is_attributed_to_the_network() {
    let Some(hosts) = two_hosts_or_skip(4) else {
        return;
    };
    let half_ms = Duration::from_micros(500);
    let through = format!("tcp/{RELAY}");
    let cases = [
        (
            "0.5 ms on the state path",
            (Duration::ZERO, half_ms),
            "5eed04",
        ),
        ("0.5 ms each way", (half_ms, half_ms), "5eed05"),
    ];
    let mut reports = Vec::new();
    for (label, delays, tag) in cases {
        let relay = Relay::tcp(&hosts.b, RELAY.parse().unwrap(), upstream(&hosts), delays);
        let report = run_through(&hosts, tag, 5.0, &on_a(&hosts, "tcp"), &through);
        drop(relay);
        let d = &report["deadline"];
        eprintln!(
            "{label}: round trip p50 {} ns p99 {} ns; misses {} of {} ({}); network {}, unexplained {}; the plant skipped {}",
            report["latency_ns"]["round_trip"]["p50"],
            report["latency_ns"]["round_trip"]["p99"],
            d["misses"],
            report["steps"],
            d["by_cause"],
            d["by_cause"]["network"],
            d["unexplained"],
            report["node"]["skipped"]
        );
        reports.push(report);
    }
    let one_way = &reports[0];
    let rt_p50 = count(&one_way["latency_ns"]["round_trip"]["p50"]);
    assert!(
        (500_000..1_000_000).contains(&rt_p50),
        "0.5 ms on one path: round trip p50 {rt_p50} ns"
    );
    let both = &reports[1];
    let (misses, steps) = (count(&both["deadline"]["misses"]), count(&both["steps"]));
    let network = count(&both["deadline"]["by_cause"]["network"]);
    // Half the ticks stepped is enough to judge the blame; how many states
    // a loaded VM loses or skips on the way is not this test's question.
    assert!(
        steps > 2500 && misses * 10 >= steps * 9,
        "1 ms added to a 1 ms deadline: {misses} misses of {steps}"
    );
    // Ticks the plant skipped (it woke a period late: the host's doing, or
    // the relay's CPU) are the plant's; of the ticks it ran, the network
    // carries the blame.
    let skipped = count(&both["node"]["skipped"]);
    let ran = misses.saturating_sub(skipped);
    assert!(
        network * 10 >= ran * 9,
        "the network is to blame for {network} of the {ran} misses on ticks the plant ran ({skipped} skipped)"
    );
    // A compute the host paused may still be the longest segment now and
    // then; none that no pause explains.
    assert_eq!(
        count(&both["deadline"]["unexplained_by_cause"]["compute_overrun"]),
        0,
        "{}",
        both["deadline"]
    );
}

#[test]
#[file_serial(rt)]
fn datagrams_lost_on_the_way_are_counted_and_blamed_on_the_network() {
    let Some(hosts) = two_hosts_or_skip(5) else {
        return;
    };
    let lossy = Impairment {
        delay: Duration::from_micros(50),
        drop_every: 50,
        duplicate_every: 37,
        clean_for: Duration::from_secs(2),
    };
    let relay = Relay::udp(
        &hosts.b,
        RELAY.parse().unwrap(),
        upstream(&hosts),
        (lossy, lossy),
    );
    let report = run_through(
        &hosts,
        "5eed06",
        6.0,
        &on_a(&hosts, "udp"),
        &format!("udp/{RELAY}"),
    );
    let load = |c: &std::sync::atomic::AtomicU64| c.load(std::sync::atomic::Ordering::Relaxed);
    let dropped = (
        load(&relay.to_plant.dropped),
        load(&relay.to_controller.dropped),
    );
    let doubled = (
        load(&relay.to_plant.duplicated),
        load(&relay.to_controller.duplicated),
    );
    drop(relay);
    eprintln!(
        "the relay dropped {dropped:?} and doubled {doubled:?} datagrams (to plant, to controller)"
    );
    assert!(dropped.0 > 0 && dropped.1 > 0 && doubled.0 > 0 && doubled.1 > 0);
    let states = &report["transport"]["state_seq"];
    let d = &report["deadline"];
    eprintln!(
        "UDP, every 50th datagram dropped and every 37th doubled after 2 s: states {states}; controls lost at the plant {}, discarded there {}; misses {} ({}); complete {}",
        report["transport"]["controls_lost"],
        report["transport"]["controls_discarded"],
        d["misses"],
        d["by_cause"],
        report["complete"]
    );
    let lost_states = count(&states["lost"]);
    let lost_controls = count(&report["transport"]["controls_lost"]);
    assert!(lost_states > 0, "states lost on the way: {states}");
    assert!(lost_controls > 0, "controls lost on the way");
    // Zenoh numbers its own frames and drops repeats and stragglers before
    // they reach us: the doubled datagrams never show as duplicates.
    assert_eq!(count(&states["duplicates"]), 0, "{states}");
    // The plant on the other host counts the controls it threw away (a
    // repeat or a straggler); the controller's report carries its count.
    assert_eq!(
        report["transport"]["controls_discarded"], d["late_discarded"],
        "{}",
        report["transport"]
    );
    let network = count(&d["by_cause"]["network"]);
    assert!(
        network >= lost_states,
        "every lost state is a network miss: {network} < {lost_states}"
    );
}
