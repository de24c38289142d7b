//! The iceoryx2 transport end to end: real services, two threads or two
//! processes. Every wait is bounded, and only counts and order are asserted,
//! never latency.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::thread;
use std::time::Duration;

use mannhil_sdk::clock::now_ns;
use mannhil_sdk::realtime::pin_to_core;
use mannhil_sdk::transport::wire::{FLAG_END, PROTOCOL_VERSION};
use mannhil_sdk::transport::{
    ControllerEndpoint, Hello, HelloAck, PeerStatus, PlantEndpoint, RunId, SeqTracker, WaitMode,
    cleanup_dead_nodes,
};
use serial_test::file_serial;

/// Counts the allocations of threads that opted in.
struct CountingAlloc;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: defers to the system allocator; only adds a counter.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

const STEPS: u64 = 10_000;
const WAIT_NS: u64 = 2_000_000_000;
const HANDSHAKE: Duration = Duration::from_secs(5);
const CHILD_ENV: &str = "MANNHIL_TRANSPORT_CHILD_RUN_ID";

fn hello(run_id: RunId) -> Hello {
    let mut hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        n: 2,
        m: 1,
        rate_hz: 1000.0,
        run_id: run_id.0,
        ..Hello::default()
    };
    hello.set_iceoryx2_version();
    hello
}

/// The plant sends `STEPS` states (the last flagged END) and waits for each
/// control; the controller answers each state with `u = 2 x`.
fn exchange(mode: WaitMode) {
    let run_id = RunId::generate();
    let controller = thread::spawn(move || {
        let _ = pin_to_core(1);
        let mut ep = ControllerEndpoint::builder(run_id)
            .wait(mode)
            .open_or_create()
            .unwrap();
        let offer = ep.wait_hello(HANDSHAKE).unwrap().expect("hello");
        assert_eq!(offer.run_id, run_id.0);
        assert_eq!(offer.iceoryx2_version_str(), "0.10.0");
        ep.send_hello_ack(&HelloAck {
            accepted: 1,
            ..HelloAck::default()
        })
        .unwrap();
        let mut seqs = SeqTracker::new();
        loop {
            let (hdr, state) = ep
                .wait_state(now_ns() + WAIT_NS)
                .unwrap()
                .expect("state before the deadline");
            let received = now_ns();
            seqs.observe(hdr.seq);
            assert_eq!(hdr.run_id, run_id.0);
            assert_eq!(hdr.tick, hdr.seq);
            ep.publish_control(|ch, c| {
                ch.tick = hdr.tick;
                ch.flags = hdr.flags;
                c.state_seq = hdr.seq;
                c.state_publish_ns = hdr.publish_ns;
                c.state_receive_ns = received;
                c.m = 1;
                c.u[0] = 2.0 * state.x[0];
            })
            .unwrap();
            if hdr.is_end() {
                return seqs.counts();
            }
        }
    });
    let _ = pin_to_core(0);
    let mut plant = PlantEndpoint::builder(run_id)
        .wait(mode)
        .open_or_create()
        .unwrap();
    plant.send_hello(&hello(run_id)).unwrap();
    let ack = plant.wait_hello_ack(HANDSHAKE).unwrap().expect("hello ack");
    assert_eq!(ack.accepted, 1);
    let mut seqs = SeqTracker::new();
    for k in 0..STEPS {
        let sent = plant
            .publish_state(|h, s| {
                h.tick = k;
                h.tick_time_ns = now_ns();
                h.flags = if k + 1 == STEPS { FLAG_END } else { 0 };
                s.n = 2;
                s.x[0] = k as f64;
            })
            .unwrap();
        assert_eq!(sent.seq, k);
        let (hdr, control) = plant
            .wait_control(now_ns() + WAIT_NS)
            .unwrap()
            .expect("control before the deadline");
        seqs.observe(hdr.seq);
        assert_eq!(control.state_seq, k);
        assert_eq!(control.state_publish_ns, sent.publish_ns);
        assert_eq!(control.control_publish_ns, hdr.publish_ns);
        assert!(control.state_receive_ns >= sent.publish_ns);
        assert_eq!(control.u[0], 2.0 * k as f64);
    }
    let at_controller = controller.join().unwrap();
    for counts in [at_controller, seqs.counts()] {
        assert_eq!(counts.received, STEPS);
        assert_eq!(counts.in_order, STEPS, "{counts:?}");
    }
}

#[test]
#[file_serial(rt)]
fn exchange_10k_steps_poll() {
    exchange(WaitMode::Poll);
}

#[test]
#[file_serial(rt)]
fn exchange_10k_steps_event() {
    exchange(WaitMode::Event);
}

#[test]
#[file_serial(rt)]
fn runs_do_not_see_each_other() {
    let (a, b) = (RunId::generate(), RunId::generate());
    let mut plant_a = PlantEndpoint::builder(a).open_or_create().unwrap();
    let mut plant_b = PlantEndpoint::builder(b).open_or_create().unwrap();
    let mut ctrl_a = ControllerEndpoint::builder(a).open_or_create().unwrap();
    let mut ctrl_b = ControllerEndpoint::builder(b).open_or_create().unwrap();
    plant_a.publish_state(|h, _| h.tick = 1).unwrap();
    plant_b.publish_state(|h, _| h.tick = 2).unwrap();
    plant_b.publish_state(|h, _| h.tick = 3).unwrap();
    let deadline = now_ns() + 100_000_000;
    let (ha, _) = ctrl_a.wait_state(deadline).unwrap().unwrap();
    assert_eq!((ha.run_id, ha.tick), (a.0, 1));
    assert!(ctrl_a.try_receive_state().unwrap().is_none());
    for tick in [2, 3] {
        let (hb, _) = ctrl_b.wait_state(deadline).unwrap().unwrap();
        assert_eq!((hb.run_id, hb.tick), (b.0, tick));
    }
    assert!(ctrl_b.try_receive_state().unwrap().is_none());
    ctrl_b.publish_control(|_, c| c.state_seq = 7).unwrap();
    assert!(plant_a.try_receive_control().unwrap().is_none());
    let (_, c) = plant_b.wait_control(deadline).unwrap().unwrap();
    assert_eq!(c.state_seq, 7);
}

