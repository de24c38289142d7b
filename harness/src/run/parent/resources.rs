//! The memory of a run's processes over time, for soaks: once a second the
//! parent reads the resident set (`VmRSS` in `/proc/<pid>/status`) of itself
//! and of each child and appends a row to `resources.csv`, flushed at once so
//! a crash keeps every row. The report gives each process's first, settled,
//! largest and last size, and the growth after warm-up that `[budget]
//! rss_growth_kb` gates. The growth leaves out the last [`TAIL`] of readings:
//! that is the run ending (results, histograms and reports being built), a
//! one-off allocation and not a leak.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::{Duration, Instant};

use serde::Serialize;

/// How often the sizes are read.
pub const SAMPLE_EVERY: Duration = Duration::from_secs(1);
/// Sizes before this are start-up (histograms, rings, shared memory being
/// touched for the first time), not growth.
pub const WARM_UP: Duration = Duration::from_secs(5);
/// Readings this close to the last one are held back from the growth: the
/// run may be ending in them.
pub const TAIL: Duration = Duration::from_secs(3);

/// One process's resident set over the run, kB.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct RssSummary {
    /// The first reading.
    pub first_kb: u64,
    /// The first reading after [`WARM_UP`] (0: the run ended before it).
    pub settled_kb: u64,
    /// The largest reading.
    pub max_kb: u64,
    /// The largest reading after warm-up and more than [`TAIL`] before the
    /// last one: the steady run (0: none yet).
    pub steady_max_kb: u64,
    /// The last reading.
    pub last_kb: u64,
    /// Readings taken.
    pub samples: u64,
}

impl RssSummary {
    fn add(&mut self, kb: u64, warm: bool) {
        if self.samples == 0 {
            self.first_kb = kb;
        }
        if warm && self.settled_kb == 0 {
            self.settled_kb = kb;
        }
        self.max_kb = self.max_kb.max(kb);
        self.last_kb = kb;
        self.samples += 1;
    }

    /// A reading now older than [`TAIL`]: part of the steady run if warm.
    fn steady(&mut self, kb: u64, warm: bool) {
        if warm {
            self.steady_max_kb = self.steady_max_kb.max(kb);
        }
    }

    /// How far it grew in the steady run (its largest − settled), kB;
    /// `None` when the run was too short to have one.
    pub fn growth_kb(&self) -> Option<u64> {
        (self.settled_kb > 0 && self.steady_max_kb > 0)
            .then(|| self.steady_max_kb.saturating_sub(self.settled_kb))
    }
}

/// One row of `resources.csv`, held for [`TAIL`] before it counts as steady.
#[derive(Debug, Clone, Copy)]
struct Reading {
    at: Duration,
    warm: bool,
    kb: [Option<u64>; 3],
}

/// `report.json` `resources`: each process's resident set.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ResourceSummary {
    /// The parent (`mannhil run`, which also writes the recording).
    pub parent: RssSummary,
    /// The controller process.
    pub controller: RssSummary,
    /// The built-in plant process (none for an external plant).
    pub plant: Option<RssSummary>,
}

impl ResourceSummary {
    /// The largest growth after warm-up of any process, kB; `None` when the
    /// run was shorter than the warm-up.
    pub fn growth_kb(&self) -> Option<u64> {
        [Some(self.parent), Some(self.controller), self.plant]
            .into_iter()
            .flatten()
            .filter_map(|r| r.growth_kb())
            .max()
    }
}

/// The resident set of `pid`, kB; `None` once it is gone.
pub fn rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Writes `resources.csv` and keeps the summary.
pub struct ResourceLog {
    out: BufWriter<File>,
    started: Instant,
    next: Instant,
    held: std::collections::VecDeque<Reading>,
    summary: ResourceSummary,
}

impl ResourceLog {
    /// Creates `resources.csv` in `dir`; `with_plant` when the plant is ours.
    pub fn create(dir: &Path, with_plant: bool) -> std::io::Result<ResourceLog> {
        let mut out = BufWriter::new(File::create(dir.join("resources.csv"))?);
        writeln!(out, "t_s,parent_rss_kb,controller_rss_kb,plant_rss_kb")?;
        out.flush()?;
        let now = Instant::now();
        Ok(ResourceLog {
            out,
            started: now,
            next: now,
            held: std::collections::VecDeque::new(),
            summary: ResourceSummary {
                plant: with_plant.then(RssSummary::default),
                ..ResourceSummary::default()
            },
        })
    }

