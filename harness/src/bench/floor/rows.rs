//! The transport's floor beside the sweep: a bare iceoryx2 ping-pong of the
//! state message's size between the run's cores back to back, UDP loopback
//! for contrast, and the floor the ratios divide by: the runs' own path
//! (their services, messages, pacing and waits) with nothing computed
//! ([`run_path_ping_pong`]), in short repeats ([`RepeatedFloor`]).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::choice::{FLOOR_REPEAT_S, FLOOR_REPEATS, RepeatedFloor};
use crate::bench::floor::ping_pong::{FloorConfig, FloorError, iceoryx2_ping_pong, udp_ping_pong};
use crate::bench::floor::run_path::{FloorTransport, run_path_ping_pong};
use crate::config::{ScenarioConfig, TransportKind};
use crate::run::{LatencySummary, PlantChoice};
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
    /// One round trip every this many ns, as the runs at that rate; 0 = back to back.
    pub period_ns: u64,
    /// Round trips run (after the warm-up).
    pub iterations: usize,
    /// Round-trip times, ns; of a paced floor only those back before the
    /// next tick was due, as a run records only its on-time ticks.
    pub round_trip: LatencySummary,
    /// A paced floor's round trips back after the next tick was due (left
    /// out of `round_trip`, as a run's missed ticks are left out of its rows).
    #[serde(default)]
    pub late: u64,
}

/// Both floors, measured one after the other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorPair {
    /// When, in seconds since the bench started.
    pub measured_at_s: f64,
    /// The iceoryx2 ping-pong, round trips back to back.
    pub iceoryx2: FloorRow,
    /// The runs' own path paced at their rate and waiting as they wait (the
    /// step services, `StateMsg`/`ControlMsg` under a `StepHeader`, sleep
    /// until `spin_ns` before each tick, then spin): its round trips less
    /// the echo's turnaround, i.e. both one-way legs, in short repeats: the
    /// floor the ratios divide by (its quietest repeat, before or after).
    pub paced: RepeatedFloor,
    /// How long before each tick the paced floor's waits stop sleeping and
    /// spin, ns (the runs' `run.spin_us`; the period: spin throughout).
    #[serde(default)]
    pub spin_ns: u64,
    /// The UDP loopback ping-pong.
    pub udp: FloorRow,
    /// The runs' own path over Zenoh on loopback TCP, paced and waiting as
    /// the paced floor (measured when the bench runs over Zenoh too): the
    /// floor of the Zenoh rows' ratios.
    #[serde(default)]
    pub zenoh: Option<RepeatedFloor>,
    /// The same path over Zenoh to a `mannhil floor-echo` on another host
    /// (`mannhil bench --floor-peer`): the network's floor.
    #[serde(default)]
    pub zenoh_peer: Option<RepeatedFloor>,
}

impl FloorPair {
    /// The floor of `path` ([`path_of`] a run), the iceoryx2 one when that
    /// path was not measured.
    pub fn of_path(&self, path: &FloorTransport) -> &RepeatedFloor {
        let row = match path {
            FloorTransport::Iceoryx2 => None,
            FloorTransport::ZenohLoopback => self.zenoh.as_ref(),
            FloorTransport::ZenohPeer(_) => self.zenoh_peer.as_ref(),
        };
        row.unwrap_or(&self.paced)
    }

    /// The two back-to-back floors, in table order.
    pub fn back_to_back(&self) -> [&FloorRow; 2] {
        [&self.iceoryx2, &self.udp]
    }

    /// The run-path floors measured, in table order.
    pub fn paths(&self) -> impl Iterator<Item = &RepeatedFloor> {
        [
            Some(&self.paced),
            self.zenoh.as_ref(),
            self.zenoh_peer.as_ref(),
        ]
        .into_iter()
        .flatten()
    }
}

/// One repeat's setup: one round trip per period of `rate_hz` for
/// `paced_s` (at most [`FLOOR_REPEAT_S`]) between `cores`.
fn paced_config(cores: (usize, usize), rate_hz: f64, paced_s: f64) -> FloorConfig {
    FloorConfig {
        payload_bytes: state_payload_bytes(),
        iterations: ((rate_hz * paced_s.min(FLOOR_REPEAT_S)) as usize).max(100),
        warmup: 100,
        core_a: cores.0,
        core_b: cores.1,
        period_ns: (1e9 / rate_hz).round() as u64,
    }
}

