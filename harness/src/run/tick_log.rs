//! A preallocated per-tick timing record of the real-time loop, written as
//! `ticks.csv` and `misses.csv` at the end (docs/files.md): what the HTML
//! report's timeline draws. Nothing here allocates after construction; ticks
//! beyond the reserved capacity are dropped and counted, never reallocated.

use std::io::Write;

use super::monitor::MissEvent;

/// One tick as the controller handled it; ns, saturated at `u32::MAX`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TickTiming {
    /// Tick number.
    pub tick: u64,
    /// State published → control received by the plant; 0 when unknown
    /// (the tick missed, or the next state never came).
    pub round_trip: u32,
    /// State received → control published.
    pub compute: u32,
    /// State received → end of the updates.
    pub step_total: u32,
    /// Memory Read.
    pub mem_read: u32,
    /// Forward pass (before and after the read).
    pub forward: u32,
    /// Memory Write.
    pub mem_write: u32,
    /// NN weight update.
    pub nn_grad: u32,
    /// The longest scheduling gap the controller saw while waiting for the state.
    pub wait_gap: u32,
    /// The probe: the time the loop spent on its own records after the step
    /// (histograms, tick log, trajectory row), clock read included.
    pub probe: u32,
    /// Recording the adaptive signals (0 on ticks off the stride or when off).
    pub signals: u32,
}

/// Saturates `ns` into the 32-bit field of a [`TickTiming`].
pub fn sat32(ns: u64) -> u32 {
    ns.min(u32::MAX as u64) as u32
}

/// The per-tick timings of a run, preallocated.
#[derive(Debug, Clone)]
pub struct TickLog {
    ticks: Vec<TickTiming>,
    dropped: u64,
}

impl TickLog {
    /// Room for `ticks` ticks.
    pub fn with_capacity(ticks: usize) -> TickLog {
        TickLog {
            ticks: Vec::with_capacity(ticks),
            dropped: 0,
        }
    }

    /// Appends a tick, or counts it dropped when the buffer is full.
    pub fn push(&mut self, t: TickTiming) {
        if self.ticks.len() < self.ticks.capacity() {
            self.ticks.push(t);
        } else {
            self.dropped += 1;
        }
    }

    /// Sets the round trip of tick `tick`, if it is the latest one held.
    pub fn set_round_trip(&mut self, tick: u64, ns: u64) {
        if let Some(last) = self.ticks.last_mut()
            && last.tick == tick
        {
            last.round_trip = sat32(ns);
        }
    }

    /// Sets the probe and signal-recording costs of the latest tick.
    pub fn set_probe(&mut self, probe_ns: u64, signals_ns: u64) {
        if let Some(last) = self.ticks.last_mut() {
            last.probe = sat32(probe_ns);
            last.signals = sat32(signals_ns);
        }
    }

    /// The ticks held.
    pub fn ticks(&self) -> &[TickTiming] {
        &self.ticks
    }

    /// Ticks that did not fit.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Writes `ticks.csv`: one row per tick the controller handled.
    pub fn write_ticks_csv(&self, mut out: impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "tick,round_trip_ns,compute_ns,step_total_ns,mem_read_ns,forward_ns,mem_write_ns,nn_grad_ns,wait_gap_ns,probe_ns,signals_ns"
        )?;
        for t in &self.ticks {
            writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                t.tick,
                t.round_trip,
                t.compute,
                t.step_total,
                t.mem_read,
                t.forward,
                t.mem_write,
                t.nn_grad,
                t.wait_gap,
                t.probe,
                t.signals
            )?;
        }
        out.flush()
    }
}

/// Writes `misses.csv`: one row per missed tick, in the order they were settled.
pub fn write_misses_csv(misses: &[MissEvent], mut out: impl Write) -> std::io::Result<()> {
    writeln!(
        out,
        "tick,cause,host_stall,late_ns,wake_late_ns,state_ns,compute_ns,max_gap_ns"
    )?;
    for m in misses {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{}",
            m.tick,
            m.cause.name(),
            m.host_stall,
            m.late_ns,
            m.wake_late_ns,
            m.state_ns,
            m.compute_ns,
            m.max_gap_ns
        )?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::MissCause;

    #[test]
    fn a_full_log_drops_instead_of_growing_and_the_csvs_hold_every_row() {
        let mut log = TickLog::with_capacity(2);
        let cap = log.ticks.capacity();
        for tick in 0..cap as u64 + 3 {
            log.push(TickTiming {
                tick,
                compute: 7,
                ..TickTiming::default()
            });
        }
        log.set_round_trip(cap as u64 - 1, 1234);
        let misses = [MissEvent {
            tick: 1,
            cause: MissCause::StateLate,
            host_stall: true,
            late_ns: 5,
            wake_late_ns: 0,
            state_ns: 0,
            compute_ns: 0,
            max_gap_ns: 0,
        }];
        assert_eq!(log.ticks().len(), cap);
        assert_eq!(log.ticks.capacity(), cap, "never reallocated");
        assert_eq!(log.dropped(), 3);
        assert_eq!(log.ticks()[cap - 1].round_trip, 1234);
        let mut ticks = Vec::new();
        log.write_ticks_csv(&mut ticks).unwrap();
        assert_eq!(String::from_utf8(ticks).unwrap().lines().count(), cap + 1);
        let mut out = Vec::new();
        write_misses_csv(&misses, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text.lines().nth(1), Some("1,state_late,true,5,0,0,0,0"));
    }
}
