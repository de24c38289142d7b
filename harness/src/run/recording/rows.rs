//! The per-tick timing rows of the real-time loop and the rows of
//! `ticks.csv` and `misses.csv` (docs/files.md), what the HTML report's
//! timeline draws; the parent streams them from the recording
//! ([`super::sink`]).

use std::io::Write;

use iceoryx2::prelude::ZeroCopySend;

use crate::run::controller::monitor::MissEvent;

/// One tick as the controller handled it; ns, saturated at `u32::MAX`.
/// Fixed layout: it travels as is inside the recording's `TickRecord`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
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
    /// State received → the step's start (its checks and command).
    pub receipt_checks: u32,
    /// Hedging and the tracking error.
    pub hedge_observe: u32,
    /// Memory Read.
    pub mem_read: u32,
    /// Forward pass and `u_k`.
    pub forward: u32,
    /// Loaning, filling and stamping the control.
    pub publish: u32,
    /// Memory Write.
    pub mem_write: u32,
    /// NN weight update.
    pub nn_grad: u32,
    /// The longest scheduling gap the controller saw while waiting for the state.
    pub wait_gap: u32,
    /// The probe: the time the loop spent on its own instruments after the
    /// previous tick's step (settling, histograms, metrics, signals and the
    /// hand-off of its record to the parent), clock reads included.
    pub probe: u32,
    /// Recording the adaptive signals (0 on ticks off the stride or when off).
    pub signals: u32,
}

/// Saturates `ns` into the 32-bit field of a [`TickTiming`].
pub fn sat32(ns: u64) -> u32 {
    ns.min(u32::MAX as u64) as u32
}

/// A timing field of `ticks.csv` and `/ticks`: its name and how to read it.
pub type TickField = (&'static str, fn(&TickTiming) -> u32);

/// The fields after `tick`, in `ticks.csv`'s column order, each a `uint32`
/// of ns: the one list that a new timing field joins (`/ticks` and
/// `ticks.csv` are both written from it).
pub const TICK_FIELDS: &[TickField] = &[
    ("round_trip_ns", |t| t.round_trip),
    ("compute_ns", |t| t.compute),
    ("step_total_ns", |t| t.step_total),
    ("receipt_checks_ns", |t| t.receipt_checks),
    ("hedge_observe_ns", |t| t.hedge_observe),
    ("mem_read_ns", |t| t.mem_read),
    ("forward_ns", |t| t.forward),
    ("publish_ns", |t| t.publish),
    ("mem_write_ns", |t| t.mem_write),
    ("nn_grad_ns", |t| t.nn_grad),
    ("wait_gap_ns", |t| t.wait_gap),
    ("probe_ns", |t| t.probe),
    ("signals_ns", |t| t.signals),
];

/// The header of `ticks.csv` (docs/files.md): `tick`, then [`TICK_FIELDS`].
pub fn ticks_header() -> String {
    let mut h = String::from("tick");
    for (name, _) in TICK_FIELDS {
        h.push(',');
        h.push_str(name);
    }
    h
}

/// The header of `misses.csv` (docs/files.md).
pub const MISSES_HEADER: &str =
    "tick,cause,stall,late_ns,wake_late_ns,state_ns,compute_ns,max_gap_ns";

/// Appends one row of `ticks.csv`: a tick the controller handled.
pub fn write_tick_row(out: &mut impl Write, t: &TickTiming) -> std::io::Result<()> {
    write!(out, "{}", t.tick)?;
    for (_, value) in TICK_FIELDS {
        write!(out, ",{}", value(t))?;
    }
    writeln!(out)
}

/// Appends one row of `misses.csv`: a missed tick, in settling order.
pub fn write_miss_row(out: &mut impl Write, m: &MissEvent) -> std::io::Result<()> {
    writeln!(
        out,
        "{},{},{},{},{},{},{},{}",
        m.tick,
        m.cause.name(),
        m.stall.map_or("", |k| k.name()),
        m.late_ns,
        m.wake_late_ns,
        m.state_ns,
        m.compute_ns,
        m.max_gap_ns
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::MissCause;

    #[test]
    fn rows_follow_their_headers() {
        let mut out = Vec::new();
        let t = TickTiming {
            tick: 3,
            round_trip: 1234,
            compute: 7,
            ..TickTiming::default()
        };
        write_tick_row(&mut out, &t).unwrap();
        let miss = MissEvent {
            tick: 1,
            cause: MissCause::StateLate,
            stall: Some(mannhil_sdk::usage::PauseKind::Hypervisor),
            late_ns: 5,
            wake_late_ns: 0,
            state_ns: 0,
            compute_ns: 0,
            max_gap_ns: 0,
        };
        write_miss_row(&mut out, &miss).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "3,1234,7,0,0,0,0,0,0,0,0,0,0,0",
                "1,state_late,hypervisor,5,0,0,0,0"
            ]
        );
        assert_eq!(ticks_header().split(',').count(), 14);
        assert!(ticks_header().starts_with("tick,round_trip_ns,compute_ns,"));
        assert_eq!(MISSES_HEADER.split(',').count(), 8);
    }
}
