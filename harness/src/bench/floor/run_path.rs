//! The floor on the runs' own path: the same iceoryx2 services a run opens,
//! through the SDK's plant and controller endpoints (the step QoS,
//! [`StateMsg`](crate::transport::wire::StateMsg) and
//! [`ControlMsg`](crate::transport::wire::ControlMsg) under a
//! [`StepHeader`](crate::transport::StepHeader)). It paces as a run does: the
//! plant side sleeps until `spin` before each tick and spins to it, the
//! controller side sleeps until `spin` before the tick it expects and then
//! polls. It uses the same cores, with no plant step and no controller
//! compute between them.
//! It measures both one-way legs of each round trip (less the echo's
//! turnaround), the span a run records as its `transport_legs` row; the
//! bench divides the one by the other. Over Zenoh ([`FloorTransport::ZenohLoopback`])
//! the two sides are Zenoh sessions on loopback TCP and wait as a run over
//! Zenoh does: blocking on Zenoh's channel. Both sides first exchange a hello
//! and its acknowledgement, as a run does, so that no step goes out before
//! the other side subscribed. Between two hosts ([`FloorTransport::ZenohPeer`])
//! the echo is `mannhil floor-echo` on the other host ([`serve_floor_echo`]).

use std::sync::{Arc, Barrier};
use std::thread;

use hdrhistogram::Histogram;

use crate::bench::floor::ping_pong::{FloorConfig, FloorError};
use crate::clock::{now_ns, sleep_until_then_spin};
use crate::realtime::pin_to_core;
use crate::transport::wire::{FLAG_END, Hello, HelloAck};
use crate::transport::zenoh::ZenohSettings;
use crate::transport::{ControllerEndpoint, PlantEndpoint, RunId, Transport, WaitMode};

/// The path the floor runs on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FloorTransport {
    /// iceoryx2 shared memory, as runs on one host.
    Iceoryx2,
    /// Zenoh over TCP on 127.0.0.1 (a free port), as `run.transport = "zenoh"`.
    ZenohLoopback,
    /// Zenoh to a `mannhil floor-echo` listening at this endpoint (another
    /// host, or a network namespace): the network's floor.
    ZenohPeer(String),
}

/// The key space a floor echo answers on ([`serve_floor_echo`]); one bench
/// at a time per echo.
pub const FLOOR_ECHO_RUN_ID: RunId = RunId(0x00f1_00e0_c0de_0001);

impl FloorTransport {
    /// `iceoryx2`, `zenoh` or `zenoh_peer`.
    pub fn name(&self) -> &'static str {
        match self {
            FloorTransport::Iceoryx2 => "iceoryx2",
            FloorTransport::ZenohLoopback => "zenoh",
            FloorTransport::ZenohPeer(_) => "zenoh_peer",
        }
    }

    /// The name of its floor row in the bench: `run_path`,
    /// `zenoh_run_path` or `zenoh_peer_run_path`.
    pub fn row_name(&self) -> &'static str {
        match self {
            FloorTransport::Iceoryx2 => "run_path",
            FloorTransport::ZenohLoopback => "zenoh_run_path",
            FloorTransport::ZenohPeer(_) => "zenoh_peer_run_path",
        }
    }

    /// The controller's transport (none: the echo runs elsewhere) and the
    /// plant's.
    fn sides(&self) -> Result<(Option<Transport>, Transport), FloorError> {
        match self {
            FloorTransport::Iceoryx2 => Ok((Some(Transport::Iceoryx2), Transport::Iceoryx2)),
            FloorTransport::ZenohPeer(endpoint) => {
                let connect = ZenohSettings {
                    connect: vec![endpoint.clone()],
                    ..ZenohSettings::default()
                };
                Ok((None, Transport::Zenoh(connect)))
            }
            FloorTransport::ZenohLoopback => {
                let port = std::net::TcpListener::bind("127.0.0.1:0")?
                    .local_addr()?
                    .port();
                let endpoint = vec![format!("tcp/127.0.0.1:{port}")];
                let listen = ZenohSettings {
                    listen: endpoint.clone(),
                    ..ZenohSettings::default()
                };
                let connect = ZenohSettings {
                    connect: endpoint,
                    ..ZenohSettings::default()
                };
                Ok((Some(Transport::Zenoh(listen)), Transport::Zenoh(connect)))
            }
        }
    }
}

/// A state that gets no control within this time ends the measurement.
const REPLY_TIMEOUT_NS: u64 = 1_000_000_000;
/// How long each side waits for the other's hello.
const HANDSHAKE: std::time::Duration = std::time::Duration::from_secs(10);
/// Largest round trip the histogram resolves; longer ones are clamped to it.
const MAX_RECORDED_NS: u64 = 60_000_000_000;

fn setup(what: &str) -> impl FnOnce(anyhow::Error) -> FloorError + '_ {
    move |e| FloorError::Iceoryx2(format!("{what}: {e:#}"))
}