#[test]
#[file_serial(rt)]
fn slow_reader_loses_oldest_and_sees_the_gap() {
    let run_id = RunId::generate();
    let mut plant = PlantEndpoint::builder(run_id).open_or_create().unwrap();
    let mut ctrl = ControllerEndpoint::builder(run_id)
        .open_or_create()
        .unwrap();
    for tick in 0..10 {
        plant.publish_state(|h, _| h.tick = tick).unwrap();
    }
    let mut seqs = SeqTracker::new();
    while let Some((h, _)) = ctrl.try_receive_state().unwrap() {
        seqs.observe(h.seq);
    }
    let counts = seqs.counts();
    assert_eq!(counts.received, 4, "ring of 4 with safe overflow");
    assert_eq!(counts.lost, 6);
    assert_eq!(seqs.expected(), 10);
}

#[test]
#[file_serial(rt)]
fn a_step_allocates_only_inside_iceoryx2_loans() {
    for mode in [WaitMode::Poll, WaitMode::Event] {
        let run_id = RunId::generate();
        let mut plant = PlantEndpoint::builder(run_id)
            .wait(mode)
            .open_or_create()
            .unwrap();
        let mut ctrl = ControllerEndpoint::builder(run_id)
            .wait(mode)
            .open_or_create()
            .unwrap();
        let mut step = |k: u64| {
            plant.publish_state(|h, s| {
                h.tick = k;
                s.x[0] = k as f64;
            })?;
            let (h, s) = ctrl.wait_state(now_ns() + WAIT_NS)?.expect("state");
            ctrl.publish_control(|_, c| {
                c.state_seq = h.seq;
                c.u[0] = s.x[0];
            })?;
            let (_, c) = plant.wait_control(now_ns() + WAIT_NS)?.expect("control");
            assert_eq!(c.state_seq, k);
            Ok::<_, Box<dyn std::error::Error>>(())
        };
        for k in 0..100 {
            step(k).unwrap();
        }
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.with(|c| c.set(true));
        let result = (100..1100).try_for_each(&mut step);
        COUNTING.with(|c| c.set(false));
        result.unwrap();
        // iceoryx2 0.10's `loan_uninit` boxes one `Rc` per loan; receiving,
        // waiting, notifying and the endpoint itself allocate nothing.
        assert_eq!(
            ALLOCATIONS.load(Ordering::Relaxed),
            2 * 1000,
            "allocations in 1000 steps of two loans each ({mode:?})"
        );
    }
}

/// Not a test on its own: the child process of `dead_peer_is_detected_and_cleaned_up`.
/// It opens the plant endpoint of the run in `CHILD_ENV`, offers it, reports
/// READY and waits to be killed.
#[test]
fn child_plant_endpoint() {
    let Ok(run_id) = std::env::var(CHILD_ENV) else {
        return;
    };
    let run_id: RunId = run_id.parse().unwrap();
    let plant = PlantEndpoint::builder(run_id).open_or_create().unwrap();
    plant.send_hello(&hello(run_id)).unwrap();
    println!("READY");
    let _ = plant.wait_hello_ack(Duration::from_secs(30));
    thread::sleep(Duration::from_secs(30));
}

#[test]
#[file_serial(rt)]
fn dead_peer_is_detected_and_cleaned_up() {
    cleanup_dead_nodes().unwrap();
    let run_id = RunId::generate();
    let mut ctrl = ControllerEndpoint::builder(run_id)
        .open_or_create()
        .unwrap();
    assert_eq!(ctrl.peer_status(), PeerStatus::NotSeen);
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "child_plant_endpoint",
            "--exact",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, run_id.to_string())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = BufReader::new(child.stdout.take().unwrap());
    // libtest prints the test name on the same line as the child's output.
    let ready = stdout
        .lines()
        .map_while(Result::ok)
        .any(|l| l.ends_with("READY"));
    assert!(ready, "child did not get ready");
    assert!(ctrl.wait_hello(HANDSHAKE).unwrap().is_some());
    ctrl.send_hello_ack(&HelloAck {
        accepted: 1,
        ..HelloAck::default()
    })
    .unwrap();
    let until = now_ns() + 5_000_000_000;
    while ctrl.peer_status() != PeerStatus::Alive {
        assert!(now_ns() < until, "child never seen alive");
        thread::sleep(Duration::from_millis(1));
    }

    child.kill().unwrap();
    let killed = now_ns();
    while ctrl.peer_alive() {
        assert!(
            now_ns() - killed < 2_000_000_000,
            "death not detected in 2 s"
        );
        thread::sleep(Duration::from_micros(100));
    }
    println!(
        "dead peer detected {} µs after SIGKILL",
        (now_ns() - killed) / 1000
    );
    child.wait().unwrap();

    let report = cleanup_dead_nodes().unwrap();
    println!("cleanup after SIGKILL: {report:?}");
    let mut plant = PlantEndpoint::builder(run_id)
        .open_or_create()
        .expect("a new plant opens the same services after cleanup");
    plant.publish_state(|h, _| h.tick = 42).unwrap();
    let (h, _) = ctrl.wait_state(now_ns() + WAIT_NS).unwrap().unwrap();
    assert_eq!((h.seq, h.tick), (0, 42));
}
