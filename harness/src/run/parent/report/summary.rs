//! The one-screen summary of a run's `report.json`, printed at the end of a run.

use std::fmt::Write as _;

use super::RunReport;
use crate::run::{DeadlineSummary, RecordingSummary, ResourceSummary};

impl RunReport {
    /// The summary table printed at the end of a run.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        self.write_headline(&mut s);
        if let Some(offer) = &self.plant_offer {
            let _ = writeln!(s, "  the plant offered {offer}");
        }
        self.write_latency_table(&mut s);
        self.write_probes(&mut s);
        if let Some(d) = &self.deadline {
            write_deadline(&mut s, d);
        }
        if let Some(line) = self.transport.summary_line() {
            let _ = writeln!(s, "  {line}");
        }
        if let Some(r) = &self.recording {
            write_recording(&mut s, r);
        }
        if let Some(r) = &self.resources {
            write_memory(&mut s, r);
        }
        for e in &self.errors {
            let _ = writeln!(s, "  error: {e}");
        }
        s
    }

    /// The first line: steps, modes, rate, throughput and times, and whether
    /// the run was incomplete.
    fn write_headline(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "  {} steps, {} clock, {} wait, {} Hz: {:.0} steps/s over {:.3} s of loop ({:.2} s in all){}",
            self.steps,
            self.clock,
            self.wait,
            self.rate_hz,
            self.steps_per_s,
            self.loop_time_s,
            self.wall_time_s,
            if self.complete { "" } else { "  [INCOMPLETE]" }
        );
    }

    /// Where `compute` went, and what the probes cost beside it.
    fn write_probes(&self, s: &mut String) {
        if let Some(span) = &self.compute_span {
            let _ = writeln!(s, "  {}", span.line());
        }
        if let Some(p) = &self.probes {
            let _ = writeln!(
                s,
                "  probes: {} clock reads in the span at {} ns; {} usage marks in the waits' slack and {} reads after slow spans, {} ns each (p50)",
                p.span_clock_reads,
                p.clock_read.p50_ns,
                p.usage_marks,
                p.usage_reads,
                p.usage_read.p50_ns
            );
        }
    }

    /// The latency table: a header, then one line per row that has samples.
    fn write_latency_table(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "  {:<14} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10}",
            "ns", "count", "p50", "p99", "p99.9", "max", "mean"
        );
        for (row, v) in self.latency_ns.iter().flatten() {
            if v.count == 0 {
                continue;
            }
            let _ = writeln!(
                s,
                "  {:<14} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10.1}",
                row.name(),
                v.count,
                v.p50,
                v.p99,
                v.p999,
                v.max,
                v.mean
            );
        }
    }
}

/// The deadline line (misses, their explanations, streak, overruns, late
/// discards) and the worst miss, if any.
fn write_deadline(s: &mut String, d: &DeadlineSummary) {
    let _ = writeln!(
        s,
        "  deadline misses {} (stalls explain {}: {}; unexplained {}; {}), longest streak {}, overruns {}, late discarded {}",
        d.misses,
        d.explained_by_stall,
        d.stall_text(),
        d.unexplained,
        d.causes_text(),
        d.max_streak,
        d.overruns,
        d.late_discarded
    );
    let wh = &d.weakly_hard;
    let lost = wh
        .lost_states
        .as_ref()
        .map_or("not known".into(), |p| p.text());
    let _ = writeln!(
        s,
        "  weakly-hard (most in any K ticks): misses {}; lost states {lost}",
        wh.misses.text()
    );
    if let Some(w) = d.worst.first() {
        let _ = writeln!(
            s,
            "  worst miss: tick {} ({}, {} µs late{})",
            w.tick,
            w.cause.name(),
            w.late_ns / 1000,
            w.stall_note()
        );
    }
}

/// The recording line: what was recorded where, what was lost, and why it
/// stopped if it did.
fn write_recording(s: &mut String, r: &RecordingSummary) {
    let _ = writeln!(
        s,
        "  recording: {} steps, {} misses in {} ({} chunks); lost records {}, misses not recorded {}{}",
        r.steps,
        r.misses,
        r.file,
        r.chunks,
        r.lost,
        r.misses_unrecorded,
        r.error
            .as_ref()
            .map_or(String::new(), |e| format!("; stopped: {e}"))
    );
}

/// The memory line: each process's largest resident set and the growth
/// after the warm-up.
fn write_memory(s: &mut String, r: &ResourceSummary) {
    let mb = |kb: u64| kb as f64 / 1024.0;
    let plant = r
        .plant
        .map_or(String::new(), |p| format!(", plant {:.1}", mb(p.max_kb)));
    let growth = r
        .growth_kb()
        .map_or("– (shorter than the warm-up)".into(), |g| {
            format!("{g} kB")
        });
    let _ = writeln!(
        s,
        "  memory (largest RSS, MB): parent {:.1}, controller {:.1}{plant}; growth after warm-up {growth}",
        mb(r.parent.max_kb),
        mb(r.controller.max_kb),
    );
}
