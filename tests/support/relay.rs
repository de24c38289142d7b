//! A user-space relay that impairs a path between two test hosts, since this
//! kernel's `tc` has no `netem`. It runs inside one network namespace: a
//! thread that entered it makes its sockets. It accepts the controller on a
//! local address and forwards to the plant's address. On the way it holds
//! every chunk (TCP) or datagram (UDP) for a fixed delay; for UDP it also
//! drops or duplicates every k-th datagram after a clean start. Every loop
//! polls a stop flag at least every 50 ms; dropping the relay stops and joins
//! its threads.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often every blocking call comes back to look at the stop flag.
const POLL: Duration = Duration::from_millis(50);

/// What one direction of the path does to the traffic.
#[derive(Debug, Clone, Copy, Default)]
pub struct Impairment {
    /// Added to every chunk or datagram.
    pub delay: Duration,
    /// UDP: drop every `drop_every`-th datagram (0: none).
    pub drop_every: u64,
    /// UDP: send every `duplicate_every`-th datagram twice (0: none).
    pub duplicate_every: u64,
    /// UDP: no drops or duplicates for this long after the first datagram
    /// (the session's own handshake and declarations get through).
    pub clean_for: Duration,
}

/// What one direction did, counted by the relay.
#[derive(Debug, Default)]
pub struct PathCounts {
    /// Chunks or datagrams forwarded (duplicates once).
    pub forwarded: AtomicU64,
    /// Datagrams dropped.
    pub dropped: AtomicU64,
    /// Datagrams sent twice.
    pub duplicated: AtomicU64,
}

/// A running relay; its counts by direction.
pub struct Relay {
    stop: Arc<AtomicBool>,
    threads: Arc<Mutex<Vec<JoinHandle<()>>>>,
    /// Controller to plant.
    pub to_plant: Arc<PathCounts>,
    /// Plant to controller.
    pub to_controller: Arc<PathCounts>,
}

/// Enters the network namespace `ns` (`ip netns` name) on this thread.
fn enter(ns: &str) -> std::io::Result<()> {
    let file = std::fs::File::open(format!("/run/netns/{ns}"))?;
    // SAFETY: setns on an open namespace file; it affects only this thread.
    if unsafe { libc::setns(file.as_raw_fd(), libc::CLONE_NEWNET) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// One direction's delay line: chunks go in with the time they came and
/// leave `delay` later, in order.
fn delay_line(
    stop: Arc<AtomicBool>,
    delay: Duration,
    mut send: impl FnMut(&[u8]) -> std::io::Result<()> + Send + 'static,
) -> (Sender<(Instant, Vec<u8>)>, JoinHandle<()>) {
    let (tx, rx): (Sender<(Instant, Vec<u8>)>, Receiver<_>) = channel();
    let thread = std::thread::spawn(move || {
        while !stop.load(Ordering::Relaxed) {
            let (came, chunk) = match rx.recv_timeout(POLL) {
                Ok(item) => item,
                Err(RecvTimeoutError::Timeout) => continue,
                Err(RecvTimeoutError::Disconnected) => return,
            };
            let due = came + delay;
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            if send(&chunk).is_err() {
                return;
            }
        }
    });
    (tx, thread)
}

impl Relay {
    fn new() -> Relay {
        Relay {
            stop: Arc::new(AtomicBool::new(false)),
            threads: Arc::new(Mutex::new(Vec::new())),
            to_plant: Arc::new(PathCounts::default()),
            to_controller: Arc::new(PathCounts::default()),
        }
    }

    fn spawn(&self, body: impl FnOnce() + Send + 'static) {
        self.threads.lock().unwrap().push(std::thread::spawn(body));
    }

    /// A TCP relay in namespace `ns` from `listen` to `upstream`, each
    /// direction delayed by its own delay (controller to plant, plant to
    /// controller).
    pub fn tcp(
        ns: &str,
        listen: SocketAddr,
        upstream: SocketAddr,
        (to_plant, to_controller): (Duration, Duration),
    ) -> Relay {
        let relay = Relay::new();
        let where_ = format!("namespace {ns}, {listen}");
        let (ns, stop, threads) = (ns.to_owned(), relay.stop.clone(), relay.threads.clone());
        let counts = (relay.to_plant.clone(), relay.to_controller.clone());
        let (ready_tx, ready_rx) = channel();
        relay.spawn(move || {
            let listener = enter(&ns).and_then(|()| TcpListener::bind(listen));
            let listener = match listener {
                Ok(l) => l,
                Err(e) => return ready_tx.send(Err(e)).unwrap_or(()),
            };
            listener.set_nonblocking(true).unwrap();
            ready_tx.send(Ok(())).unwrap();
            while !stop.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((client, _)) => {
                        let Ok(server) = TcpStream::connect(upstream) else {
                            continue;
                        };
                        let mut t = threads.lock().unwrap();
                        t.extend(pipe(&stop, &client, &server, to_plant, &counts.0));
                        t.extend(pipe(&stop, &server, &client, to_controller, &counts.1));
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(5)),
                }
            }
        });
        ready_rx
            .recv()
            .expect("the relay thread answers")
            .unwrap_or_else(|e| panic!("relay in {where_}: {e}"));
        relay
    }

    /// A UDP relay in namespace `ns` from `listen` to `upstream`, each
    /// direction impaired as given.
    pub fn udp(
        ns: &str,
        listen: SocketAddr,
        upstream: SocketAddr,
        (to_plant, to_controller): (Impairment, Impairment),
    ) -> Relay {
        let relay = Relay::new();
        let where_ = format!("namespace {ns}, {listen}");
        let (ns, stop) = (ns.to_owned(), relay.stop.clone());
        let counts = (relay.to_plant.clone(), relay.to_controller.clone());
        let (ready_tx, ready_rx) = channel();
        let threads = relay.threads.clone();
        relay.spawn(move || {
            let sockets = enter(&ns).and_then(|()| {
                let near = UdpSocket::bind(listen)?;
                let far = UdpSocket::bind("0.0.0.0:0")?;
                far.connect(upstream)?;
                near.set_read_timeout(Some(POLL))?;
                far.set_read_timeout(Some(POLL))?;
                Ok((near, far))
            });
            let (near, far) = match sockets {
                Ok(s) => s,
                Err(e) => return ready_tx.send(Err(e)).unwrap_or(()),
            };
            ready_tx.send(Ok(())).unwrap();
            let client: Arc<Mutex<Option<SocketAddr>>> = Arc::default();
            let (near2, far2, client2) = (
                near.try_clone().unwrap(),
                far.try_clone().unwrap(),
                client.clone(),
            );
            let (tx_up, line_up) = delay_line(stop.clone(), to_plant.delay, move |b| {
                far2.send(b).map(drop)
            });
            let (tx_down, line_down) = delay_line(stop.clone(), to_controller.delay, move |b| {
                match *client2.lock().unwrap() {
                    Some(addr) => near2.send_to(b, addr).map(drop),
                    None => Ok(()),
                }
            });
            threads.lock().unwrap().extend([line_up, line_down]);
            let stop2 = stop.clone();
            let counts_down = counts.1.clone();
            let down = std::thread::spawn(move || {
                datagrams(&stop2, to_controller, &counts_down, &tx_down, |buf| {
                    far.recv(buf)
                })
            });
            threads.lock().unwrap().push(down);
            datagrams(&stop, to_plant, &counts.0, &tx_up, |buf| {
                let (n, from) = near.recv_from(buf)?;
                *client.lock().unwrap() = Some(from);
                Ok(n)
            });
        });
        ready_rx
            .recv()
            .expect("the relay thread answers")
            .unwrap_or_else(|e| panic!("relay in {where_}: {e}"));
        relay
    }
}

