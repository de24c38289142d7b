//! The parent's writers of a recorded run: `trajectory.csv`, `ticks.csv`,
//! `misses.csv` and `recording.mcap`, fed one [`TickRecord`] at a time while
//! the run runs. Memory stays flat: a record is written as it comes, but for
//! the one timing row that waits for its round trip (known with the next
//! record), and the MCAP writer's index of one segment's chunks.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;

use super::mcap::{McapOut, segment_name};
use super::record::{KIND_MISS, KIND_STEP, TickRecord};
use super::rows::{MISSES_HEADER, TickTiming, ticks_header, write_miss_row, write_tick_row};
use crate::record::{TickRow, TrajectoryWriter};

/// The four files of a recorded run, open for appending.
pub struct RunFiles {
    trajectory: TrajectoryWriter<File>,
    ticks: BufWriter<File>,
    misses: BufWriter<File>,
    /// The open segment (none only after starting the next one failed).
    mcap: Option<McapOut>,
    out: PathBuf,
    segment_period: Duration,
    segment_started: Instant,
    period_ns: u64,
    pending: Option<TickTiming>,
    unflushed: bool,
    /// What was written so far.
    pub counts: FileCounts,
}

/// What a [`RunFiles`] has written.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FileCounts {
    /// Step records (rows of `trajectory.csv` and `ticks.csv`).
    pub steps: u64,
    /// Miss records (rows of `misses.csv`).
    pub miss_rows: u64,
    /// MCAP chunks closed.
    pub chunks: u64,
    /// MCAP segments (files) started.
    pub segments: u32,
}

impl RunFiles {
    /// Creates the files in `out` for `n` states and `m` inputs, headers
    /// written; messages are stamped with `tick · period_ns`, and a new MCAP
    /// segment starts every `segment_period`.
    pub fn create(
        out: &Path,
        (n, m): (usize, usize),
        period_ns: u64,
        segment_period: Duration,
    ) -> anyhow::Result<RunFiles> {
        let create =
            |name: &str| File::create(out.join(name)).with_context(|| format!("creating {name}"));
        let trajectory = TrajectoryWriter::new(create("trajectory.csv")?, n, m)?;
        let mut ticks = BufWriter::with_capacity(1 << 16, create("ticks.csv")?);
        writeln!(ticks, "{}", ticks_header())?;
        let mut misses = BufWriter::new(create("misses.csv")?);
        writeln!(misses, "{MISSES_HEADER}")?;
        Ok(RunFiles {
            trajectory,
            ticks,
            misses,
            mcap: Some(McapOut::create(&out.join(segment_name(0)))?),
            out: out.to_path_buf(),
            segment_period,
            segment_started: Instant::now(),
            period_ns,
            pending: None,
            unflushed: false,
            counts: FileCounts {
                segments: 1,
                ..FileCounts::default()
            },
        })
    }

    /// Names the plant's extra signals (columns of `trajectory.csv` after
    /// `f_hat`); only before the first step.
    pub fn name_extras(&mut self, names: &[String]) {
        self.trajectory.add_columns(names);
    }

    /// Writes what `rec` holds.
    pub fn take(&mut self, rec: &TickRecord) -> anyhow::Result<()> {
        if let Some(p) = self.pending.as_mut()
            && rec.rt_ns > 0
            && p.tick == rec.rt_tick
        {
            p.round_trip = rec.rt_ns;
        }
        let log_time = rec.tick.saturating_mul(self.period_ns);
        self.unflushed = true;
        match rec.kind {
            KIND_STEP => {
                self.write_pending()?;
                let (n, m) = (rec.n as usize, rec.m as usize);
                let row = TickRow {
                    t: rec.t,
                    x: &rec.x[..n],
                    x_ref: &rec.x_ref[..n],
                    s: rec.s,
                    u: &rec.u[..m],
                    u_ad: &rec.u_ad[..m],
                    f: rec.f,
                    extra: &rec.extra[..(rec.n_extra as usize).min(rec.extra.len())],
                };
                self.trajectory.write(&row)?;
                self.mcap()?.trajectory(log_time, rec)?;
                self.pending = Some(rec.timing_row());
                self.counts.steps += 1;
            }
            KIND_MISS => {
                let event = rec.miss_event();
                write_miss_row(&mut self.misses, &event)?;
                self.mcap()?.miss(log_time, &event)?;
                self.counts.miss_rows += 1;
            }
            _ => {}
        }
        Ok(())
    }

    /// The open MCAP segment.
    fn mcap(&mut self) -> anyhow::Result<&mut McapOut> {
        self.mcap
            .as_mut()
            .context("no MCAP segment is open (starting the next one failed)")
    }

    fn write_pending(&mut self) -> anyhow::Result<()> {
        if let Some(t) = self.pending.take() {
            write_tick_row(&mut self.ticks, &t)?;
            let log_time = t.tick.saturating_mul(self.period_ns);
            self.mcap()?.tick(log_time, &t)?;
        }
        Ok(())
    }