/// A run-path floor's round trips: those back within their period, as a
/// run records only its on-time ticks' round trips, and how many were not.
#[derive(Debug)]
pub struct PathFloor {
    /// Both one-way legs of every round trip back before the next tick was due, ns.
    pub on_time: Histogram<u64>,
    /// Round trips back after the next tick was due (a run counts those ticks
    /// as missed, and leaves them out of its `transport_legs` row).
    pub late: u64,
}

/// The transport's share of a run's round trip, ns: from the state's
/// publication to the control's receipt on the plant side, less the echo's
/// turnaround (state received → control published), as a run's
/// `transport_legs` row is its round trip less its turnaround. One every
/// `cfg.period_ns` (which must be > 0), the waits sleeping until `spin_ns`
/// before each tick, over `transport`.
pub fn run_path_ping_pong(
    cfg: &FloorConfig,
    spin_ns: u64,
    transport: &FloorTransport,
) -> Result<PathFloor, FloorError> {
    let (controller_side, plant_side) = transport.sides()?;
    let run_id = match controller_side {
        Some(_) => RunId::generate(),
        None => FLOOR_ECHO_RUN_ID,
    };
    let ready = Arc::new(Barrier::new(1 + usize::from(controller_side.is_some())));
    let (period, spin) = (cfg.period_ns.max(1), spin_ns);
    let echo = controller_side.map(|side| {
        let (ready, cfg, name) = (ready.clone(), *cfg, transport.name());
        thread::spawn(move || answer_pings(side, run_id, &cfg, name, &ready, (period, spin)))
    });
    let pinned = pin_to_core(cfg.core_a);
    let endpoint = PlantEndpoint::builder(run_id)
        .transport(plant_side)
        .open_or_create();
    ready.wait();
    let measured = pinned.map_err(FloorError::from).and_then(|()| {
        let what = format!("the {} plant endpoint", transport.name());
        let mut endpoint = endpoint.map_err(|e| setup(&what)(e.into()))?;
        endpoint
            .send_hello(&Hello::default())
            .map_err(|e| setup("hello")(e.into()))?;
        match endpoint.wait_hello_ack(HANDSHAKE) {
            Ok(Some(_)) => {}
            Ok(None) => return Err(FloorError::Timeout(0)),
            Err(e) => return Err(setup("hello ack")(e.into())),
        }
        let hist = ping(&mut endpoint, cfg, period, spin);
        let end = endpoint.publish_state(|h, _| h.flags = FLAG_END);
        let hist = hist?;
        end.map_err(|e| setup("END")(e.into()))?;
        Ok(hist)
    });
    if let Some(echo) = echo {
        echo.join().map_err(|_| FloorError::EchoPanicked)??;
    }
    measured
}

/// The echo's thread: pins itself to `cfg.core_b`, opens the controller
/// endpoint of `run_id` on `side`, answers the hello and then every state,
/// paced as a run's controller (`pacing`: period and spin, ns).
fn answer_pings(
    side: Transport,
    run_id: RunId,
    cfg: &FloorConfig,
    name: &str,
    ready: &Barrier,
    pacing: (u64, u64),
) -> Result<(), FloorError> {
    let pinned = pin_to_core(cfg.core_b);
    let endpoint = ControllerEndpoint::builder(run_id)
        .transport(side)
        .open_or_create();
    ready.wait();
    pinned?;
    let what = format!("the {name} controller endpoint");
    let mut endpoint = endpoint.map_err(|e| setup(&what)(e.into()))?;
    match endpoint.wait_hello(HANDSHAKE) {
        Ok(Some(_)) => {}
        Ok(None) => return Err(FloorError::Timeout(0)),
        Err(e) => return Err(setup("hello")(e.into())),
    }
    endpoint
        .send_hello_ack(&HelloAck::default())
        .map_err(|e| setup("hello ack")(e.into()))?;
    echo_states(&mut endpoint, Some(pacing))
}

