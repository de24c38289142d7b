//! The transport's floor: round trips of a bare ping-pong, with no plant and
//! no controller, to compare a run's `round_trip` against.
//!
//! Both peers are threads of the calling process, each pinned to its own core
//! and each with its own iceoryx2 node, so the shared-memory path is the same
//! as between two processes; only the process boundary (separate page tables
//! and scheduler entities) is missing. Both sides busy-poll, so the figures
//! are the transport's cost plus the cache-line transfer between the cores.

use std::net::UdpSocket;
use std::sync::{Arc, Barrier};
use std::thread;

use hdrhistogram::Histogram;
use iceoryx2::prelude::{NodeBuilder, SignalHandlingMode, ipc};

use crate::clock::now_ns;
use crate::realtime::{PinError, pin_to_core};

/// A ping that gets no pong within this time ends the measurement.
const REPLY_TIMEOUT_NS: u64 = 1_000_000_000;

/// Largest round trip the histograms resolve; longer ones are clamped to it.
const MAX_RECORDED_NS: u64 = 60_000_000_000;

/// What to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FloorConfig {
    /// Bytes of each ping and pong (at least 8: the first 8 carry the round number).
    pub payload_bytes: usize,
    /// Round trips recorded.
    pub iterations: usize,
    /// Round trips run before recording starts.
    pub warmup: usize,
    /// Core of the pinging thread.
    pub core_a: usize,
    /// Core of the echoing thread.
    pub core_b: usize,
    /// Start a round trip every `period_ns` (spinning in between), as a run
    /// at that rate does; 0 runs them back to back.
    pub period_ns: u64,
}

impl Default for FloorConfig {
    fn default() -> Self {
        Self {
            payload_bytes: 64,
            iterations: 100_000,
            warmup: 1_000,
            core_a: 0,
            core_b: 1,
            period_ns: 0,
        }
    }
}

/// Failure of a floor measurement.
#[derive(Debug, thiserror::Error)]
pub enum FloorError {
    /// A peer thread could not be pinned.
    #[error(transparent)]
    Pin(#[from] PinError),
    /// Setting up the transport (iceoryx2 node, services or ports; the
    /// endpoints of a run-path floor) failed.
    #[error("setting up the transport failed: {0}")]
    Iceoryx2(String),
    /// A UDP socket operation failed.
    #[error("udp: {0}")]
    Udp(#[from] std::io::Error),
    /// No pong arrived within a second.
    #[error("no reply to round {0} within 1 s")]
    Timeout(usize),
    /// The payload is shorter than the 8-byte round number.
    #[error("payload_bytes must be at least 8, got {0}")]
    PayloadTooSmall(usize),
    /// A peer thread panicked.
    #[error("the echo thread panicked")]
    EchoPanicked,
}

fn iox(context: &str) -> impl FnOnce(String) -> FloorError + '_ {
    move |e| FloorError::Iceoryx2(format!("{context}: {e}"))
}

/// Round-trip times in ns (3 significant digits) of a bare iceoryx2
/// publish-subscribe ping-pong of `payload_bytes` between two pinned threads.
pub fn iceoryx2_ping_pong(cfg: &FloorConfig) -> Result<Histogram<u64>, FloorError> {
    check(cfg)?;
    let prefix = format!(
        "mannhil/floor/{:016x}",
        now_ns() ^ u64::from(std::process::id())
    );
    let ready = Arc::new(Barrier::new(2));
    let rounds = cfg.warmup + cfg.iterations;
    let echo = {
        let (prefix, ready, cfg) = (prefix.clone(), ready.clone(), *cfg);
        thread::spawn(move || {
            let pinned = pin_to_core(cfg.core_b);
            let ports = IoxPorts::open(&prefix, "pong", "ping", cfg.payload_bytes);
            ready.wait();
            pinned?;
            let ports = ports?;
            let mut buf = vec![0u8; cfg.payload_bytes];
            for round in 0..rounds {
                ports.wait(round, &mut buf)?;
                ports.send(&buf)?;
            }
            Ok::<_, FloorError>(())
        })
    };
    let pinned = pin_to_core(cfg.core_a);
    let ports = IoxPorts::open(&prefix, "ping", "pong", cfg.payload_bytes);
    ready.wait();
    let measured = pinned.map_err(FloorError::from).and_then(|()| {
        let ports = ports?;
        let mut buf = vec![0u8; cfg.payload_bytes];
        ping_pong(cfg, |round| {
            buf[..8].copy_from_slice(&(round as u64).to_ne_bytes());
            ports.send(&buf)?;
            ports.wait(round, &mut buf)
        })
    });
    echo.join().map_err(|_| FloorError::EchoPanicked)??;
    measured
}

/// Round-trip times in ns of the same ping-pong over UDP on 127.0.0.1, both
/// sides busy-polling non-blocking sockets, for contrast.
pub fn udp_ping_pong(cfg: &FloorConfig) -> Result<Histogram<u64>, FloorError> {
    check(cfg)?;
    let a = UdpSocket::bind("127.0.0.1:0")?;
    let b = UdpSocket::bind("127.0.0.1:0")?;
    a.connect(b.local_addr()?)?;
    b.connect(a.local_addr()?)?;
    a.set_nonblocking(true)?;
    b.set_nonblocking(true)?;
    let rounds = cfg.warmup + cfg.iterations;
    let echo = {
        let cfg = *cfg;
        thread::spawn(move || {
            pin_to_core(cfg.core_b)?;
            let mut buf = vec![0u8; cfg.payload_bytes];
            for round in 0..rounds {
                let len = udp_wait(&b, &mut buf, round)?;
                b.send(&buf[..len])?;
            }
            Ok::<_, FloorError>(())
        })
    };
    let measured = pin_to_core(cfg.core_a)
        .map_err(FloorError::from)
        .and_then(|()| {
            let mut buf = vec![0u8; cfg.payload_bytes];
            ping_pong(cfg, |round| {
                buf[..8].copy_from_slice(&(round as u64).to_ne_bytes());
                a.send(&buf)?;
                udp_wait(&a, &mut buf, round).map(drop)
            })
        });
    echo.join().map_err(|_| FloorError::EchoPanicked)??;
    measured
}

fn check(cfg: &FloorConfig) -> Result<(), FloorError> {
    if cfg.payload_bytes < 8 {
        return Err(FloorError::PayloadTooSmall(cfg.payload_bytes));
    }
    Ok(())
}

/// Times `round_trip(round)` for every round, recording after the warm-up.
fn ping_pong(
    cfg: &FloorConfig,
    mut round_trip: impl FnMut(usize) -> Result<(), FloorError>,
) -> Result<Histogram<u64>, FloorError> {
    let mut hist = Histogram::<u64>::new_with_bounds(1, MAX_RECORDED_NS, 3)
        .expect("1 ns ..= 60 s at 3 significant digits is a valid histogram");
    let first = now_ns();
    for round in 0..cfg.warmup + cfg.iterations {
        if cfg.period_ns > 0 {
            let due = first + round as u64 * cfg.period_ns;
            while now_ns() < due {
                core::hint::spin_loop();
            }
        }
        let start = now_ns();
        round_trip(round)?;
        let rtt = now_ns() - start;
        if round >= cfg.warmup {
            hist.saturating_record(rtt.max(1));
        }
    }
    Ok(hist)
}

fn udp_wait(sock: &UdpSocket, buf: &mut [u8], round: usize) -> Result<usize, FloorError> {
    let deadline = now_ns() + REPLY_TIMEOUT_NS;
    loop {
        match sock.recv(buf) {
            Ok(len) => return Ok(len),
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e.into()),
        }
        if now_ns() > deadline {
            return Err(FloorError::Timeout(round));
        }
        core::hint::spin_loop();
    }
}