fn floor_row(
    transport: &str,
    cfg: &FloorConfig,
    h: &hdrhistogram::Histogram<u64>,
    late: u64,
) -> FloorRow {
    FloorRow {
        transport: transport.into(),
        payload_bytes: cfg.payload_bytes,
        period_ns: cfg.period_ns,
        iterations: cfg.iterations,
        round_trip: LatencySummary::of(h),
        late,
    }
}

/// The path a run of `config` takes, as a floor measures it: iceoryx2, or
/// Zenoh on loopback, or (to a remote plant, with a floor `peer`) Zenoh
/// to the peer's `mannhil floor-echo`.
pub fn path_of(config: &ScenarioConfig, peer: Option<&str>) -> FloorTransport {
    let remote = PlantChoice::of(config) == PlantChoice::Remote;
    match (config.run.transport, peer) {
        (TransportKind::Iceoryx2, _) => FloorTransport::Iceoryx2,
        (TransportKind::Zenoh, Some(peer)) if remote => FloorTransport::ZenohPeer(peer.into()),
        (TransportKind::Zenoh, _) => FloorTransport::ZenohLoopback,
    }
}

/// The paced floor of one `path` alone (the one right after a run), in
/// [`FLOOR_REPEATS`] repeats of at most [`FLOOR_REPEAT_S`] each (one over
/// Zenoh to another host).
pub fn measure_path_floor(
    cores: (usize, usize),
    (rate_hz, spin_ns): (f64, u64),
    paced_s: f64,
    path: &FloorTransport,
) -> Result<RepeatedFloor, FloorError> {
    let paced = paced_config(cores, rate_hz, paced_s);
    // A `mannhil floor-echo` on another host takes each repeat as a session
    // of its own and misses the first ping of one that follows at once, so
    // the network's floor is measured once.
    let count = match path {
        FloorTransport::ZenohPeer(_) => 1,
        _ => FLOOR_REPEATS,
    };
    let repeats = (0..count)
        .map(|_| {
            let floor = run_path_ping_pong(&paced, spin_ns, path)?;
            Ok(floor_row(
                path.row_name(),
                &paced,
                &floor.on_time,
                floor.late,
            ))
        })
        .collect::<Result<_, FloorError>>()?;
    Ok(RepeatedFloor { repeats })
}

/// Measures the floors between `cores`: iceoryx2 and UDP with `iterations`
/// round trips back to back, and the runs' path paced at `rate_hz`, spinning
/// `spin_ns` before each tick, in repeats of `paced_s` seconds (at most
/// [`FLOOR_REPEAT_S`]); with `zenoh`, that path over Zenoh too; with
/// `peer`, over Zenoh to the `mannhil floor-echo` there.
pub fn measure_floor(
    iterations: usize,
    cores: (usize, usize),
    (rate_hz, spin_ns): (f64, u64),
    (paced_s, zenoh): (f64, bool),
    peer: Option<&str>,
    started: Instant,
) -> Result<FloorPair, FloorError> {
    let back_to_back = FloorConfig {
        payload_bytes: state_payload_bytes(),
        iterations,
        warmup: (iterations / 20).max(100),
        core_a: cores.0,
        core_b: cores.1,
        period_ns: 0,
    };
    let measured_at_s = started.elapsed().as_secs_f64();
    let iox = iceoryx2_ping_pong(&back_to_back)?;
    let udp = udp_ping_pong(&back_to_back)?;
    let paced =
        |path: FloorTransport| measure_path_floor(cores, (rate_hz, spin_ns), paced_s, &path);
    Ok(FloorPair {
        measured_at_s,
        iceoryx2: floor_row("iceoryx2", &back_to_back, &iox, 0),
        udp: floor_row("udp", &back_to_back, &udp, 0),
        paced: paced(FloorTransport::Iceoryx2)?,
        zenoh: zenoh
            .then(|| paced(FloorTransport::ZenohLoopback))
            .transpose()?,
        zenoh_peer: peer
            .map(|p| paced(FloorTransport::ZenohPeer(p.into())))
            .transpose()?,
        spin_ns,
    })
}
