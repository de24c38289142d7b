//! Reading one tagged histogram back from a run's `latency.hlog`.

use std::path::Path;

use base64::Engine as _;
use hdrhistogram::Histogram;
use hdrhistogram::serialization::Deserializer;
use hdrhistogram::serialization::interval_log::{IntervalLogIterator, LogEntry};

/// Why a histogram could not be read.
#[derive(Debug, thiserror::Error)]
pub enum HlogError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The log or a histogram in it is malformed.
    #[error("{path} is malformed: {message}")]
    Malformed {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// The histogram tagged `tag` in the interval log at `path`, if there is one.
pub fn read_tagged(path: &Path, tag: &str) -> Result<Option<Histogram<u64>>, HlogError> {
    let malformed = |message: String| HlogError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|source| HlogError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    for entry in IntervalLogIterator::new(&bytes) {
        let LogEntry::Interval(interval) = entry.map_err(|e| malformed(format!("{e:?}")))? else {
            continue;
        };
        if interval.tag().map(|t| t.as_str()) != Some(tag) {
            continue;
        }
        let raw = base64::engine::general_purpose::STANDARD
            .decode(interval.encoded_histogram())
            .map_err(|e| malformed(e.to_string()))?;
        let histogram = Deserializer::new()
            .deserialize(&mut raw.as_slice())
            .map_err(|e| malformed(format!("{e:?}")))?;
        return Ok(Some(histogram));
    }
    Ok(None)
}
