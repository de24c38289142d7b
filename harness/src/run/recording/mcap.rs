//! `recording.mcap` (docs/files.md): the run's ticks as ROS 2 messages (CDR
//! under `ros2msg` schemas, [`super::messages`]) on three topics,
//! `/trajectory`, `/ticks` and `/misses`, in zstd-compressed chunks that
//! Foxglove and PlotJuggler open. Each chunk is closed and flushed to the
//! file when [`McapOut::flush`] is called, so a crash loses at most the chunk
//! being filled; a file cut short that way lacks only its summary, which
//! readers rebuild from the chunks. The writer keeps one small index entry
//! per chunk for the summary, so a long run is split into segments
//! ([`segment_name`]), each a complete MCAP file.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::Context;
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;

use super::messages::{CdrBuffer, MissMsg, TickMsg, TrajectoryMsg, topics};
use super::record::TickRecord;
use super::rows::TickTiming;
use crate::run::controller::monitor::MissEvent;

/// The first segment's file name in the run directory.
pub const MCAP_FILE: &str = "recording.mcap";

/// zstd's level for the chunks, compressed once the loops have ended
/// ([`compress_segment`]); while they run, chunks are written as they are:
/// compressing half a second of 10 kHz records took the parent milliseconds
/// at once, which preempted a busy-polling loop for tens of ticks.
const ZSTD_LEVEL: u32 = 3;

/// The MCAP profile of mannhil's recordings.
const PROFILE: &str = "mannhil";

/// Rewrites the MCAP file `path` with zstd-compressed chunks, message for
/// message (through a temporary file beside it, renamed over it): what the
/// parent does once the loops have ended. A run killed before that leaves
/// the uncompressed file, which is as complete and as readable.
pub fn compress_segment(path: &Path) -> anyhow::Result<()> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let tmp = path.with_extension("mcap.zst-tmp");
    let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    let mut writer = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(ZSTD_LEVEL)
        .compression_threads(0)
        .profile(PROFILE)
        .create(BufWriter::with_capacity(1 << 16, file))?;
    for message in mcap::MessageStream::new(&bytes)? {
        writer.write(&message?)?;
    }
    writer.finish()?;
    drop(writer);
    std::fs::rename(&tmp, path).with_context(|| format!("renaming {}", tmp.display()))?;
    Ok(())
}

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

/// The MCAP writer of one run.
pub struct McapOut {
    writer: Writer<BufWriter<File>>,
    channels: [u16; 3],
    sequence: u32,
    cdr: CdrBuffer,
}

impl McapOut {
    /// Creates `path` with its three schemas and channels.
    pub fn create(path: &Path) -> anyhow::Result<McapOut> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut writer = WriteOptions::new()
            .compression(None)
            .profile(PROFILE)
            .create(BufWriter::with_capacity(1 << 16, file))?;
        let mut channels = [0; 3];
        for (slot, topic) in channels.iter_mut().zip(topics()) {
            let schema =
                writer.add_schema(topic.schema_name, "ros2msg", topic.schema.as_bytes())?;
            *slot = writer.add_channel(schema, topic.name, "cdr", &BTreeMap::new())?;
        }
        Ok(McapOut {
            writer,
            channels,
            sequence: 0,
            cdr: CdrBuffer::new(),
        })
    }

    /// A `/trajectory` message of step record `rec`.
    pub fn trajectory(&mut self, log_time: u64, rec: &TickRecord) -> anyhow::Result<()> {
        self.write(0, log_time, &TrajectoryMsg::of(rec))
    }

    /// A `/ticks` message: one timing row, round trip included.
    pub fn tick(&mut self, log_time: u64, t: &TickTiming) -> anyhow::Result<()> {
        self.write(1, log_time, &TickMsg(t))
    }

    /// A `/misses` message.
    pub fn miss(&mut self, log_time: u64, e: &MissEvent) -> anyhow::Result<()> {
        self.write(2, log_time, &MissMsg::of(e))
    }

    fn write(&mut self, channel: usize, log_time: u64, msg: &impl Serialize) -> anyhow::Result<()> {
        let header = MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let data = self.cdr.encode(msg)?;
        self.writer.write_to_known_channel(&header, data)?;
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
