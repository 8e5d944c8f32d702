//! Reading text inputs line by line, safely: plain or gzip (detected by its magic bytes, not the
//! file name), with a cap on the length of one line so that a file holding a single enormous
//! line is reported instead of being read into memory, and a byte counter for progress bars.
//! A UTF-8 byte order mark at the start of the input is dropped (editors on Windows write one),
//! and a file compressed twice is named as such rather than read as garbage.

use flate2::read::MultiGzDecoder;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Cursor, Read};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Longest line accepted by default: 64 MiB. A CARMEN line of 1,000 beams is about 10 KiB and a
/// raw JSON record of 10,000 beams about 100 KiB, so only a broken file comes near this.
pub const DEFAULT_MAX_LINE: usize = 64 << 20;

/// Longest run of blank lines accepted, in bytes: 1 MiB. Real traces and logs have a few blank
/// lines at most; a file (or a small gzip of gigabytes of newlines) with more is not read to its
/// end before saying so.
pub const MAX_BLANK_RUN: u64 = 1 << 20;

/// The UTF-8 encoding of U+FEFF, the byte order mark some editors put at the start of a file.
pub const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// The first two bytes of every gzip member.
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// What [`LineReader::read_line`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// A whole line, its newline stripped.
    Complete,
    /// The last line of the input, with no newline at its end (a writer may have crashed).
    Unterminated,
    /// A line longer than the cap; its bytes were skipped, not kept. Holds its length.
    TooLong(usize),
}

/// Splits a byte stream into lines of at most `max_line` bytes without ever holding more.
/// A UTF-8 byte order mark at the start of the first line is dropped. A run of blank lines of
/// more than [`MAX_BLANK_RUN`] bytes is an error naming its lines, so that reading is bounded
/// however many newlines an input holds.
pub struct LineReader<R> {
    inner: R,
    max_line: usize,
    first_line: bool,
    /// Lines read so far.
    line: u64,
    /// The current run of blank lines: its first line and its length in bytes.
    blank_run: Option<(u64, u64)>,
}

impl<R: BufRead> LineReader<R> {
    pub fn new(inner: R, max_line: usize) -> Self {
        Self {
            inner,
            max_line,
            first_line: true,
            line: 0,
            blank_run: None,
        }
    }

    /// Read the next line into `buf` (cleared first). `Ok(None)` at the end of the input.
    pub fn read_line(&mut self, buf: &mut Vec<u8>) -> io::Result<Option<Line>> {
        let line = self.read_raw_line(buf)?;
        if std::mem::take(&mut self.first_line) && buf.starts_with(UTF8_BOM) {
            buf.drain(..UTF8_BOM.len());
        }
        if line.is_some() {
            self.line += 1;
            self.check_blank_run(line, buf)?;
        }
        Ok(line)
    }

    /// Counts a blank line into the current run; past [`MAX_BLANK_RUN`] bytes, an error.
    fn check_blank_run(&mut self, line: Option<Line>, buf: &[u8]) -> io::Result<()> {
        let blank =
            !matches!(line, Some(Line::TooLong(_))) && buf.iter().all(u8::is_ascii_whitespace);
        if !blank {
            self.blank_run = None;
            return Ok(());
        }
        let (first, bytes) = self.blank_run.get_or_insert((self.line, 0));
        *bytes += buf.len() as u64 + 1;
        if *bytes > MAX_BLANK_RUN {
            let first = *first;
            return Err(io::Error::other(format!(
                "lines {first} to {}: more than {} MiB of blank lines in a row; reading \
                 stopped (is this a trace or log at all?)",
                self.line,
                MAX_BLANK_RUN >> 20
            )));
        }
        Ok(())
    }

    fn read_raw_line(&mut self, buf: &mut Vec<u8>) -> io::Result<Option<Line>> {
        buf.clear();
        let mut len = 0usize;
        let mut too_long = false;
        loop {
            let chunk = match self.inner.fill_buf() {
                Ok(chunk) => chunk,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                return Ok(match (len, too_long) {
                    (0, _) => None,
                    (_, true) => Some(Line::TooLong(len)),
                    (_, false) => Some(Line::Unterminated),
                });
            }
            let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
                Some(i) => (i, true),
                None => (chunk.len(), false),
            };
            if !too_long && len + take > self.max_line {
                too_long = true;
                buf.clear();
            }
            if !too_long {
                buf.extend_from_slice(&chunk[..take]);
            }
            len += take;
            self.inner.consume(if done { take + 1 } else { take });
            if done {
                if buf.last() == Some(&b'\r') {
                    buf.pop();
                }
                return Ok(Some(if too_long {
                    Line::TooLong(len)
                } else {
                    Line::Complete
                }));
            }
        }
    }
}

/// Counts the bytes read through it, for progress bars; share the counter with `Arc`.
pub struct CountingReader<R> {
    inner: R,
    count: Arc<AtomicU64>,
}

impl<R: Read> Read for CountingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