/// Reads datagrams with `recv` until stopped and passes each to the delay
/// line, dropping or doubling every k-th after the clean start.
fn datagrams(
    stop: &AtomicBool,
    imp: Impairment,
    counts: &PathCounts,
    line: &Sender<(Instant, Vec<u8>)>,
    mut recv: impl FnMut(&mut [u8]) -> std::io::Result<usize>,
) {
    let mut buf = vec![0u8; 65_536];
    let mut first: Option<Instant> = None;
    let mut n_impaired = 0u64;
    while !stop.load(Ordering::Relaxed) {
        let Ok(n) = recv(&mut buf) else {
            continue;
        };
        let now = Instant::now();
        let started = *first.get_or_insert(now);
        let impaired = now.duration_since(started) >= imp.clean_for;
        if impaired {
            n_impaired += 1;
            if imp.drop_every > 0 && n_impaired.is_multiple_of(imp.drop_every) {
                counts.dropped.fetch_add(1, Ordering::Relaxed);
                continue;
            }
        }
        let copies = if impaired
            && imp.duplicate_every > 0
            && n_impaired.is_multiple_of(imp.duplicate_every)
        {
            counts.duplicated.fetch_add(1, Ordering::Relaxed);
            2
        } else {
            1
        };
        for _ in 0..copies {
            if line.send((now, buf[..n].to_vec())).is_err() {
                return;
            }
        }
        counts.forwarded.fetch_add(1, Ordering::Relaxed);
    }
}

/// One TCP direction, `from` to `to` through a delay line: a reader thread
/// and the line's writer thread.
fn pipe(
    stop: &Arc<AtomicBool>,
    from: &TcpStream,
    to: &TcpStream,
    delay: Duration,
    counts: &Arc<PathCounts>,
) -> [JoinHandle<()>; 2] {
    let mut reader = from.try_clone().unwrap();
    let mut writer = to.try_clone().unwrap();
    reader.set_nonblocking(false).unwrap();
    reader.set_read_timeout(Some(POLL)).unwrap();
    writer.set_nodelay(true).unwrap();
    let (line, line_thread) = delay_line(stop.clone(), delay, move |b| writer.write_all(b));
    let (stop, counts) = (stop.clone(), counts.clone());
    let read_thread = std::thread::spawn(move || {
        let mut buf = vec![0u8; 65_536];
        while !stop.load(Ordering::Relaxed) {
            match reader.read(&mut buf) {
                Ok(0) => return,
                Ok(n) => {
                    counts.forwarded.fetch_add(1, Ordering::Relaxed);
                    if line.send((Instant::now(), buf[..n].to_vec())).is_err() {
                        return;
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(_) => return,
            }
        }
    });
    [read_thread, line_thread]
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        let threads = std::mem::take(&mut *self.threads.lock().unwrap());
        for t in threads {
            let _ = t.join();
        }
    }
}