    /// Closes the MCAP chunk and hands every file's buffer to the kernel, so
    /// that what was written so far survives a SIGKILL of any process.
    /// A segment that has run its period is finished and the next one begun.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        if self.flush_files()? && self.segment_started.elapsed() >= self.segment_period {
            self.next_segment()?;
        }
        Ok(())
    }

    /// Flushes what was written since the last flush; whether there was any.
    fn flush_files(&mut self) -> anyhow::Result<bool> {
        if !std::mem::take(&mut self.unflushed) {
            return Ok(false);
        }
        self.mcap()?.flush()?;
        self.trajectory.flush()?;
        self.ticks.flush()?;
        self.misses.flush()?;
        self.counts.chunks += 1;
        Ok(true)
    }

    /// Finishes the MCAP segment, then starts the next one: one after the
    /// other, so that the new writer's buffers (its compressor, its index)
    /// reuse the old one's memory instead of growing the heap past it.
    fn next_segment(&mut self) -> anyhow::Result<()> {
        let path = self.out.join(segment_name(self.counts.segments));
        if let Some(done) = self.mcap.take() {
            done.finish()?;
            return_freed_memory();
        }
        self.mcap = Some(McapOut::create(&path)?);
        self.counts.segments += 1;
        self.segment_started = Instant::now();
        Ok(())
    }

    /// Writes the last timing row, the MCAP summary, and flushes all;
    /// returns what was written in all.
    pub fn finish(mut self) -> (FileCounts, anyhow::Result<()>) {
        let result = self
            .write_pending()
            .and_then(|()| self.flush_files())
            .and_then(|_| self.mcap.take().map_or(Ok(()), McapOut::finish));
        (self.counts, result)
    }
}

/// Hands the heap a finished segment freed back to the kernel. glibc keeps
/// freed memory mapped, and a finished writer's chunk index and compressor
/// buffers leave holes the next writer does not fit exactly: without this,
/// the parent's RSS rose by ~0.3 MB at every rotation of a 1-hour soak.
fn return_freed_memory() {
    // SAFETY: malloc_trim only releases free pages of the malloc heap.
    #[cfg(target_env = "gnu")]
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::controller::monitor::MissCause;
    use crate::run::recording::record::KIND_SETTLED;

    fn step(tick: u64) -> TickRecord {
        let mut rec = TickRecord {
            kind: KIND_STEP,
            n: 3,
            m: 1,
            t: tick as f64 * 1e-3,
            rt_tick: tick.saturating_sub(1),
            rt_ns: 900 + tick as u32,
            ..TickRecord::default()
        };
        rec.set_timing(&TickTiming {
            tick,
            compute: 7,
            ..TickTiming::default()
        });
        rec
    }

    fn messages(path: &Path) -> Vec<String> {
        let bytes = std::fs::read(path).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap().channel.topic.clone())
            .collect()
    }

    #[test]
    fn rows_stream_to_every_file_and_segments_are_whole_mcap_files() {
        let dir = tempfile::tempdir().unwrap();
        let mut files = RunFiles::create(dir.path(), (3, 1), 1_000_000, Duration::ZERO).unwrap();
        let mut miss = TickRecord::default();
        miss.set_miss(&crate::run::MissEvent {
            tick: 1,
            cause: MissCause::ComputeOverrun,
            stall: None,
            late_ns: 5,
            wake_late_ns: 0,
            state_ns: 0,
            compute_ns: 9,
            max_gap_ns: 0,
        });
        for rec in [step(0), miss, step(1), step(2)] {
            files.take(&rec).unwrap();
            files.flush().unwrap();
        }
        let settled = TickRecord {
            kind: KIND_SETTLED,
            rt_tick: 2,
            rt_ns: 77,
            ..TickRecord::default()
        };
        files.take(&settled).unwrap();
        let (counts, result) = files.finish();
        result.unwrap();
        assert_eq!((counts.steps, counts.miss_rows, counts.segments), (3, 1, 5));
        let ticks = std::fs::read_to_string(dir.path().join("ticks.csv")).unwrap();
        let round_trips: Vec<&str> = ticks.lines().skip(1).map(|l| &l[2..5]).collect();
        assert_eq!(round_trips, ["901", "902", "77,"]);
        let misses = std::fs::read_to_string(dir.path().join("misses.csv")).unwrap();
        assert_eq!(misses.lines().nth(1), Some("1,compute_overrun,,5,0,0,9,0"));
        let trajectory = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
        assert_eq!(trajectory.lines().count(), 4);
        let topics: Vec<String> = (0..counts.segments)
            .flat_map(|i| messages(&dir.path().join(segment_name(i))))
            .collect();
        assert_eq!(
            topics,
            [
                "/trajectory",
                "/misses",
                "/ticks",
                "/trajectory",
                "/ticks",
                "/trajectory",
                "/ticks"
            ]
        );
    }
}