    /// Reads and writes the sizes if a second has passed since the last row.
    pub fn sample_if_due(&mut self, controller: u32, plant: Option<u32>) -> std::io::Result<()> {
        let now = Instant::now();
        if now < self.next {
            return Ok(());
        }
        self.next = now + SAMPLE_EVERY;
        let elapsed = now - self.started;
        let warm = elapsed >= WARM_UP;
        let parent = rss_kb(std::process::id());
        let ctrl = rss_kb(controller);
        let pl = plant.and_then(rss_kb);
        let cell = |v: Option<u64>| v.map_or(String::new(), |kb| kb.to_string());
        writeln!(
            self.out,
            "{:.3},{},{},{}",
            elapsed.as_secs_f64(),
            cell(parent),
            cell(ctrl),
            cell(pl)
        )?;
        self.out.flush()?;
        let kb = [parent, ctrl, pl];
        self.each_process(kb, |s, kb| s.add(kb, warm));
        self.held.push_back(Reading {
            at: elapsed,
            warm,
            kb,
        });
        while let Some(old) = self.held.front().copied()
            && old.at + TAIL < elapsed
        {
            self.held.pop_front();
            self.each_process(old.kb, |s, kb| s.steady(kb, old.warm));
        }
        Ok(())
    }

    /// Applies `f` to each process's summary with its reading, if any.
    fn each_process(&mut self, kb: [Option<u64>; 3], mut f: impl FnMut(&mut RssSummary, u64)) {
        let s = &mut self.summary;
        let summaries = [
            Some(&mut s.parent),
            Some(&mut s.controller),
            s.plant.as_mut(),
        ];
        for (summary, kb) in summaries.into_iter().zip(kb) {
            if let (Some(summary), Some(kb)) = (summary, kb) {
                f(summary, kb);
            }
        }
    }

    /// The summary so far.
    pub fn finish(self) -> ResourceSummary {
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(r: &mut RssSummary, kb: u64, warm: bool, steady: bool) {
        r.add(kb, warm);
        if steady {
            r.steady(kb, warm);
        }
    }

    #[test]
    fn growth_counts_only_the_steady_run() {
        let mut r = RssSummary::default();
        reading(&mut r, 1_000, false, true);
        reading(&mut r, 50_000, false, true);
        assert_eq!(r.growth_kb(), None, "start-up only");
        reading(&mut r, 52_000, true, true);
        reading(&mut r, 52_500, true, true);
        reading(&mut r, 52_100, true, true);
        assert_eq!(r.growth_kb(), Some(500));
        // The run's end builds its reports: the last readings are held back.
        reading(&mut r, 60_000, true, false);
        assert_eq!(r.growth_kb(), Some(500), "the ending is not growth");
        assert_eq!(
            (r.first_kb, r.max_kb, r.last_kb, r.samples),
            (1_000, 60_000, 60_000, 6)
        );
    }

    #[test]
    fn the_log_reads_this_process_and_keeps_every_row_on_disk() {
        let dir = tempfile::tempdir().unwrap();
        let mut log = ResourceLog::create(dir.path(), false).unwrap();
        let me = std::process::id();
        log.sample_if_due(me, None).unwrap();
        log.sample_if_due(me, None).unwrap();
        let text = std::fs::read_to_string(dir.path().join("resources.csv")).unwrap();
        assert_eq!(
            text.lines().count(),
            2,
            "one row: the second call was not due\n{text}"
        );
        let s = log.finish();
        // Both columns read this process, one read after the other: the
        // same resident set, give or take what the first read allocated.
        let (parent, controller) = (s.parent.first_kb, s.controller.first_kb);
        assert!(
            parent > 0 && parent.abs_diff(controller) <= 1024,
            "{parent} vs {controller} kB"
        );
        assert!(s.plant.is_none());
        assert!(rss_kb(u32::MAX).is_none(), "no such process");
    }
}
