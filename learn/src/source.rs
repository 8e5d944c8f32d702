//! Opening any input that holds raw records: a raw JSON Lines trace or a CARMEN log, plain or
//! gzip, told apart by content (a JSON trace's first non-blank byte is `{`, after a byte order
//! mark if there is one).

use crate::carmen::{CarmenOptions, CarmenReader, CarmenStats};
use crate::input;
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
    /// Decide from the content.
    Auto,
}

type Input = Box<dyn BufRead + Send>;

/// Raw records with the line each came from, or errors; see [`TraceError::is_bad_record`].
pub enum RawRecords {
    Raw(RawTraceReader<Input>),
    Carmen(Box<CarmenReader<Input>>),
}

impl RawRecords {
    /// The quirks met so far, for a CARMEN log.
    pub fn carmen_stats(&self) -> Option<CarmenStats> {
        match self {
            Self::Raw(_) => None,
            Self::Carmen(reader) => Some(reader.stats()),
        }
    }
}

impl Iterator for RawRecords {
    type Item = Result<(u64, RawRecord), TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::Raw(reader) => reader.next(),
            Self::Carmen(reader) => reader.next(),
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
    let name = path.display().to_string();
    let mut reader = input::open(path, progress).map_err(|e| TraceError::io(&name, &e))?;
    let format = match format {
        Format::Auto => detect(&mut reader).map_err(|e| TraceError::io(&name, &e))?,
        other => other,
    };
    Ok(match format {
        Format::Carmen => RawRecords::Carmen(Box::new(CarmenReader::new(reader, name, carmen))),
        Format::Raw | Format::Auto => RawRecords::Raw(RawTraceReader::new(reader, name)),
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