/// `mannhil floor-echo`: answers the floor pings of benches on other hosts
/// ([`FloorTransport::ZenohPeer`]) over Zenoh, listening at `listen`, one
/// bench at a time, until `stop` or `rounds` measurements; returns how many
/// it answered. It does not pace itself (its clock is not the bench's): it
/// blocks on Zenoh's channel, as a run over Zenoh does.
pub fn serve_floor_echo(
    listen: &str,
    rounds: Option<u64>,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<u64, FloorError> {
    let settings = ZenohSettings {
        listen: vec![listen.to_owned()],
        ..ZenohSettings::default()
    };
    let mut endpoint = ControllerEndpoint::builder(FLOOR_ECHO_RUN_ID)
        .transport(Transport::Zenoh(settings))
        .open_or_create()
        .map_err(|e| setup("the floor echo's endpoint")(e.into()))?;
    let mut answered = 0;
    while rounds.is_none_or(|r| answered < r) && !stop.load(std::sync::atomic::Ordering::Relaxed) {
        match endpoint.wait_hello(std::time::Duration::from_millis(200)) {
            Ok(Some(_)) => {}
            Ok(None) => continue,
            Err(e) => return Err(setup("hello")(e.into())),
        }
        endpoint
            .send_hello_ack(&HelloAck::default())
            .map_err(|e| setup("hello ack")(e.into()))?;
        echo_states(&mut endpoint, None)?;
        // The bench sent its hello again until it saw the ack: drop the
        // repeats, long delivered by its END, before waiting for the next.
        while let Ok(Some(_)) = endpoint.wait_hello(std::time::Duration::ZERO) {}
        answered += 1;
    }
    Ok(answered)
}

/// The plant side: publishes a state per tick and waits for its control.
fn ping(
    endpoint: &mut PlantEndpoint,
    cfg: &FloorConfig,
    period: u64,
    spin: u64,
) -> Result<PathFloor, FloorError> {
    let mut hist = Histogram::<u64>::new_with_bounds(1, MAX_RECORDED_NS, 3)
        .expect("1 ns ..= 60 s at 3 significant digits is a valid histogram");
    let mut late = 0;
    let first = now_ns() + 2 * period.max(1_000_000);
    for round in 0..cfg.warmup + cfg.iterations {
        let tick_ns = first + round as u64 * period;
        sleep_until_then_spin(tick_ns, spin);
        let published = endpoint
            .publish_state(|h, m| {
                h.tick = round as u64;
                h.tick_time_ns = tick_ns;
                m.n = 3;
                m.m = 1;
            })
            .map_err(|e| setup("publish state")(e.into()))?;
        let (received, turnaround) = loop {
            let got = match endpoint.wait_mode() {
                WaitMode::Poll => endpoint.try_receive_control(),
                WaitMode::Event => endpoint.wait_control(published.publish_ns + REPLY_TIMEOUT_NS),
            }
            .map_err(|e| setup("receive control")(e.into()))?;
            let now = now_ns();
            if let Some((_, c)) = got
                && c.state_seq == published.seq
            {
                break (now, c.control_publish_ns.saturating_sub(c.state_receive_ns));
            }
            if now - published.publish_ns > REPLY_TIMEOUT_NS {
                return Err(FloorError::Timeout(round));
            }
            core::hint::spin_loop();
        };
        if round < cfg.warmup {
            continue;
        }
        if received < tick_ns + period {
            let both_ways = (received - published.publish_ns).saturating_sub(turnaround);
            hist.saturating_record(both_ways.max(1));
        } else {
            late += 1;
        }
    }
    Ok(PathFloor {
        on_time: hist,
        late,
    })
}

/// The controller side: answers every state at once, until the END; with
/// `pacing` (period, spin, on the plant's clock, which is this one) it sleeps
/// until `spin` before the next tick first, as a run's controller does.
fn echo_states(
    endpoint: &mut ControllerEndpoint,
    pacing: Option<(u64, u64)>,
) -> Result<(), FloorError> {
    let period = pacing.map_or(0, |(period, _)| period);
    let mut next_tick: Option<u64> = None;
    let mut last_heard = now_ns();
    loop {
        if let (Some(t), Some((_, spin))) = (next_tick, pacing) {
            let wake = t.saturating_sub(spin);
            if now_ns() < wake {
                sleep_until_then_spin(wake, 0);
            }
        }
        let got = match endpoint.wait_mode() {
            WaitMode::Poll => endpoint.try_receive_state(),
            WaitMode::Event => endpoint.wait_state(now_ns() + REPLY_TIMEOUT_NS),
        }
        .map_err(|e| setup("receive state")(e.into()))?;
        let now = now_ns();
        let Some((hdr, _)) = got else {
            if now - last_heard > REPLY_TIMEOUT_NS + 3 * period {
                return Err(FloorError::Timeout(0));
            }
            core::hint::spin_loop();
            continue;
        };
        last_heard = now;
        if hdr.is_end() {
            return Ok(());
        }
        next_tick = Some(hdr.tick_time_ns + period);
        endpoint
            .publish_control(|_, c| {
                c.state_seq = hdr.seq;
                c.state_publish_ns = hdr.publish_ns;
                c.state_receive_ns = now;
                c.n = 3;
                c.m = 1;
            })
            .map_err(|e| setup("publish control")(e.into()))?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serial_test::file_serial;

    #[test]
    #[file_serial(rt)]
    fn print_the_run_path_floor_at_1_khz() {
        let cfg = FloorConfig {
            iterations: 2_000,
            warmup: 100,
            period_ns: 1_000_000,
            ..FloorConfig::default()
        };
        for transport in [FloorTransport::Iceoryx2, FloorTransport::ZenohLoopback] {
            let floor = run_path_ping_pong(&cfg, cfg.period_ns, &transport).unwrap();
            let hist = &floor.on_time;
            let ticks = hist.len() + floor.late;
            assert_eq!(ticks, cfg.iterations as u64, "one round trip per tick");
            assert!(hist.max() < cfg.period_ns, "on time: within the period");
            println!(
                "run-path floor over {} at 1 kHz, both one-way legs ns: p50 {} p99 {} p99.9 {} max {}, {} late",
                transport.name(),
                hist.value_at_quantile(0.5),
                hist.value_at_quantile(0.99),
                hist.value_at_quantile(0.999),
                hist.max(),
                floor.late
            );
        }
    }
}
