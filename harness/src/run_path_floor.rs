//! The floor on the runs' own path: the same iceoryx2 services a run opens
//! (the SDK's plant and controller endpoints: the step QoS, [`StateMsg`] and
//! [`ControlMsg`] under a [`StepHeader`]), the same pacing (the plant side
//! sleeps until `spin` before each tick and spins to it, the controller side
//! sleeps until `spin` before the next tick it expects and then polls), the
//! same cores, with no plant step and no controller compute between them.
//! A run's round trip is this (both one-way legs) plus its compute; the
//! bench divides by the sum. Over Zenoh ([`FloorTransport::ZenohLoopback`])
//! the two sides are Zenoh sessions on loopback TCP and wait as a run over
//! Zenoh does: blocking on Zenoh's channel. Both sides first exchange a hello
//! and its acknowledgement, as a run does, so that no step goes out before
//! the other side subscribed.

use std::sync::{Arc, Barrier};
use std::thread;

use hdrhistogram::Histogram;

use crate::clock::{now_ns, sleep_until_then_spin};
use crate::floor::{FloorConfig, FloorError};
use crate::realtime::pin_to_core;
use crate::transport::wire::{FLAG_END, Hello, HelloAck};
use crate::transport::zenoh::ZenohSettings;
use crate::transport::{ControllerEndpoint, PlantEndpoint, RunId, Transport, WaitMode};

/// The path the floor runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloorTransport {
    /// iceoryx2 shared memory, as runs on one host.
    Iceoryx2,
    /// Zenoh over TCP on 127.0.0.1 (a free port), as `run.transport = "zenoh"`.
    ZenohLoopback,
}

impl FloorTransport {
    /// `iceoryx2` or `zenoh`.
    pub fn name(self) -> &'static str {
        match self {
            FloorTransport::Iceoryx2 => "iceoryx2",
            FloorTransport::ZenohLoopback => "zenoh",
        }
    }

    /// The controller's and the plant's transport.
    fn sides(self) -> Result<(Transport, Transport), FloorError> {
        match self {
            FloorTransport::Iceoryx2 => Ok((Transport::Iceoryx2, Transport::Iceoryx2)),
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
                Ok((Transport::Zenoh(listen), Transport::Zenoh(connect)))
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

/// The transport's share of a run's round trip, ns: from the state's
/// publication to the control's receipt on the plant side, less the echo's
/// turnaround timed as a run times its compute (state received → control
/// published), since a run's ratio adds its compute to this floor. One every
/// `cfg.period_ns` (which must be > 0), the waits sleeping until `spin_ns`
/// before each tick, over `transport`.
pub fn run_path_ping_pong(
    cfg: &FloorConfig,
    spin_ns: u64,
    transport: FloorTransport,
) -> Result<Histogram<u64>, FloorError> {
    let run_id = RunId::generate();
    let ready = Arc::new(Barrier::new(2));
    let (period, spin) = (cfg.period_ns.max(1), spin_ns);
    let (controller_side, plant_side) = transport.sides()?;
    let echo = {
        let (ready, cfg) = (ready.clone(), *cfg);
        thread::spawn(move || {
            let pinned = pin_to_core(cfg.core_b);
            let endpoint = ControllerEndpoint::builder(run_id)
                .transport(controller_side)
                .open_or_create();
            ready.wait();
            pinned?;
            let what = format!("the {} controller endpoint", transport.name());
            let mut endpoint = endpoint.map_err(|e| setup(&what)(e.into()))?;
            match endpoint.wait_hello(HANDSHAKE) {
                Ok(Some(_)) => {}
                Ok(None) => return Err(FloorError::Timeout(0)),
                Err(e) => return Err(setup("hello")(e.into())),
            }
            endpoint
                .send_hello_ack(&HelloAck::default())
                .map_err(|e| setup("hello ack")(e.into()))?;
            echo_states(&mut endpoint, period, spin)
        })
    };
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
    echo.join().map_err(|_| FloorError::EchoPanicked)??;
    measured
}

/// The plant side: publishes a state per tick and waits for its control.
fn ping(
    endpoint: &mut PlantEndpoint,
    cfg: &FloorConfig,
    period: u64,
    spin: u64,
) -> Result<Histogram<u64>, FloorError> {
    let mut hist = Histogram::<u64>::new_with_bounds(1, MAX_RECORDED_NS, 3)
        .expect("1 ns ..= 60 s at 3 significant digits is a valid histogram");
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
        if round >= cfg.warmup {
            let both_ways = (received - published.publish_ns).saturating_sub(turnaround);
            hist.saturating_record(both_ways.max(1));
        }
    }
    Ok(hist)
}

/// The controller side: answers every state at once, until the END.
fn echo_states(
    endpoint: &mut ControllerEndpoint,
    period: u64,
    spin: u64,
) -> Result<(), FloorError> {
    let mut next_tick: Option<u64> = None;
    let mut last_heard = now_ns();
    loop {
        if let Some(t) = next_tick {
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
            let hist = run_path_ping_pong(&cfg, cfg.period_ns, transport).unwrap();
            assert_eq!(hist.len(), cfg.iterations as u64, "one round trip per tick");
            println!(
                "run-path floor over {} at 1 kHz, both one-way legs ns: p50 {} p99 {} p99.9 {} max {}",
                transport.name(),
                hist.value_at_quantile(0.5),
                hist.value_at_quantile(0.99),
                hist.value_at_quantile(0.999),
                hist.max()
            );
        }
    }
}
