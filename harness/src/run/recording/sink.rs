//! The parent's end of the recording stream: a thread, not pinned, that
//! drains `mannhil/<run_id>/ticks` about every [`DRAIN_PERIOD`] and writes the
//! run directory's per-tick files while the run runs ([`RunFiles`]), closing
//! an MCAP chunk every [`CHUNK_PERIOD`]. In real time it writes only between
//! the loops' ticks ([`DrainWindows`]), where taking a core costs them nothing. Its subscriber holds
//! [`STREAM_BUFFER`] records, far more than one drain period at 10 kHz; what
//! did not fit shows as gaps in the sequence numbers and is reported as
//! `lost`, never hidden.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::drain_window::DrainWindows;
use super::files::FileCounts;
use super::files::RunFiles;
use super::mcap::MCAP_FILE;
use super::record::{
    KIND_STEP, STREAM_BUFFER, TickService, TickSubscriber, create_node, open_ticks_service,
};
use crate::clock::{now_ns, sleep_until_then_spin};
use crate::config::{ClockMode, ScenarioConfig};
use crate::transport::wire::MAX_EXTRA;
use crate::transport::{HelloObserver, RunId};

/// How long the drain thread sleeps between drains that emptied the stream.
pub const DRAIN_PERIOD: Duration = Duration::from_millis(10);
/// How often the MCAP chunk is closed and the files flushed: what a SIGKILL
/// of the parent loses at most. Each chunk leaves an entry in the segment's
/// index (about 0.3 kB, kept for the file's summary): 1200 in a 10-minute
/// segment (`run.record_segment_s`).
pub const CHUNK_PERIOD: Duration = Duration::from_millis(500);

/// The `recording` section of `report.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RecordingSummary {
    /// The (first) MCAP file in the run directory.
    pub file: String,
    /// MCAP files written: `recording.mcap`, `recording.1.mcap`, … one per
    /// 10 minutes of run.
    pub segments: u32,
    /// Records received from the controller.
    pub records: u64,
    /// Records the controller sent or tried to send that never arrived (the
    /// parent's buffer was full): the sequence numbers missing.
    pub lost: u64,
    /// Steps written (rows of `trajectory.csv` and `ticks.csv`).
    pub steps: u64,
    /// Misses written (rows of `misses.csv`).
    pub misses: u64,
    /// Misses the controller settled that are not in `misses.csv` (more in
    /// one tick than its log holds, or in lost records).
    pub misses_unrecorded: u64,
    /// MCAP chunks written.
    pub chunks: u64,
    /// Why the files stopped being written, if they did.
    pub error: Option<String>,
}

impl RecordingSummary {
    fn set_counts(&mut self, c: FileCounts) {
        (self.steps, self.misses, self.chunks) = (c.steps, c.miss_rows, c.chunks);
        self.segments = c.segments;
    }
}

/// The running drain thread.
pub struct Recording {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<RecordingSummary>,
    out: std::path::PathBuf,
}

impl Recording {
    /// Opens the stream of `run_id` and starts draining it into `out`;
    /// returns once the subscriber exists, so no record the controller sends
    /// later is missed.
    pub fn start(config: &ScenarioConfig, run_id: RunId, out: &Path) -> anyhow::Result<Recording> {
        let model = crate::scenario::nominal_model(config)?;
        let (n, m) = (model.n(), model.m());
        let period_ns = (config.period() * 1e9).round() as u64;
        let segment = Duration::from_secs_f64(config.run.record_segment_s);
        let files = RunFiles::create(out, (n, m), period_ns, segment)?;
        let windows = DrainWindows::new(period_ns, config.run.clock == ClockMode::Realtime);
        let stop = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = mpsc::channel();
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name("recording".into())
            .spawn(move || {
                let opened = match open_subscriber(run_id) {
                    Ok(o) => o,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return RecordingSummary::default();
                    }
                };
                let _ = ready_tx.send(Ok(()));
                drain(&opened.2, opened.3.as_ref(), files, windows, &flag)
            })
            .context("starting the recording thread")?;
        ready_rx
            .recv()
            .context("the recording thread ended before it was ready")??;
        Ok(Recording {
            stop,
            thread,
            out: out.to_path_buf(),
        })
    }

    /// Drains what is left (call once the controller has ended), finishes
    /// the files and returns the report section; `sent` is how many records
    /// the controller says it sent, when it said.
    pub fn finish(self, sent: Option<u64>) -> RecordingSummary {
        self.stop.store(true, Ordering::Relaxed);
        let mut summary = self.thread.join().unwrap_or_else(|_| RecordingSummary {
            error: Some("the recording thread panicked".into()),
            ..RecordingSummary::default()
        });
        if let Some(sent) = sent {
            summary.lost = sent.saturating_sub(summary.records);
        }
        // The loops have ended: compressing now takes no tick from them.
        for index in 0..summary.segments {
            let path = self.out.join(super::mcap::segment_name(index));
            if let Err(e) = super::mcap::compress_segment(&path) {
                let why = format!("{e:#} (the segment stays uncompressed)");
                summary.error.get_or_insert(why);
            }
        }
        summary
    }
}