/// Open `path` for line reading, decompressing gzip when the file starts with the gzip magic.
/// When `progress` is given, it counts the bytes read from the file itself (compressed bytes
/// for gzip), to compare with the file's length.
///
/// Only regular files are read: a device such as `/dev/zero` or a pipe could stream forever.
/// A gzip file whose content is gzip again is refused (`ErrorKind::Unsupported`, "compressed
/// twice"): its decompressed bytes are not text.
pub fn open(path: &Path, progress: Option<Arc<AtomicU64>>) -> io::Result<Box<dyn BufRead + Send>> {
    let file = File::open(path)?;
    if !file.metadata()?.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::Unsupported,
            "not a regular file (directories, devices and pipes are not read)",
        ));
    }
    let counted = CountingReader {
        inner: file,
        count: progress.unwrap_or_default(),
    };
    let mut raw = BufReader::with_capacity(1 << 16, counted);
    let is_gzip = raw.fill_buf()?.starts_with(&GZIP_MAGIC);
    if !is_gzip {
        return Ok(Box::new(raw));
    }
    let mut decoder = MultiGzDecoder::new(raw);
    // Peek at the decompressed start (put back in front of the rest) for a second gzip layer.
    let head = read_prefix(&mut decoder, GZIP_MAGIC.len())?;
    if head == GZIP_MAGIC {
        return Err(io::Error::new(
            io::ErrorKind::Unsupported,
            "the file is compressed twice (its decompressed content starts with the gzip \
             magic bytes again); decompress it once with `gunzip` and read the result",
        ));
    }
    Ok(Box::new(BufReader::with_capacity(
        1 << 16,
        Cursor::new(head).chain(decoder),
    )))
}

/// Read up to `n` bytes (fewer only at the end of the input).
fn read_prefix(input: &mut impl Read, n: usize) -> io::Result<Vec<u8>> {
    let mut head = vec![0; n];
    let mut len = 0;
    while len < n {
        match input.read(&mut head[len..]) {
            Ok(0) => break,
            Ok(k) => len += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    head.truncate(len);
    Ok(head)
}

/// Describe an I/O error met while reading, naming gzip damage plainly.
pub fn describe_read_error(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::UnexpectedEof => {
            "the compressed stream is cut short (truncated .gz file)".to_string()
        }
        io::ErrorKind::InvalidInput | io::ErrorKind::InvalidData => {
            format!("the compressed stream is corrupt ({e})")
        }
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(input: &[u8], cap: usize) -> Vec<(Line, Vec<u8>)> {
        let mut reader = LineReader::new(BufReader::with_capacity(4, input), cap);
        let mut buf = Vec::new();
        let mut out = Vec::new();
        while let Some(line) = reader.read_line(&mut buf).unwrap() {
            out.push((line, buf.clone()));
        }
        out
    }

    #[test]
    fn a_long_run_of_blank_lines_is_an_error_naming_its_lines() {
        let run = usize::try_from(MAX_BLANK_RUN).unwrap();
        // Blank lines in moderation, before and between records, are read as lines.
        let fine = format!("{}a\n{}b\n", "\n".repeat(1000), " \r\n".repeat(run / 3 - 1));
        assert_eq!(lines(fine.as_bytes(), 64).len(), 1000 + 1 + run / 3 - 1 + 1);
        for input in [
            "\n".repeat(run + 1),
            format!("{{}}\n{}", "  \t\n".repeat(run / 4 + 1)),
        ] {
            let mut reader = LineReader::new(BufReader::new(input.as_bytes()), 64);
            let mut buf = Vec::new();
            let err = loop {
                match reader.read_line(&mut buf) {
                    Ok(Some(_)) => {}
                    Ok(None) => panic!("read to the end"),
                    Err(e) => break e,
                }
            };
            let first = if input.starts_with('{') { 2 } else { 1 };
            assert!(
                err.to_string().starts_with(&format!("lines {first} to ")),
                "{err}"
            );
            assert!(
                describe_read_error(&err).contains("1 MiB of blank lines"),
                "{err}"
            );
        }
    }

    #[test]
    fn splits_lines_across_small_buffers() {
        assert_eq!(
            lines(b"ab\r\ncdefgh\n\nlast", 100),
            vec![
                (Line::Complete, b"ab".to_vec()),
                (Line::Complete, b"cdefgh".to_vec()),
                (Line::Complete, b"".to_vec()),
                (Line::Unterminated, b"last".to_vec()),
            ]
        );
    }

    #[test]
    fn an_overlong_line_is_skipped_not_kept() {
        assert_eq!(
            lines(b"0123456789\nok\n0123456789", 5),
            vec![
                (Line::TooLong(10), vec![]),
                (Line::Complete, b"ok".to_vec()),
                (Line::TooLong(10), vec![]),
            ]
        );
    }

    #[test]
    fn empty_input_has_no_lines() {
        assert!(lines(b"", 5).is_empty());
    }

    #[test]
    fn a_byte_order_mark_is_dropped_from_the_first_line_only() {
        assert_eq!(
            lines(b"\xEF\xBB\xBF{\"t\":0}\n\xEF\xBB\xBFx", 100),
            vec![
                (Line::Complete, b"{\"t\":0}".to_vec()),
                (Line::Unterminated, b"\xEF\xBB\xBFx".to_vec()),
            ]
        );
        assert_eq!(
            lines(b"\xEF\xBB\xBF", 100),
            vec![(Line::Unterminated, vec![])]
        );
    }

    fn gzip(bytes: &[u8]) -> Vec<u8> {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        std::io::Write::write_all(&mut enc, bytes).unwrap();
        enc.finish().unwrap()
    }

    #[test]
    fn gzip_is_read_and_gzip_in_gzip_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let once = dir.path().join("once.log.gz");
        std::fs::write(&once, gzip(b"FLASER 0\nODOM 1\n")).unwrap();
        let mut text = String::new();
        open(&once, None)
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        assert_eq!(text, "FLASER 0\nODOM 1\n");

        let twice = dir.path().join("twice.log.gz");
        std::fs::write(&twice, gzip(&gzip(b"FLASER 0\n"))).unwrap();
        let err = open(&twice, None).err().expect("an error");
        assert!(err.to_string().contains("compressed twice"), "{err}");
        assert!(describe_read_error(&err).contains("compressed twice"));

        let empty = dir.path().join("empty.log.gz");
        std::fs::write(&empty, gzip(b"")).unwrap();
        let mut text = String::new();
        open(&empty, None)
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        assert!(text.is_empty());
    }
}
