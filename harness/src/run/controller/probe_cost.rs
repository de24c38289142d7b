//! What the controller's instruments cost and where its receipt → publish
//! span goes (docs/timing.md "Probe effect"): the span's five parts, which
//! add up to `compute` tick by tick, and the cost of every probe beside them.

use serde::{Deserialize, Serialize};

use super::stepper::SPAN_CLOCK_READS;
use crate::clock::ClockCost;
use crate::run::latency::{PerRow, Row};

/// The parts of the receipt → publish span, in order: each tick's `compute`
/// is exactly their sum (one clock read ends each).
pub const SPAN_PARTS: [Row; 5] = [
    Row::ReceiptChecks,
    Row::HedgeObserve,
    Row::MemRead,
    Row::Forward,
    Row::Publish,
];

/// The controller's probes and their measured cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ProbeCost {
    /// One `CLOCK_MONOTONIC` read (vDSO), ns.
    pub clock_read: ClockCost,
    /// Clock reads in each tick's receipt → publish span.
    pub span_clock_reads: u32,
    /// One `getrusage(RUSAGE_THREAD)` reading (a system call), ns.
    pub usage_read: ClockCost,
    /// Usage marks taken in the waits' slack, off the critical path.
    pub usage_marks: u64,
    /// Usage reads after spans that reached the stall threshold (after the
    /// control was out).
    pub usage_reads: u64,
}

impl ProbeCost {
    /// The probes of a loop that took `usage_marks` marks and `usage_reads`
    /// reads, with the costs measured now.
    pub fn measure(usage_marks: u64, usage_reads: u64) -> ProbeCost {
        ProbeCost {
            clock_read: crate::clock::calibrate_clock_cost(),
            span_clock_reads: SPAN_CLOCK_READS,
            usage_read: mannhil_sdk::usage::calibrate_usage_cost(),
            usage_marks,
            usage_reads,
        }
    }
}

/// One part of the span: its mean and median, ns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpanPart {
    /// The latency row.
    pub row: Row,
    /// Mean, ns.
    pub mean_ns: f64,
    /// Median, ns.
    pub p50_ns: u64,
}

/// `compute` broken into its parts: the means add up exactly, less the
/// histograms' rounding, which is the residual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpanBreakdown {
    /// The span's parts, in order.
    pub parts: Vec<SpanPart>,
    /// `compute`'s mean, ns.
    pub compute_mean_ns: f64,
    /// `compute`'s median, ns.
    pub compute_p50_ns: u64,
    /// `compute`'s mean less the parts' means, ns.
    pub residual_mean_ns: f64,
    /// Of the span, its clock reads (one per part at the median cost), ns.
    pub clock_reads_ns: f64,
}

impl SpanBreakdown {
    /// The breakdown of the rows in `latency`, with clock reads of `clock`.
    pub fn of(latency: &PerRow<crate::run::LatencySummary>, clock: &ClockCost) -> SpanBreakdown {
        let parts: Vec<SpanPart> = SPAN_PARTS
            .iter()
            .map(|&row| SpanPart {
                row,
                mean_ns: latency[row].mean,
                p50_ns: latency[row].p50,
            })
            .collect();
        let compute = &latency[Row::Compute];
        let sum: f64 = parts.iter().map(|p| p.mean_ns).sum();
        SpanBreakdown {
            parts,
            compute_mean_ns: compute.mean,
            compute_p50_ns: compute.p50,
            residual_mean_ns: compute.mean - sum,
            clock_reads_ns: SPAN_PARTS.len() as f64 * clock.p50_ns as f64,
        }
    }

    /// One line: `compute mean 412 ns = receipt_checks 60 + … ; residual 0,
    /// clock reads ≈ 150 of it`.
    pub fn line(&self) -> String {
        let parts: Vec<String> = self
            .parts
            .iter()
            .map(|p| format!("{} {:.0}", p.row.name(), p.mean_ns))
            .collect();
        format!(
            "compute mean {:.0} ns = {}; residual {:.0}, of which clock reads ≈ {:.0}",
            self.compute_mean_ns,
            parts.join(" + "),
            self.residual_mean_ns,
            self.clock_reads_ns
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::LatencySet;

    #[test]
    fn the_parts_add_up_to_compute_and_the_rest_is_the_residual() {
        let mut set = LatencySet::new();
        for (row, ns) in [
            (Row::ReceiptChecks, 100),
            (Row::HedgeObserve, 50),
            (Row::MemRead, 200),
            (Row::Forward, 300),
            (Row::Publish, 80),
            (Row::Compute, 740),
        ] {
            set.record(row, ns);
        }
        let clock = ClockCost {
            p50_ns: 30,
            p99_ns: 60,
        };
        let b = SpanBreakdown::of(&set.summaries(), &clock);
        assert_eq!(b.parts.len(), 5);
        assert!((b.residual_mean_ns - 10.0).abs() < 2.0, "{b:?}");
        assert_eq!(b.clock_reads_ns, 150.0);
        assert!(
            b.line()
                .starts_with("compute mean 740 ns = receipt_checks 100 + ")
        );
    }
}