/// The node and service stay open as long as the subscriber.
type Opened = (
    iceoryx2::node::Node<iceoryx2::prelude::ipc::Service>,
    TickService,
    TickSubscriber,
    Option<HelloObserver>,
);

fn open_subscriber(run_id: RunId) -> anyhow::Result<Opened> {
    let node = create_node(&format!("mannhil-parent-rec-{run_id}"))?;
    let service = open_ticks_service(&node, run_id)?;
    let subscriber = service
        .subscriber_builder()
        .buffer_size(STREAM_BUFFER)
        .create()
        .context("creating the subscriber of the recording stream")?;
    // Without the offer the trajectory just has no extra columns.
    let hello = HelloObserver::open(&node, run_id).ok();
    Ok((node, service, subscriber, hello))
}

/// What the drain thread keeps between windows.
struct Drain<'a> {
    subscriber: &'a TickSubscriber,
    hello: Option<&'a HelloObserver>,
    files: Option<RunFiles>,
    summary: RecordingSummary,
    next_seq: u64,
    misses_total: u64,
    windows: DrainWindows,
}

/// Drains until `stop`, then once more; a write error stops the writing, not
/// the draining (in lockstep the controller waits for room). Each drain, and
/// each chunk's compression, starts in a window between the loops' ticks
/// ([`DrainWindows`]) and stops at its end, resuming in the next period's.
fn drain(
    subscriber: &TickSubscriber,
    hello: Option<&HelloObserver>,
    files: RunFiles,
    windows: DrainWindows,
    stop: &AtomicBool,
) -> RecordingSummary {
    let mut d = Drain {
        subscriber,
        hello,
        files: Some(files),
        summary: RecordingSummary {
            file: MCAP_FILE.into(),
            ..RecordingSummary::default()
        },
        next_seq: 0,
        misses_total: 0,
        windows,
    };
    // Wake within a µs of the window, not the default 50 µs of timer slack.
    // SAFETY: PR_SET_TIMERSLACK only sets the calling thread's slack.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1) };
    let mut last_flush = Instant::now();
    let mut window = d.windows.first_after(now_ns());
    loop {
        sleep_until_then_spin(window.start_ns, 0);
        let stopping = stop.load(Ordering::Relaxed);
        if last_flush.elapsed() >= CHUNK_PERIOD {
            let flushed = d.files.as_mut().map(RunFiles::flush);
            stop_on_error(&mut d.files, flushed, &mut d.summary);
            last_flush = Instant::now();
        }
        let end_ns = if stopping { u64::MAX } else { window.end_ns };
        let emptied = d.receive_until(end_ns);
        if stopping {
            break;
        }
        let pause = if emptied {
            DRAIN_PERIOD.as_nanos() as u64
        } else {
            0
        };
        window = d.windows.first_after(now_ns() + pause);
    }
    d.finish()
}

impl Drain<'_> {
    /// Writes the records waiting until `end_ns`; whether none is left.
    fn receive_until(&mut self, end_ns: u64) -> bool {
        name_extras_if_offered(&mut self.hello, self.files.as_mut());
        while now_ns() < end_ns {
            let Ok(Some(sample)) = self.subscriber.receive() else {
                return true;
            };
            let rec = *sample.payload();
            drop(sample);
            // The offer precedes every step (the controller relays one that
            // came over Zenoh just before its first step): look again before
            // a row goes out.
            name_extras_if_offered(&mut self.hello, self.files.as_mut());
            if rec.kind == KIND_STEP {
                self.windows.anchor(rec.received_ns);
            }
            self.summary.records += 1;
            self.summary.lost += rec.seq.saturating_sub(self.next_seq);
            self.next_seq = rec.seq + 1;
            self.misses_total = self.misses_total.max(rec.misses_total);
            let taken = self.files.as_mut().map(|f| f.take(&rec));
            stop_on_error(&mut self.files, taken, &mut self.summary);
        }
        false
    }

    /// Finishes the files; the report section.
    fn finish(mut self) -> RecordingSummary {
        if let Some(f) = self.files {
            let (counts, result) = f.finish();
            self.summary.set_counts(counts);
            if let Err(e) = result {
                self.summary.error.get_or_insert_with(|| format!("{e:#}"));
            }
        }
        self.summary.misses_unrecorded = self.misses_total.saturating_sub(self.summary.misses);
        self.summary
    }
}

/// Names the plant's extra signals in `files` once its offer is seen (then
/// stops looking).
fn name_extras_if_offered(hello: &mut Option<&HelloObserver>, files: Option<&mut RunFiles>) {
    if let Some(Ok(Some(offer))) = hello.map(HelloObserver::try_receive) {
        let names: Vec<String> = (0..(offer.n_extra as usize).min(MAX_EXTRA))
            .map(|i| offer.extra_name(i).to_owned())
            .collect();
        if let Some(f) = files {
            f.name_extras(&names);
        }
        *hello = None;
    }
}

fn stop_on_error(
    files: &mut Option<RunFiles>,
    result: Option<anyhow::Result<()>>,
    summary: &mut RecordingSummary,
) {
    if let Some(Err(e)) = result {
        summary.error = Some(format!("writing the run directory: {e:#}"));
        if let Some(f) = files.take() {
            summary.set_counts(f.counts);
        }
    }
}
