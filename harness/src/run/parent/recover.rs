//! `report.json` rebuilt from what a run streamed into its directory
//! (`config.toml`, `ticks.csv`, `misses.csv`) when the parent died before
//! writing it (SIGKILL, a power cut). The rebuilt report is incomplete and
//! says so: endings, probes and transport counts died with the parent.

use std::path::Path;

use anyhow::Context;
use mannhil_sdk::usage::PauseKind;

use super::issues::RunIssue;
use super::report::{Collected, RunReport};
use crate::config::ScenarioConfig;
use crate::run::controller::monitor::{DeadlineMonitor, MissCause, MissEvent};
use crate::run::latency::{LatencySet, Row};
use crate::run::timing::RunTiming;

/// The error line every rebuilt report carries.
pub const RECOVERED_NOTE: &str = "this report.json was rebuilt by `mannhil report` from the files \
     the run streamed (ticks.csv, misses.csv): the parent never finished the run (it was killed?); \
     the endings, probes, transport counts and the last ticks' fates are unknown";

/// Whether `dir` is a run directory that lost its report: the written
/// `config.toml` and the streamed `ticks.csv`, no `report.json`.
pub fn needs_recovery(dir: &Path) -> bool {
    !dir.join("report.json").exists()
        && dir.join("config.toml").is_file()
        && dir.join("ticks.csv").is_file()
}

/// The report of the run in `dir`, rebuilt from its streamed files.
pub fn recover_report(dir: &Path) -> anyhow::Result<RunReport> {
    let config = ScenarioConfig::load(&dir.join("config.toml"), &[])?;
    let timing = RunTiming::resolve(&config.run)?;
    let ticks = std::fs::read_to_string(dir.join("ticks.csv")).context("reading ticks.csv")?;
    let (latency, steps, last_tick) = latency_of(&ticks)?;
    let misses = match std::fs::read_to_string(dir.join("misses.csv")) {
        Ok(text) => parse_misses(&text)?,
        Err(_) => Vec::new(),
    };
    let monitor =
        DeadlineMonitor::new(timing.deadline.0, timing.stall.0).with_period(timing.period.0);
    let mut deadline = replay_misses(monitor, &misses, last_tick).summary(0, 0);
    // misses.csv does not say which misses were lost states.
    deadline.weakly_hard.lost_states = None;
    let loop_time_s = steps as f64 / config.run.rate_hz;
    let mut report = RunReport::merge(Collected {
        run_id: "unknown (the parent died)".into(),
        clock: config.run.clock,
        wait: config.run.wait,
        rate_hz: config.run.rate_hz,
        wall_time_s: loop_time_s,
        plant: None,
        external_plant: config.plant_is_external(),
        controller: None,
        recording: None,
        resources: None,
        errors: vec![RunIssue::Recovered],
    });
    report.steps = steps;
    report.loop_time_s = loop_time_s;
    report.steps_per_s = config.run.rate_hz;
    report.deadline = Some(deadline);
    report.latency_ns = Some(latency.summaries());
    Ok(report)
}

/// The latency rows `ticks.csv` holds (its `<row>_ns` columns), the steps
/// it counts and its last tick.
fn latency_of(text: &str) -> anyhow::Result<(LatencySet, u64, Option<u64>)> {
    let mut lines = text.lines();
    let header = lines.next().context("ticks.csv is empty")?;
    let rows: Vec<Option<Row>> = header
        .split(',')
        .map(|c| {
            let name = c.strip_suffix("_ns")?;
            Row::ALL.iter().copied().find(|r| r.name() == name)
        })
        .collect();
    let mut latency = LatencySet::new();
    let (mut steps, mut last) = (0, None);
    for line in lines.filter(|l| !l.is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        // A row cut short by the kill is not a step.
        if cells.len() != rows.len() {
            continue;
        }
        steps += 1;
        last = cells[0].parse().ok().or(last);
        for (row, cell) in rows.iter().zip(&cells) {
            if let (Some(row), Ok(ns)) = (row, cell.parse::<u64>())
                && ns > 0
            {
                latency.record(*row, ns);
            }
        }
    }
    Ok((latency, steps, last))
}

/// The rows of `misses.csv` (docs/files.md) as miss events.
fn parse_misses(text: &str) -> anyhow::Result<Vec<MissEvent>> {
    let mut events = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 8 {
            continue;
        }
        let num = |k: usize| -> anyhow::Result<u64> {
            f[k].parse()
                .with_context(|| format!("misses.csv line {}: {:?}", i + 1, f[k]))
        };
        let cause = MissCause::ALL.iter().copied().find(|c| c.name() == f[1]);
        let cause =
            cause.with_context(|| format!("misses.csv line {}: cause {:?}", i + 1, f[1]))?;
        events.push(MissEvent {
            tick: num(0)?,
            cause,
            stall: PauseKind::ALL.iter().copied().find(|k| k.name() == f[2]),
            late_ns: num(3)?,
            wake_late_ns: num(4)?,
            state_ns: num(5)?,
            compute_ns: num(6)?,
            max_gap_ns: num(7)?,
        });
    }
    events.sort_by_key(|e| e.tick);
    Ok(events)
}

/// Every tick up to the last seen, met unless `misses` (sorted) holds it.
fn replay_misses(
    mut monitor: DeadlineMonitor,
    misses: &[MissEvent],
    last_tick: Option<u64>,
) -> DeadlineMonitor {
    let end = misses.last().map(|e| e.tick).max(last_tick);
    let Some(end) = end else {
        return monitor;
    };
    let mut next = misses.iter().peekable();
    for tick in 0..=end {
        match next.peek() {
            Some(e) if e.tick == tick => {
                monitor.replay(**e);
                while next.peek().is_some_and(|e| e.tick == tick) {
                    next.next();
                }
            }
            _ => monitor.on_time(),
        }
    }
    monitor
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_misses_rebuild_the_latency_rows_and_the_deadline() {
        let ticks = "tick,round_trip_ns,compute_ns,wait_gap_ns\n0,0,900,0\n1,5000,1100,0\n2,4000,1000,0\n3,40";
        let (latency, steps, last) = latency_of(ticks).unwrap();
        assert_eq!((steps, last), (3, Some(2)), "the cut row is not a step");
        let s = latency.summaries();
        assert_eq!(s[Row::Compute].count, 3);
        assert_eq!(s[Row::RoundTrip].count, 2, "0: not known yet");
        let misses = parse_misses(
            "tick,cause,stall,late_ns,wake_late_ns,state_ns,compute_ns,max_gap_ns\n\
             2,state_late,hypervisor,5,0,0,0,0\n1,compute_overrun,,7,0,0,9,0\n",
        )
        .unwrap();
        let d = replay_misses(DeadlineMonitor::new(1_000, 50), &misses, last).summary(0, 0);
        assert_eq!((d.met, d.misses, d.max_streak), (1, 2, 2));
        assert_eq!(d.stall_kinds[PauseKind::Hypervisor], 1);
        assert_eq!(d.unexplained_by_cause[MissCause::ComputeOverrun], 1);
    }
}
