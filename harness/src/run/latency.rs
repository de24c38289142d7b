//! The docs/timing.md latency rows as HdrHistograms (ns, 3 significant digits),
//! their docs/files.md summaries, and the HdrHistogram interval log they are saved in.

use std::io::Write;
use std::time::Duration;

use hdrhistogram::Histogram;
use hdrhistogram::serialization::V2Serializer;
use hdrhistogram::serialization::interval_log::{IntervalLogWriterBuilder, Tag};
use serde::{Deserialize, Serialize};

/// The highest latency a histogram holds, ns (larger values are clamped to it).
pub const HIGHEST_NS: u64 = 60_000_000_000;

/// Each docs/timing.md row, in report order. Adding a row is adding a
/// variant here: histograms, summaries, `report.json`, the budget and the
/// terminal table all iterate over [`Row::ALL`].
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    enum_map::Enum,
    strum::VariantArray,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Row {
    /// Scheduled tick time → the plant's actual wake-up.
    WakeJitter,
    /// Plant publishes `x_k` → the controller has received it.
    StateOneWay,
    /// Controller received `x_k` → `u_k` published: the sum of the five
    /// parts below, each with its clock read.
    Compute,
    /// The same span less the time the controller's thread was measured off
    /// the CPU in it: what the controller's code cost, without the time the
    /// host or the kernel took the core away. Measured (by `getrusage`,
    /// after the publication) only when `compute` reached `run.stall_us`;
    /// below that it is `compute`, an upper bound.
    ComputeCpu,
    /// Receipt → the step's start: the state's run id, sequence, sizes and
    /// finiteness checked and its command resolved.
    ReceiptChecks,
    /// Hedging the reference model and the tracking error (§2.1, §2.5).
    HedgeObserve,
    /// The Memory Read part of the step.
    MemRead,
    /// The forward pass and control law.
    Forward,
    /// Loaning, filling and stamping the control message.
    Publish,
    /// The Memory Write part of the step.
    MemWrite,
    /// The NN gradient update (and reference model).
    NnGrad,
    /// Controller received `x_k` → all updates done.
    StepTotal,
    /// The shadow controller's warm step in the wait before `x_k`
    /// (`run.warm_step`): off the receipt → publish path, in the slack.
    WarmStep,
    /// Plant publishes `x_k` → the plant has received `u_k`.
    RoundTrip,
    /// The round trip less the controller's turnaround (`u_k` published −
    /// `x_k` received): both one-way legs of the tick, the delay of its NTP
    /// exchange, exact across hosts too. The run-path floor measures the
    /// same span with nothing computed.
    TransportLegs,
    /// The plant's integration of one period, timed in the plant process:
    /// the built-in RK4, an FMU's set inputs + `doStep` + get state, or an
    /// external plant's own step as it reports it (`StateMsg::prev_step_ns`).
    PlantStep,
}

impl Row {
    /// Every row, in report order.
    pub const ALL: &'static [Row] = <Row as strum::VariantArray>::VARIANTS;

    /// The snake_case name of docs/files.md (the same as its serde name).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// One value per latency row, serialised as a map keyed by row name; reading
/// one back requires every row (a missing row is an error, never zeros).
pub type PerRow<T> = enum_map::EnumMap<Row, T>;

/// The docs/files.md summary of one histogram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    /// Values recorded.
    pub count: u64,
    /// Mean, ns.
    pub mean: f64,
    /// Median, ns.
    pub p50: u64,
    /// 90th percentile, ns.
    pub p90: u64,
    /// 99th percentile, ns.
    pub p99: u64,
    /// 99.9th percentile, ns.
    pub p999: u64,
    /// 99.99th percentile, ns.
    pub p9999: u64,
    /// Largest value, ns.
    pub max: u64,
}

impl LatencySummary {
    /// The summary of a row with no samples.
    pub const EMPTY: LatencySummary = LatencySummary {
        count: 0,
        mean: 0.0,
        p50: 0,
        p90: 0,
        p99: 0,
        p999: 0,
        p9999: 0,
        max: 0,
    };

    /// Summarises `h`.
    pub fn of(h: &Histogram<u64>) -> LatencySummary {
        LatencySummary {
            count: h.len(),
            mean: h.mean(),
            p50: h.value_at_quantile(0.5),
            p90: h.value_at_quantile(0.9),
            p99: h.value_at_quantile(0.99),
            p999: h.value_at_quantile(0.999),
            p9999: h.value_at_quantile(0.9999),
            max: h.max(),
        }
    }
}

/// One histogram per docs/timing.md row; recording never allocates.
#[derive(Debug, Clone)]
pub struct LatencySet {
    histograms: PerRow<Histogram<u64>>,
}

impl Default for LatencySet {
    fn default() -> LatencySet {
        LatencySet::new()
    }
}

impl LatencySet {
    /// Empty histograms, 1 ns to [`HIGHEST_NS`], 3 significant digits.
    pub fn new() -> LatencySet {
        LatencySet {
            histograms: PerRow::from_fn(|_| {
                Histogram::new_with_bounds(1, HIGHEST_NS, 3).expect("static bounds")
            }),
        }
    }

    /// Records `ns` into `row` (clamped into the histogram's range).
    #[inline]
    pub fn record(&mut self, row: Row, ns: u64) {
        self.histograms[row].saturating_record(ns.max(1));
    }

    /// The histogram of `row`.
    pub fn get(&self, row: Row) -> &Histogram<u64> {
        &self.histograms[row]
    }

    /// The summary of every row.
    pub fn summaries(&self) -> PerRow<LatencySummary> {
        PerRow::from_fn(|row| LatencySummary::of(self.get(row)))
    }

    /// Writes every non-empty histogram to `out` as one tagged interval of an
    /// HdrHistogram V2 interval log (readable by HdrHistogram's tools).
    pub fn write_interval_log(&self, out: &mut impl Write, run: Duration) -> anyhow::Result<()> {
        let mut serializer = V2Serializer::new();
        let mut log = IntervalLogWriterBuilder::new()
            .add_comment(
                "mannhil latency histograms, values in ns; one tagged interval per docs/timing.md row",
            )
            .with_max_value_divisor(1.0)
            .begin_log_with(out, &mut serializer)?;
        for &row in Row::ALL {
            let h = self.get(row);
            if h.is_empty() {
                continue;
            }
            log.write_histogram(h, Duration::ZERO, run, Tag::new(row.name()))
                .map_err(|e| anyhow::anyhow!("writing histogram {}: {e}", row.name()))?;
        }
        Ok(())
    }
}