/// One side of the iceoryx2 ping-pong: its node, publisher and subscriber.
struct IoxPorts {
    publisher: iceoryx2::port::publisher::Publisher<ipc::Service, [u8], ()>,
    subscriber: iceoryx2::port::subscriber::Subscriber<ipc::Service, [u8], ()>,
    len: usize,
    _services:
        [iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, [u8], ()>;
            2],
    _node: iceoryx2::node::Node<ipc::Service>,
}

impl IoxPorts {
    fn open(prefix: &str, out: &str, inbound: &str, len: usize) -> Result<Self, FloorError> {
        let node = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| iox("node")(e.to_string()))?;
        let open = |leaf: &str| {
            let name = format!("{prefix}/{leaf}");
            node.service_builder(
                &name
                    .as_str()
                    .try_into()
                    .map_err(|e| iox(&name)(format!("{e:?}")))?,
            )
            .publish_subscribe::<[u8]>()
            .subscriber_max_buffer_size(1)
            .history_size(0)
            .open_or_create()
            .map_err(|e| iox(&name)(e.to_string()))
        };
        let out_service = open(out)?;
        let in_service = open(inbound)?;
        let publisher = out_service
            .publisher_builder()
            .initial_max_slice_len(len)
            .create()
            .map_err(|e| iox("publisher")(e.to_string()))?;
        let subscriber = in_service
            .subscriber_builder()
            .create()
            .map_err(|e| iox("subscriber")(e.to_string()))?;
        Ok(Self {
            publisher,
            subscriber,
            len,
            _services: [out_service, in_service],
            _node: node,
        })
    }

    fn send(&self, bytes: &[u8]) -> Result<(), FloorError> {
        let sample = self
            .publisher
            .loan_slice_uninit(self.len)
            .map_err(|e| iox("loan")(e.to_string()))?;
        sample
            .write_from_slice(bytes)
            .send()
            .map(drop)
            .map_err(|e| iox("send")(e.to_string()))
    }

    /// Spins until the next message arrives and copies it into `buf`.
    fn wait(&self, round: usize, buf: &mut [u8]) -> Result<(), FloorError> {
        let deadline = now_ns() + REPLY_TIMEOUT_NS;
        loop {
            if let Some(sample) = self
                .subscriber
                .receive()
                .map_err(|e| iox("receive")(e.to_string()))?
            {
                buf.copy_from_slice(sample.payload());
                return Ok(());
            }
            if now_ns() > deadline {
                return Err(FloorError::Timeout(round));
            }
            core::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serial_test::file_serial;

    #[test]
    fn too_small_payload_is_rejected() {
        let cfg = FloorConfig {
            payload_bytes: 4,
            ..FloorConfig::default()
        };
        assert!(matches!(
            udp_ping_pong(&cfg),
            Err(FloorError::PayloadTooSmall(4))
        ));
    }

    #[test]
    #[file_serial(rt)]
    fn print_transport_floor() {
        let cfg = FloorConfig {
            iterations: 50_000,
            ..FloorConfig::default()
        };
        for (name, hist) in [
            ("iceoryx2", iceoryx2_ping_pong(&cfg).unwrap()),
            ("udp", udp_ping_pong(&cfg).unwrap()),
        ] {
            assert_eq!(hist.len(), cfg.iterations as u64);
            println!(
                "floor {name} {} B round trip ns: p50 {} p99 {} p99.9 {} max {}",
                cfg.payload_bytes,
                hist.value_at_quantile(0.5),
                hist.value_at_quantile(0.99),
                hist.value_at_quantile(0.999),
                hist.max()
            );
        }
    }
}
