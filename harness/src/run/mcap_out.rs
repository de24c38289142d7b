//! `recording.mcap` (docs/files.md): the run's ticks as JSON messages on
//! three topics, `/trajectory`, `/ticks` and `/misses`, in zstd-compressed
//! chunks that Foxglove and PlotJuggler open. Each chunk is closed and
//! flushed to the file when [`McapOut::flush`] is called, so a crash loses at
//! most the chunk being filled; a file cut short that way lacks only its
//! summary, which readers rebuild from the chunks. The writer keeps one
//! small index entry per chunk for the summary, so a long run is split into
//! segments ([`segment_name`]), each a complete MCAP file.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::Context;
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};

use super::monitor::MissEvent;
use super::tick_log::TickTiming;
use super::tick_record::TickRecord;

/// The first segment's file name in the run directory.
pub const MCAP_FILE: &str = "recording.mcap";

/// The file name of segment `index`: `recording.mcap`, then
/// `recording.1.mcap`, `recording.2.mcap`, …
pub fn segment_name(index: u32) -> String {
    match index {
        0 => MCAP_FILE.to_string(),
        i => format!("recording.{i}.mcap"),
    }
}

/// Whether `name` is a segment's file name.
pub fn is_segment_name(name: &str) -> bool {
    name == MCAP_FILE
        || name
            .strip_prefix("recording.")
            .and_then(|r| r.strip_suffix(".mcap"))
            .is_some_and(|i| !i.is_empty() && i.bytes().all(|b| b.is_ascii_digit()))
}

const TRAJECTORY_SCHEMA: &str = r#"{"type":"object","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"x":{"type":"array","items":{"type":"number"}},"x_ref":{"type":"array","items":{"type":"number"}},"s":{"type":"number"},"u":{"type":"array","items":{"type":"number"}},"u_ad":{"type":"array","items":{"type":"number"}},"f":{"type":"number"}}}"#;
const TICK_FIELDS: [&str; 11] = [
    "tick",
    "round_trip_ns",
    "compute_ns",
    "step_total_ns",
    "mem_read_ns",
    "forward_ns",
    "mem_write_ns",
    "nn_grad_ns",
    "wait_gap_ns",
    "probe_ns",
    "signals_ns",
];
const MISS_SCHEMA: &str = r#"{"type":"object","properties":{"tick":{"type":"integer"},"cause":{"type":"string"},"host_stall":{"type":"boolean"},"late_ns":{"type":"integer"},"wake_late_ns":{"type":"integer"},"state_ns":{"type":"integer"},"compute_ns":{"type":"integer"},"max_gap_ns":{"type":"integer"}}}"#;

/// The MCAP writer of one run.
pub struct McapOut {
    writer: Writer<BufWriter<File>>,
    channels: [u16; 3],
    sequence: u32,
    json: String,
}

impl McapOut {
    /// Creates `path` with its three schemas and channels.
    pub fn create(path: &Path) -> anyhow::Result<McapOut> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .profile("mannhil")
            .create(BufWriter::with_capacity(1 << 16, file))?;
        let ticks_schema = format!(
            r#"{{"type":"object","properties":{{{}}}}}"#,
            TICK_FIELDS
                .map(|f| format!(r#""{f}":{{"type":"integer"}}"#))
                .join(",")
        );
        let mut channels = [0; 3];
        for (slot, (topic, schema)) in channels.iter_mut().zip([
            ("/trajectory", TRAJECTORY_SCHEMA),
            ("/ticks", ticks_schema.as_str()),
            ("/misses", MISS_SCHEMA),
        ]) {
            let name = format!("mannhil{}", topic.replace('/', "."));
            let schema = writer.add_schema(&name, "jsonschema", schema.as_bytes())?;
            *slot = writer.add_channel(schema, topic, "json", &BTreeMap::new())?;
        }
        Ok(McapOut {
            writer,
            channels,
            sequence: 0,
            json: String::with_capacity(1024),
        })
    }

    /// A `/trajectory` message of step record `rec`.
    pub fn trajectory(&mut self, log_time: u64, rec: &TickRecord) -> anyhow::Result<()> {
        let (n, m) = (rec.n as usize, rec.m as usize);
        let j = &mut self.json;
        j.clear();
        let _ = write!(j, r#"{{"tick":{},"t":"#, rec.tick);
        number(j, rec.t);
        for (key, values) in [("x", &rec.x[..n]), ("x_ref", &rec.x_ref[..n])] {
            let _ = write!(j, r#","{key}":"#);
            array(j, values);
        }
        j.push_str(r#","s":"#);
        number(j, rec.s);
        for (key, values) in [("u", &rec.u[..m]), ("u_ad", &rec.u_ad[..m])] {
            let _ = write!(j, r#","{key}":"#);
            array(j, values);
        }
        j.push_str(r#","f":"#);
        number(j, rec.f);
        j.push('}');
        self.write(0, log_time)
    }

    /// A `/ticks` message: one timing row, round trip included.
    pub fn tick(&mut self, log_time: u64, t: &TickTiming) -> anyhow::Result<()> {
        let values = [
            t.tick,
            t.round_trip.into(),
            t.compute.into(),
            t.step_total.into(),
            t.mem_read.into(),
            t.forward.into(),
            t.mem_write.into(),
            t.nn_grad.into(),
            t.wait_gap.into(),
            t.probe.into(),
            t.signals.into(),
        ];
        let j = &mut self.json;
        j.clear();
        for (i, (key, value)) in TICK_FIELDS.iter().zip(values).enumerate() {
            let _ = write!(j, r#"{}"{key}":{value}"#, if i == 0 { "{" } else { "," });
        }
        j.push('}');
        self.write(1, log_time)
    }

    /// A `/misses` message.
    pub fn miss(&mut self, log_time: u64, e: &MissEvent) -> anyhow::Result<()> {
        let j = &mut self.json;
        j.clear();
        let _ = write!(
            j,
            r#"{{"tick":{},"cause":"{}","host_stall":{},"late_ns":{},"wake_late_ns":{},"state_ns":{},"compute_ns":{},"max_gap_ns":{}}}"#,
            e.tick,
            e.cause.name(),
            e.host_stall,
            e.late_ns,
            e.wake_late_ns,
            e.state_ns,
            e.compute_ns,
            e.max_gap_ns
        );
        self.write(2, log_time)
    }

    fn write(&mut self, channel: usize, log_time: u64) -> anyhow::Result<()> {
        let header = MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, self.json.as_bytes())?;
        Ok(())
    }

    /// Closes the current chunk and hands it to the file.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        self.writer.flush()?;
        Ok(())
    }

    /// Writes the summary and the footer.
    pub fn finish(mut self) -> anyhow::Result<()> {
        self.writer.finish()?;
        Ok(())
    }
}

/// A JSON number; `null` for what JSON cannot hold (NaN, ±∞).
fn number(j: &mut String, v: f64) {
    if v.is_finite() {
        let _ = write!(j, "{v:?}");
    } else {
        j.push_str("null");
    }
}

fn array(j: &mut String, values: &[f64]) {
    j.push('[');
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            j.push(',');
        }
        number(j, *v);
    }
    j.push(']');
}
