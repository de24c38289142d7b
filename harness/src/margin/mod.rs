//! `mannhil margin`: how much worse timing the closed loop survives. Timing
//! faults are injected deterministically into the offline loop (which equals
//! lockstep byte for byte), and each fault's size is searched for the largest
//! value that keeps the loop stable and the largest that keeps its peak
//! deviation within a bound of the fault-free run (docs/margin.md).

mod envelope;
mod link;
mod plot;
mod search;
mod sweep;
mod table;

pub use envelope::Envelope;
pub use link::FaultLink;
pub use plot::plot_margins;
pub use search::{
    Criterion, MarginPoint, MarginRow, SearchError, Trial, fault_at, largest_passing, trial,
};
pub use sweep::{MarginSettings, margin_rows};
pub use table::{markdown_table, terminal_table};

use serde::{Deserialize, Serialize};

/// A timing fault between the controller and the plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "fault")]
pub enum Fault {
    /// The plant applies the control computed `periods` ticks earlier
    /// (zero before the first arrives).
    Delay {
        /// The delay, whole periods.
        periods: u32,
    },
    /// Each control arrives a uniformly drawn whole number of periods late,
    /// from 0 to `periods`; the plant applies the newest arrived, holding
    /// it until a newer one comes.
    Jitter {
        /// The largest extra delay, periods.
        periods: u32,
    },
    /// Each tick's control misses its deadline independently with `probability`.
    Misses {
        /// The probability of a miss per tick (0–1).
        probability: f64,
    },
    /// `length` consecutive misses at the end of every `every` ticks.
    Bursts {
        /// Misses per burst.
        length: u32,
        /// Ticks from one burst to the next.
        every: u32,
    },
}

/// The kinds of fault the margin table sweeps, in table order.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Serialize,
    Deserialize,
    clap::ValueEnum,
    strum::VariantArray,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum FaultKind {
    /// [`Fault::Delay`], swept over its periods.
    Delay,
    /// [`Fault::Jitter`], swept over its largest delay.
    Jitter,
    /// [`Fault::Misses`], swept over the probability.
    Misses,
    /// [`Fault::Bursts`], swept over the burst length at a fixed interval.
    Bursts,
}

impl FaultKind {
    /// Every kind, in table order.
    pub const ALL: &'static [FaultKind] = <FaultKind as strum::VariantArray>::VARIANTS;

    /// Whether a missed control is handled by an [`OnMiss`] strategy (the
    /// delays deliver every control, only late).
    pub fn misses(self) -> bool {
        matches!(self, FaultKind::Misses | FaultKind::Bursts)
    }

    /// The unit of the swept value.
    pub fn unit(self) -> &'static str {
        match self {
            FaultKind::Delay | FaultKind::Jitter => "periods",
            FaultKind::Misses => "probability",
            FaultKind::Bursts => "misses per burst",
        }
    }
}

/// What a missed control does: the overrun strategies of the weakly-hard
/// literature.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Serialize,
    Deserialize,
    strum::VariantArray,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum OnMiss {
    /// The plant holds the last control it applied; the controller completes
    /// its step (what a real-time run does today).
    Hold,
    /// A fallback fast enough never to miss sends the control without its
    /// adaptive term, `u − u_ad`; the controller completes its step.
    ZeroAdaptive,
    /// The plant holds, and the late job is killed after its control: the
    /// controller skips the tick's updates (docs/model.md §2.8).
    SkipUpdate,
}

impl OnMiss {
    /// Every strategy, in table order.
    pub const ALL: &'static [OnMiss] = <OnMiss as strum::VariantArray>::VARIANTS;
}
