//! `trajectory.csv` in the docs/files.md layout, streamed row by row so that a
//! crash or Ctrl-C loses at most the unflushed tail.

use std::fmt::Write as _;
use std::io::{self, BufWriter, Write};

/// The values of one tick, at the start of the tick (docs/files.md).
#[derive(Debug, Clone, Copy)]
pub struct TickRow<'a> {
    /// Time `t_k`, s.
    pub t: f64,
    /// Plant state `x_k`.
    pub x: &'a [f64],
    /// Reference-model state `x_ref,k`.
    pub x_ref: &'a [f64],
    /// Command `s_k`.
    pub s: f64,
    /// Control computed at this tick, `u_k`.
    pub u: &'a [f64],
    /// Adaptive part `u_ad,k`.
    pub u_ad: &'a [f64],
    /// True uncertainty `f_t(x_k)`.
    pub f: f64,
    /// The plant's extra signals, after `f_hat` (none for the built-in plant).
    pub extra: &'a [f64],
}

/// Writes `trajectory.csv`: header
/// `t,x_0,…,xref_0,…,s,u_0,…,u_ad_0,…,f,f_hat_0,…[,<extra names>]` and one
/// row per tick, each value in its shortest round-trip form (`f_hat = −u_ad`,
/// the NN's estimate of `f`). The header goes out with the first row (or
/// flush), so an external plant's extra signals can still be named.
pub struct TrajectoryWriter<W: Write> {
    out: BufWriter<W>,
    line: String,
    header: Option<String>,
}

impl<W: Write> TrajectoryWriter<W> {
    /// Starts a trajectory for `n` states and `m` inputs and writes the header.
    pub fn new(out: W, n: usize, m: usize) -> io::Result<TrajectoryWriter<W>> {
        let mut header = vec!["t".to_string()];
        header.extend((0..n).map(|i| format!("x_{i}")));
        header.extend((0..n).map(|i| format!("xref_{i}")));
        header.push("s".into());
        header.extend((0..m).map(|i| format!("u_{i}")));
        header.extend((0..m).map(|i| format!("u_ad_{i}")));
        header.push("f".into());
        header.extend((0..m).map(|i| format!("f_hat_{i}")));
        Ok(TrajectoryWriter {
            out: BufWriter::with_capacity(1 << 16, out),
            line: String::with_capacity(512),
            header: Some(header.join(",")),
        })
    }

    /// Names extra columns after `f_hat`; only before the first row.
    pub fn add_columns(&mut self, names: &[String]) {
        if let Some(header) = self.header.as_mut() {
            names.iter().for_each(|n| {
                header.push(',');
                header.push_str(n);
            });
        }
    }

    fn write_header(&mut self) -> io::Result<()> {
        match self.header.take() {
            Some(header) => writeln!(self.out, "{header}"),
            None => Ok(()),
        }
    }

    /// Appends one tick.
    pub fn write(&mut self, row: &TickRow<'_>) -> io::Result<()> {
        self.write_header()?;
        let line = &mut self.line;
        line.clear();
        let mut push = |v: f64| {
            if !line.is_empty() {
                line.push(',');
            }
            write!(line, "{v:?}").expect("writing to a String cannot fail");
        };
        push(row.t);
        row.x.iter().for_each(|&v| push(v));
        row.x_ref.iter().for_each(|&v| push(v));
        push(row.s);
        row.u.iter().for_each(|&v| push(v));
        row.u_ad.iter().for_each(|&v| push(v));
        push(row.f);
        row.u_ad.iter().for_each(|&v| push(-v));
        row.extra.iter().for_each(|&v| push(v));
        line.push('\n');
        self.out.write_all(line.as_bytes())
    }

    /// Flushes what is buffered (call on Ctrl-C and at the end).
    pub fn flush(&mut self) -> io::Result<()> {
        self.write_header()?;
        self.out.flush()
    }

    /// The writer's destination, everything flushed into it.
    pub fn into_inner(mut self) -> io::Result<W> {
        self.flush()?;
        self.out
            .into_inner()
            .map_err(io::IntoInnerError::into_error)
    }
}
