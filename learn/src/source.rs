//! Opening any input that holds raw records: a raw JSON Lines trace or a CARMEN log, plain or
//! gzip, or a ROS bag, told apart by content: a folder with a rosbag2 `metadata.yaml`, or a
//! file starting with the magic bytes of SQLite, MCAP or a ROS 1 bag, is a bag; otherwise a JSON
//! trace's first non-blank byte is `{` (after a byte order mark if there is one), and anything
//! else is read as a CARMEN log.

use crate::carmen::{CarmenOptions, CarmenReader, CarmenStats};
use crate::input;
use crate::rosbag::raw::{BagOptions, BagTrace};
use crate::rosbag::{self, Bag, BagError};
use crate::trace::{RawTraceReader, TraceError};
use std::io::{self, BufRead};
use std::path::Path;
use std::sync::atomic::AtomicU64;
use std::sync::Arc;
use trp_runtime::trace::RawRecord;

/// The format of an input of raw records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A raw trace, JSON Lines.
    Raw,
    /// A CARMEN log.
    Carmen,
    /// A ROS bag (rosbag2 folder, `.db3`, `.mcap`, ROS 1 `.bag`).
    Bag,
    /// Decide from the content.
    Auto,
}

type Input = Box<dyn BufRead + Send>;

/// Raw records with the line each came from, or errors; see [`TraceError::is_bad_record`].
pub enum RawRecords {
    Raw(RawTraceReader<Input>),
    Carmen(Box<CarmenReader<Input>>),
    Bag(Box<BagRecords>),
}

/// The raw records of a bag (read whole when opened: pairing scans with odometry needs the
/// odometry after each scan) and how they were made.
pub struct BagRecords {
    /// How the records were made; its `records` are moved out into the iterator.
    pub trace: BagTrace,
    records: std::vec::IntoIter<RawRecord>,
    next: u64,
}

/// A bag error as a trace error (reading stops): the file, then topic and message index.
pub fn bag_error(e: BagError) -> TraceError {
    let file = e.file.clone();
    let full = e.to_string();
    let message = full
        .strip_prefix(&format!("{file}: "))
        .unwrap_or(&full)
        .to_string();
    TraceError::Io { file, message }
}

impl RawRecords {
    /// The quirks met so far, for a CARMEN log.
    pub fn carmen_stats(&self) -> Option<CarmenStats> {
        match self {
            Self::Raw(_) | Self::Bag(_) => None,
            Self::Carmen(reader) => Some(reader.stats()),
        }
    }

    /// How the records of a bag were made.
    pub fn bag(&self) -> Option<&BagTrace> {
        match self {
            Self::Bag(b) => Some(&b.trace),
            _ => None,
        }
    }
}

impl Iterator for RawRecords {
    type Item = Result<(u64, RawRecord), TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::Raw(reader) => reader.next(),
            Self::Carmen(reader) => reader.next(),
            Self::Bag(b) => {
                let r = b.records.next()?;
                b.next += 1;
                Some(Ok((b.next, r)))
            }
        }
    }
}

/// Look at the start of `input` (without consuming it) to tell a raw trace from a CARMEN log.
/// An empty input counts as a raw trace (it holds no records either way).
pub fn detect(input: &mut dyn BufRead) -> io::Result<Format> {
    let head = input.fill_buf()?;
    let head = head.strip_prefix(input::UTF8_BOM).unwrap_or(head);
    let first = head.iter().find(|b| !b.is_ascii_whitespace());
    Ok(match first {
        Some(b'{') | None => Format::Raw,
        Some(_) => Format::Carmen,
    })
}

/// Open `path` as raw records. `progress`, when given, counts the bytes read from the file.
pub fn open(
    path: &Path,
    format: Format,
    carmen: CarmenOptions,
    progress: Option<Arc<AtomicU64>>,
) -> Result<RawRecords, TraceError> {
    open_with(path, format, carmen, &BagOptions::default(), progress)
}

/// [`open`], with the options of reading a bag.
pub fn open_with(
    path: &Path,
    format: Format,
    carmen: CarmenOptions,
    bag: &BagOptions,
    progress: Option<Arc<AtomicU64>>,
) -> Result<RawRecords, TraceError> {
    if format == Format::Bag || (format == Format::Auto && rosbag::is_bag(path)) {
        let opened = Bag::open(path).map_err(bag_error)?;
        let mut trace = rosbag::raw::read(&opened, bag).map_err(bag_error)?;
        if let Some(p) = progress {
            p.store(opened.size(), std::sync::atomic::Ordering::Relaxed);
        }
        let records = std::mem::take(&mut trace.records).into_iter();
        return Ok(RawRecords::Bag(Box::new(BagRecords {
            trace,
            records,
            next: 0,
        })));
    }
    let name = path.display().to_string();
    let mut reader = input::open(path, progress).map_err(|e| TraceError::io(&name, &e))?;
    let format = match format {
        Format::Auto => detect(&mut reader).map_err(|e| TraceError::io(&name, &e))?,
        other => other,
    };
    Ok(match format {
        Format::Carmen => RawRecords::Carmen(Box::new(CarmenReader::new(reader, name, carmen))),
        Format::Raw | Format::Auto | Format::Bag => {
            RawRecords::Raw(RawTraceReader::new(reader, name))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_by_content() {
        let mut json: &[u8] = b"\n  {\"t\":0}";
        assert_eq!(detect(&mut json).unwrap(), Format::Raw);
        let mut log: &[u8] = b"# CARMEN\nFLASER 0";
        assert_eq!(detect(&mut log).unwrap(), Format::Carmen);
        let mut empty: &[u8] = b"";
        assert_eq!(detect(&mut empty).unwrap(), Format::Raw);
        let mut bom_json: &[u8] = b"\xEF\xBB\xBF{\"t\":0}";
        assert_eq!(detect(&mut bom_json).unwrap(), Format::Raw);
        let mut bom_log: &[u8] = b"\xEF\xBB\xBFFLASER 0";
        assert_eq!(detect(&mut bom_log).unwrap(), Format::Carmen);
    }
}
