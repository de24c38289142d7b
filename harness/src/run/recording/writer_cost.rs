//! What the parent's recording writer costs per record (`cargo bench -p
//! harness --bench recording_writer`): synthetic step records of example 1
//! (n = 3, m = 1) go through the MCAP writer alone and through the whole
//! [`RunFiles`] (the three CSVs as well), each record timed on its own, with
//! a chunk closed every [`CHUNK_RECORDS`] steps as the parent does at 1 kHz.
//! The percentiles are wall time; the mean is CPU time, so that the other
//! tasks of a busy host do not count.

use std::path::Path;
use std::time::{Duration, Instant};

use super::files::RunFiles;
use super::mcap::McapOut;
use super::record::{KIND_STEP, TickRecord};
use super::rows::TickTiming;
use mannhil_sdk::usage::ThreadUsage;

/// Steps between two chunk flushes: `CHUNK_PERIOD` (500 ms) at 1 kHz.
pub const CHUNK_RECORDS: u64 = 500;

/// Per-record times of one writer, ns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordCost {
    /// Median of the records' times (a record is a step: its trajectory and
    /// timing messages).
    pub p50_ns: u64,
    /// 99th percentile.
    pub p99_ns: u64,
    /// The slowest record (a chunk's compression lands on one record).
    pub max_ns: u64,
    /// The thread's CPU time, flushes and compression included, over the
    /// records: what the parent spends, whatever else the host runs.
    pub cpu_mean_ns: f64,
}

/// The two writers' costs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WriterCost {
    /// `recording.mcap` alone.
    pub mcap: RecordCost,
    /// All four files of a recorded run ([`RunFiles::take`]).
    pub run_files: RecordCost,
}

/// Writes `records` synthetic steps into files under `dir` twice (the MCAP
/// alone, then all files) and times every record.
pub fn measure_writer_cost(dir: &Path, records: u64) -> anyhow::Result<WriterCost> {
    let steps: Vec<TickRecord> = (0..records).map(synthetic_step).collect();
    let mut mcap = McapOut::create(&dir.join("cost.mcap"))?;
    let mcap_cost = time_records(&steps, |rec, flush| {
        mcap.trajectory(rec.tick, rec)?;
        mcap.tick(rec.tick, &rec.timing)?;
        if flush {
            mcap.flush()?;
        }
        Ok(())
    })?;
    mcap.finish()?;
    let files_dir = dir.join("run_files");
    std::fs::create_dir_all(&files_dir)?;
    let mut files = RunFiles::create(&files_dir, (3, 1), 1_000_000, Duration::MAX)?;
    let files_cost = time_records(&steps, |rec, flush| {
        files.take(rec)?;
        if flush {
            files.flush()?;
        }
        Ok(())
    })?;
    files.finish().1?;
    Ok(WriterCost {
        mcap: mcap_cost,
        run_files: files_cost,
    })
}

/// Times `write` on each of `steps`; it is told when to close the chunk.
fn time_records(
    steps: &[TickRecord],
    mut write: impl FnMut(&TickRecord, bool) -> anyhow::Result<()>,
) -> anyhow::Result<RecordCost> {
    let mut times = Vec::with_capacity(steps.len());
    let cpu_started = ThreadUsage::now().cpu_ns;
    for (i, rec) in steps.iter().enumerate() {
        let t0 = Instant::now();
        write(rec, (i as u64 + 1).is_multiple_of(CHUNK_RECORDS))?;
        times.push(t0.elapsed().as_nanos() as u64);
    }
    let cpu = ThreadUsage::now().cpu_ns - cpu_started;
    times.sort_unstable();
    let at = |q: f64| times[((times.len() - 1) as f64 * q) as usize];
    Ok(RecordCost {
        p50_ns: at(0.5),
        p99_ns: at(0.99),
        max_ns: at(1.0),
        cpu_mean_ns: cpu as f64 / steps.len().max(1) as f64,
    })
}

/// Step `tick` of a run like example 1's: full-precision values that change
/// every tick, as a real trajectory's do (what a text encoding pays for).
fn synthetic_step(tick: u64) -> TickRecord {
    let t = tick as f64 * 1e-3;
    let wave = |k: f64| (t * k).sin() * 0.1 + k * 1e-3;
    let mut rec = TickRecord {
        seq: tick,
        kind: KIND_STEP,
        n: 3,
        m: 1,
        t,
        s: wave(0.7),
        f: wave(1.3),
        rt_tick: tick.saturating_sub(1),
        rt_ns: 18_000 + (tick % 977) as u32,
        ..TickRecord::default()
    };
    for i in 0..3 {
        rec.x[i] = wave(2.0 + i as f64);
        rec.x_ref[i] = wave(5.0 + i as f64);
    }
    (rec.u[0], rec.u_ad[0]) = (wave(9.0), wave(11.0));
    rec.set_timing(&TickTiming {
        tick,
        compute: 2_300 + (tick % 313) as u32,
        step_total: 3_100 + (tick % 411) as u32,
        mem_read: 210 + (tick % 37) as u32,
        forward: 190 + (tick % 41) as u32,
        mem_write: 260 + (tick % 43) as u32,
        nn_grad: 540 + (tick % 59) as u32,
        wait_gap: 80 + (tick % 17) as u32,
        probe: 900 + (tick % 97) as u32,
        signals: 0,
        ..TickTiming::default()
    });
    rec
}
