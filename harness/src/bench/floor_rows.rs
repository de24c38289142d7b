//! The transport's floor beside the sweep: a bare iceoryx2 ping-pong of the
//! state message's size between the run's cores, and UDP loopback for contrast.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::floor::{FloorConfig, FloorError, iceoryx2_ping_pong, udp_ping_pong};
use crate::run::LatencySummary;
use crate::transport::StateMsg;

/// The payload of the floor's pings: one [`StateMsg`], as the plant publishes.
pub fn state_payload_bytes() -> usize {
    std::mem::size_of::<StateMsg>()
}

/// One floor measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorRow {
    /// `iceoryx2` or `udp`.
    pub transport: String,
    /// Bytes each way.
    pub payload_bytes: usize,
    /// Round trips recorded.
    pub iterations: usize,
    /// Round-trip times, ns.
    pub round_trip: LatencySummary,
}

/// Both floors, measured one after the other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorPair {
    /// When, in seconds since the bench started.
    pub measured_at_s: f64,
    /// The iceoryx2 ping-pong (the floor the ratios divide by).
    pub iceoryx2: FloorRow,
    /// The UDP loopback ping-pong.
    pub udp: FloorRow,
}

/// Measures both floors between `cores` with `iterations` round trips each.
pub fn measure_floor(
    iterations: usize,
    cores: (usize, usize),
    started: Instant,
) -> Result<FloorPair, FloorError> {
    let cfg = FloorConfig {
        payload_bytes: state_payload_bytes(),
        iterations,
        warmup: (iterations / 20).max(100),
        core_a: cores.0,
        core_b: cores.1,
    };
    let measured_at_s = started.elapsed().as_secs_f64();
    let row = |transport: &str, h: &hdrhistogram::Histogram<u64>| FloorRow {
        transport: transport.into(),
        payload_bytes: cfg.payload_bytes,
        iterations,
        round_trip: LatencySummary::of(h),
    };
    let iox = iceoryx2_ping_pong(&cfg)?;
    let udp = udp_ping_pong(&cfg)?;
    Ok(FloorPair {
        measured_at_s,
        iceoryx2: row("iceoryx2", &iox),
        udp: row("udp", &udp),
    })
}
