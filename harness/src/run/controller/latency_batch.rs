//! The controller's histograms, recorded in batches: each row's values wait
//! in a small buffer and go into its histogram [`BATCH`] at a time. A
//! histogram of 1 ns to 60 s at 3 digits is about 200 kB, so recording one
//! value per row per tick missed the cache once per row (about 1.3 µs a
//! tick for N=4 here); a row's batch lands on a few hot lines.

use crate::run::latency::{LatencySet, PerRow, Row};

/// Values a row holds before they go into its histogram.
pub const BATCH: usize = 32;

/// One row's waiting values.
#[derive(Debug, Clone, Copy)]
struct Pending {
    values: [u64; BATCH],
    len: usize,
}

impl Default for Pending {
    fn default() -> Pending {
        Pending {
            values: [0; BATCH],
            len: 0,
        }
    }
}

/// A [`LatencySet`] fed in batches; read it through [`BatchedLatency::flushed`].
#[derive(Debug, Clone, Default)]
pub struct BatchedLatency {
    set: LatencySet,
    pending: PerRow<Pending>,
}

impl BatchedLatency {
    /// Records `ns` into `row`, as [`LatencySet::record`] does, a batch at a time.
    #[inline]
    pub fn record(&mut self, row: Row, ns: u64) {
        let p = &mut self.pending[row];
        p.values[p.len] = ns;
        p.len += 1;
        if p.len == BATCH {
            self.flush_row(row);
        }
    }

    fn flush_row(&mut self, row: Row) {
        let p = &mut self.pending[row];
        for &ns in &p.values[..p.len] {
            self.set.record(row, ns);
        }
        p.len = 0;
    }

    /// Every value recorded so far, in the histograms.
    pub fn flushed(&mut self) -> &LatencySet {
        for &row in Row::ALL {
            self.flush_row(row);
        }
        &self.set
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_batched_set_holds_every_value_once_flushed() {
        let (mut batched, mut direct) = (BatchedLatency::default(), LatencySet::new());
        for i in 0..(3 * BATCH as u64 + 5) {
            let ns = 500 + (i * 7919) % 3000;
            batched.record(Row::Compute, ns);
            direct.record(Row::Compute, ns);
            batched.record(Row::RoundTrip, 2 * ns);
            direct.record(Row::RoundTrip, 2 * ns);
        }
        let batched = batched.flushed();
        for row in [Row::Compute, Row::RoundTrip, Row::MemRead] {
            assert_eq!(batched.get(row), direct.get(row), "{row:?}");
        }
    }
}
