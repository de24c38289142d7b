//! A preallocated in-memory trajectory for the real-time loop: rows are
//! appended without allocating and written as `trajectory.csv` at the end.

use std::io::Write;

use crate::record::{TickRow, TrajectoryWriter};

/// Rows of `1 + 2n + 1 + 2m + 1` values (t, x, x_ref, s, u, u_ad, f).
pub struct TrajectoryBuffer {
    n: usize,
    m: usize,
    values: Vec<f64>,
}

impl TrajectoryBuffer {
    /// Room for `rows` ticks of `n` states and `m` inputs.
    pub fn with_capacity(n: usize, m: usize, rows: usize) -> TrajectoryBuffer {
        TrajectoryBuffer {
            n,
            m,
            values: Vec::with_capacity(rows * Self::width(n, m)),
        }
    }

    fn width(n: usize, m: usize) -> usize {
        3 + 2 * n + 2 * m
    }

    /// Appends a row; allocates only if more rows come than reserved.
    pub fn push(&mut self, row: &TickRow<'_>) {
        self.values.push(row.t);
        self.values.extend_from_slice(row.x);
        self.values.extend_from_slice(row.x_ref);
        self.values.push(row.s);
        self.values.extend_from_slice(row.u);
        self.values.extend_from_slice(row.u_ad);
        self.values.push(row.f);
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.values.len() / Self::width(self.n, self.m)
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Writes every row in the docs/files.md layout.
    pub fn write_csv(&self, out: impl Write) -> std::io::Result<()> {
        let (n, m) = (self.n, self.m);
        let mut writer = TrajectoryWriter::new(out, n, m)?;
        for row in self.values.chunks_exact(Self::width(n, m)) {
            let (t, rest) = row.split_first().expect("width >= 3");
            let (x, rest) = rest.split_at(n);
            let (x_ref, rest) = rest.split_at(n);
            let (s, rest) = rest.split_first().expect("s");
            let (u, rest) = rest.split_at(m);
            let (u_ad, rest) = rest.split_at(m);
            writer.write(&TickRow {
                t: *t,
                x,
                x_ref,
                s: *s,
                u,
                u_ad,
                f: rest[0],
            })?;
        }
        writer.flush()
    }
}
