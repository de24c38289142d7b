//! A complete external plant in Rust on the `mannhil-sdk` crate: the paper's
//! B747 with uncertainty example 1, integrated by the `plant` crate's RK4.
//!
//! ```sh
//! mannhil run configs/ex1_mann_n4.toml --plant external --set run.clock=lockstep
//! # in another shell, with the run id that command prints:
//! cargo run --release --example rust_plant -- --run-id <RUN ID> --clock lockstep --duration-s 50
//! ```
//!
//! It does what docs/protocol.md asks of any plant: clean up dead nodes, open
//! the plant endpoint, offer the run in a `Hello` and wait for the
//! `HelloAck`, then per tick publish the state, wait for its control (until
//! the deadline in realtime, for as long as it takes in lockstep), hold the
//! last control on a miss, integrate one period, and end with an END state.

use std::time::Duration;

use mannhil_sdk::clock::{now_ns, sleep_until_then_spin};
use mannhil_sdk::transport::wire::{
    CLOCK_LOCKSTEP, CLOCK_REALTIME, FLAG_END, Hello, PREV_MISSED, PREV_NONE, PREV_ON_TIME,
    PROTOCOL_VERSION,
};
use mannhil_sdk::transport::{PlantEndpoint, RunId, WaitMode, cleanup_dead_nodes};
use plant::{Command, LinearModel, Plant, Uncertainty};

/// The command line: `--run-id HEX [--clock lockstep|realtime] [--rate-hz F] [--duration-s F]`.
struct Options {
    run_id: RunId,
    realtime: bool,
    rate_hz: f64,
    duration_s: f64,
}

fn options() -> Result<Options, String> {
    let mut o = Options {
        run_id: RunId(0),
        realtime: false,
        rate_hz: 1000.0,
        duration_s: 50.0,
    };
    let mut have_id = false;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args.next().ok_or(format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--run-id" => {
                o.run_id = value
                    .parse()
                    .map_err(|e| format!("--run-id {value}: {e}"))?;
                have_id = true;
            }
            "--clock" => o.realtime = value == "realtime",
            "--rate-hz" => o.rate_hz = value.parse().map_err(|_| format!("--rate-hz {value}"))?,
            "--duration-s" => {
                o.duration_s = value.parse().map_err(|_| format!("--duration-s {value}"))?
            }
            other => return Err(format!("unknown option {other}")),
        }
    }
    have_id.then_some(o).ok_or("--run-id is required".into())
}

fn main() -> Result<(), String> {
    let o = options()?;
    let h = 1.0 / o.rate_hz;
    let mut plant = Plant::new(LinearModel::b747(), Uncertainty::example(1).unwrap(), 10, h)
        .map_err(|e| e.to_string())?;
    let command = Command::step_deg(3.0);
    cleanup_dead_nodes().map_err(|e| e.to_string())?;
    let mut endpoint = PlantEndpoint::builder(o.run_id)
        .wait(WaitMode::Poll)
        .open_or_create()
        .map_err(|e| e.to_string())?;
    let mut hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        n: 3,
        m: 1,
        clock_mode: if o.realtime {
            CLOCK_REALTIME
        } else {
            CLOCK_LOCKSTEP
        },
        rate_hz: o.rate_hz,
        run_id: o.run_id.0,
        ..Hello::default()
    };
    hello.set_iceoryx2_version();
    endpoint.send_hello(&hello).map_err(|e| e.to_string())?;
    let ack = endpoint
        .wait_hello_ack(Duration::from_secs(10))
        .map_err(|e| e.to_string())?
        .ok_or("no controller answered within 10 s")?;
    if ack.accepted == 0 {
        return Err(format!(
            "the controller refused the run: {}",
            ack.reason_str()
        ));
    }
    let steps = (o.duration_s * o.rate_hz).round() as u64;
    let period_ns = (1e9 * h).round() as u64;
    let start_ns = now_ns() + 2_000_000;
    let (mut u, mut prev_status, mut prev_receive_ns, mut misses) = (0.0, PREV_NONE, 0, 0);
    for tick in 0..steps {
        let tick_ns = start_ns + tick * period_ns;
        let wake_ns = if o.realtime {
            sleep_until_then_spin(tick_ns, period_ns).at_ns
        } else {
            now_ns()
        };
        let s = command.value(plant.time());
        let seq = endpoint
            .publish_state(|hdr, msg| {
                hdr.tick = tick;
                hdr.tick_time_ns = if o.realtime { tick_ns } else { wake_ns };
                (msg.t, msg.s, msg.n, msg.m) = (plant.time(), s, 3, 1);
                msg.x[..3].copy_from_slice(plant.state());
                msg.f[0] = plant.uncertainty_now();
                msg.wake_ns = wake_ns;
                (msg.prev_status, msg.prev_control_receive_ns) = (prev_status, prev_receive_ns);
                msg.misses = misses;
            })
            .map_err(|e| e.to_string())?
            .seq;
        let deadline = if o.realtime {
            tick_ns + period_ns
        } else {
            u64::MAX
        };
        (prev_status, prev_receive_ns) = (PREV_MISSED, 0);
        let mut polls = 0u32;
        loop {
            polls = polls.wrapping_add(1);
            if polls.is_multiple_of(1 << 14) && !endpoint.peer_alive() {
                return Err(format!("the controller process is gone (tick {tick})"));
            }
            match endpoint.try_receive_control().map_err(|e| e.to_string())? {
                Some((hdr, _)) if hdr.flags & FLAG_END != 0 => return Ok(()),
                Some((_, c)) if c.state_seq == seq => {
                    u = c.u[0];
                    let now = now_ns();
                    if now <= deadline {
                        (prev_status, prev_receive_ns) = (PREV_ON_TIME, now);
                    }
                    break;
                }
                Some(_) => {}
                None if now_ns() > deadline => break,
                None => core::hint::spin_loop(),
            }
        }
        misses += u64::from(prev_status == PREV_MISSED);
        plant.advance(&[u], s);
    }
    endpoint
        .publish_state(|hdr, _| {
            hdr.flags = FLAG_END;
            hdr.tick = steps;
        })
        .map_err(|e| e.to_string())?;
    eprintln!("rust_plant: {steps} ticks, {misses} misses");
    Ok(())
}
