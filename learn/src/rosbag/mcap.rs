//! MCAP files (as `ros2 bag record -s mcap` and `rosbags-convert` write them): the records of
//! the data section walked in file order, each chunk decompressed (zstd, lz4 or none) whole
//! into one buffer reused for every chunk, its CRC checked when the writer recorded one, and
//! each message's bytes lent from that buffer. The `mcap` crate parses the schema, channel and
//! chunk records; a message record is only a 22-byte header before the payload, read here.
//! A channel's topic type is its schema's name; its serialisation its message encoding.
//!
//! Why not the crate's message stream: it decompresses chunks in pieces through a streaming
//! decoder and copies every message into an allocation of its own, which was most of the cost
//! of reading a bag (BENCHMARKS.md, ROS bags).

use super::{BagError, Sink};
use mcap::records::{op, Record};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

/// Largest MCAP file read (it is read into memory whole).
pub const MAX_FILE: u64 = 4 << 30;

/// The largest decompressed size a chunk may claim: far above what recorders write (a few MB),
/// a bound on what one hostile chunk header can make the reader allocate.
pub const MAX_CHUNK: u64 = 256 << 20;

const MAGIC: &[u8] = b"\x89MCAP0\r\n";
/// channel id u16, sequence u32, log time u64, publish time u64.
const MESSAGE_HEADER: usize = 22;

/// A channel as its record defines it, and the topic it was interned as at its first message.
struct Channel {
    topic: String,
    schema: String,
    encoding: String,
    interned: Option<usize>,
}

/// What the walk has seen so far: schemas (id to name and encoding), channels, and the
/// decompression state reused from chunk to chunk.
#[derive(Default)]
struct Reader {
    schemas: HashMap<u16, (String, String)>,
    /// By id, for a binary search per message (a hash of every message's id cost more).
    channels: Vec<(u16, Channel)>,
    chunk: Vec<u8>,
    zstd: Option<zstd::bulk::Decompressor<'static>>,
}

pub fn read(path: &Path, sink: &mut Sink<'_>) -> Result<(), BagError> {
    let len = std::fs::metadata(path)
        .map_err(|e| sink.error(e.to_string()))?
        .len();
    if len > MAX_FILE {
        return Err(sink.error(format!(
            "{len} bytes is more than the {MAX_FILE} bytes an MCAP file may have here"
        )));
    }
    let buf = std::fs::read(path).map_err(|e| sink.error(e.to_string()))?;
    if !buf.starts_with(MAGIC) {
        return Err(sink.error("mcap: the file does not start with the MCAP magic"));
    }
    Reader::default().file(&buf, sink)
}

/// One record: its opcode, its body when the buffer holds all of it, and the length claimed.
struct Raw<'a> {
    op: u8,
    claimed: u64,
    body: Option<&'a [u8]>,
    /// What of the body the buffer does hold (all of it when `body` is `Some`).
    present: &'a [u8],
}

/// The record at `pos` of `buf`, `None` at the end or inside a record's 9-byte opening.
fn record_at(buf: &[u8], pos: usize) -> Option<Raw<'_>> {
    let head = buf.get(pos..pos.checked_add(9)?)?;
    let op = head[0];
    let mut len = [0u8; 8];
    len.copy_from_slice(&head[1..9]);
    let claimed = u64::from_le_bytes(len);
    let start = pos + 9;
    let body = usize::try_from(claimed)
        .ok()
        .and_then(|l| start.checked_add(l))
        .and_then(|end| buf.get(start..end));
    Some(Raw {
        op,
        claimed,
        body,
        present: buf.get(start..).unwrap_or_default(),
    })
}

fn record_name(op: u8) -> &'static str {
    match op {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::ATTACHMENT_INDEX => "attachment index",
        op::STATISTICS => "statistics",
        op::METADATA => "metadata",
        op::METADATA_INDEX => "metadata index",
        op::SUMMARY_OFFSET => "summary offset",
        op::DATA_END => "data end",
        _ => "unknown",
    }
}

impl Reader {
    /// Walk the whole file: the data section's records (chunks opened), then the summary's
    /// by length alone up to the footer and the closing magic.
    fn file(&mut self, buf: &[u8], sink: &mut Sink<'_>) -> Result<(), BagError> {
        let mut pos = MAGIC.len();
        let mut past_data_end = false;
        loop {
            let Some(rec) = record_at(buf, pos) else {
                return Err(sink.error(format!(
                    "mcap: the file ends at byte {} without a footer and closing magic \
                     (truncated?)",
                    buf.len()
                )));
            };
            let Some(body) = rec.body else {
                if rec.op == op::CHUNK && !past_data_end {
                    // Deliver what the truncated chunk still holds, so that the error names
                    // the last message read.
                    self.salvage(rec.present, pos, sink)?;
                }
                return Err(sink.error(format!(
                    "mcap: the file ends inside the {} record at byte {pos} ({} bytes claimed, \
                     {} present; truncated?)",
                    record_name(rec.op),
                    rec.claimed,
                    rec.present.len()
                )));
            };
            let next = pos + 9 + body.len();
            match rec.op {
                op::FOOTER => {
                    return if buf.get(next..) == Some(MAGIC) {
                        Ok(())
                    } else {
                        Err(sink.error(format!(
                            "mcap: the footer at byte {pos} is not followed by the closing magic \
                             alone"
                        )))
                    };
                }
                op::DATA_END => past_data_end = true,
                // The summary repeats schemas and channels; it is not read again.
                _ if past_data_end => {}
                op::CHUNK => self.chunk_record(body, pos, sink)?,
                other => self.record(other, body, sink, pos, None)?,
            }
            pos = next;
        }
    }

    /// A chunk: decompressed into the reused buffer, checked, and its records walked.
    fn chunk_record(
        &mut self,
        body: &[u8],
        pos: usize,
        sink: &mut Sink<'_>,
    ) -> Result<(), BagError> {
        let (header, data) = match mcap::parse_record(op::CHUNK, body) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) => unreachable!("parse_record gives the record of its opcode"),
            Err(e) => return Err(sink.error(format!("mcap: the chunk at byte {pos}: {e}"))),
        };
        if header.uncompressed_size > MAX_CHUNK {
            return Err(sink.error(format!(
                "mcap: the chunk at byte {pos} claims {} bytes decompressed, more than the \
                 {MAX_CHUNK} accepted",
                header.uncompressed_size
            )));
        }
        // Checked against MAX_CHUNK just above, so it fits.
        let size = header.uncompressed_size as usize;
        let mut out = std::mem::take(&mut self.chunk);
        let result = self.decompress(&header.compression, &data, size, &mut out);
        let result = result
            .map_err(|m| sink.error(format!("mcap: the chunk at byte {pos}: {m}")))
            .and_then(|()| {
                if header.uncompressed_crc != 0 {
                    let crc = crc32fast::hash(&out);
                    if crc != header.uncompressed_crc {
                        return Err(sink.error(format!(
                            "mcap: the chunk at byte {pos}: its CRC is {crc:#010x}, its header \
                             says {:#010x}",
                            header.uncompressed_crc
                        )));
                    }
                }
                self.records(&out, pos, sink)
            });
        self.chunk = out;
        result
    }

    /// Decompress `data` into `out`, which must come to exactly `size` bytes.
    fn decompress(
        &mut self,
        compression: &str,
        data: &[u8],
        size: usize,
        out: &mut Vec<u8>,
    ) -> Result<(), String> {
        out.clear();
        match compression {
            "" => out.extend_from_slice(data),
            "zstd" => {
                let zstd = match &mut self.zstd {
                    Some(z) => z,
                    None => self
                        .zstd
                        .insert(zstd::bulk::Decompressor::new().map_err(|e| format!("zstd: {e}"))?),
                };
                // Into the spare capacity: the buffer is never grown past `size`, so a frame
                // that holds more than the header claims is an error, not an allocation.
                out.reserve_exact(size);
                zstd.decompress_to_buffer(data, out)
                    .map_err(|e| format!("zstd: {e}"))?;
            }
            "lz4" => {
                // One byte more than claimed, to notice a chunk that is longer.
                out.reserve_exact(size + 1);
                lz4_flex::frame::FrameDecoder::new(data)
                    .take(size as u64 + 1)
                    .read_to_end(out)
                    .map_err(|e| format!("lz4: {e}"))?;
            }
            other => {
                return Err(format!(
                    "compression '{other}' is not supported (zstd, lz4 or none)"
                ))
            }
        }
        if out.len() != size {
            return Err(format!(
                "it decompresses to {}{} bytes, its header says {size}",
                if out.len() > size { "more than " } else { "" },
                out.len().min(size)
            ));
        }
        Ok(())
    }

    /// The records inside a decompressed chunk (the chunk's record at byte `chunk`).
    fn records(&mut self, data: &[u8], chunk: usize, sink: &mut Sink<'_>) -> Result<(), BagError> {
        let mut pos = 0;
        while pos < data.len() {
            let body = match record_at(data, pos) {
                Some(Raw { body: Some(b), .. }) => b,
                _ => {
                    return Err(sink.error(format!(
                        "mcap: the chunk at byte {chunk} ends inside a record at offset {pos} of \
                         its data"
                    )))
                }
            };
            self.record(data[pos], body, sink, chunk, Some(pos))?;
            pos += 9 + body.len();
        }
        Ok(())
    }

    /// The complete records of a chunk cut short by the end of the file: what its compressed
    /// bytes still decompress to, records up to the first incomplete one.
    fn salvage(&mut self, present: &[u8], pos: usize, sink: &mut Sink<'_>) -> Result<(), BagError> {
        // The chunk header: three u64, a u32 CRC, the compression string, the compressed size.
        let Some(clen) = present
            .get(28..32)
            .and_then(|b| b.try_into().ok())
            .map(u32::from_le_bytes)
        else {
            return Ok(());
        };
        let Some(start) = (clen as usize).checked_add(32 + 8) else {
            return Ok(());
        };
        let (Some(compression), Some(data)) =
            (present.get(32..32 + clen as usize), present.get(start..))
        else {
            return Ok(());
        };
        let mut out = Vec::new();
        // Errors are expected here (the data stops mid-frame); what came out before counts.
        let _ = match compression {
            b"zstd" => match zstd::stream::read::Decoder::with_buffer(data) {
                Ok(d) => d.take(MAX_CHUNK).read_to_end(&mut out),
                Err(_) => return Ok(()),
            },
            b"lz4" => lz4_flex::frame::FrameDecoder::new(data)
                .take(MAX_CHUNK)
                .read_to_end(&mut out),
            b"" => {
                out.extend_from_slice(data);
                Ok(data.len())
            }
            _ => return Ok(()),
        };
        let mut at = 0;
        while let Some(Raw {
            op,
            body: Some(body),
            ..
        }) = record_at(&out, at)
        {
            self.record(op, body, sink, pos, Some(at))?;
            at += 9 + body.len();
        }
        Ok(())
    }

    /// One record of the data section, at byte `pos` of the file, or at offset `inner` of the
    /// data of the chunk at byte `pos`.
    fn record(
        &mut self,
        op: u8,
        body: &[u8],
        sink: &mut Sink<'_>,
        pos: usize,
        inner: Option<usize>,
    ) -> Result<(), BagError> {
        let place = || match inner {
            Some(off) => format!(
                "the {} record at offset {off} of the chunk at byte {pos}",
                record_name(op)
            ),
            None => format!("the {} record at byte {pos}", record_name(op)),
        };
        match op {
            op::MESSAGE => {
                let Some(head) = body.get(..MESSAGE_HEADER) else {
                    return Err(sink.error(format!(
                        "mcap: {}: {} bytes, fewer than a message header's {MESSAGE_HEADER}",
                        place(),
                        body.len()
                    )));
                };
                let id = u16::from_le_bytes([head[0], head[1]]);
                let mut t = [0u8; 8];
                t.copy_from_slice(&head[6..14]);
                let log_time = u64::from_le_bytes(t);
                let found = self.channels.binary_search_by_key(&id, |(c, _)| *c);
                let Some((_, channel)) = found.ok().and_then(|i| self.channels.get_mut(i)) else {
                    return Err(sink.error(format!(
                        "mcap: {}: a message of channel {id}, which no channel record before it \
                         defines",
                        place()
                    )));
                };
                let topic = match channel.interned {
                    Some(t) => t,
                    None => {
                        let t =
                            sink.topics
                                .intern(&channel.topic, &channel.schema, &channel.encoding);
                        channel.interned = Some(t);
                        t
                    }
                };
                let time = i64::try_from(log_time).map_err(|_| {
                    sink.topic_error(topic, format!("log time {log_time} ns is out of range"))
                })?;
                sink.message(topic, time, &body[MESSAGE_HEADER..])
            }
            op::SCHEMA => {
                let header = match mcap::parse_record(op, body) {
                    Ok(Record::Schema { header, .. }) => header,
                    Ok(_) => unreachable!("parse_record gives the record of its opcode"),
                    Err(e) => return Err(sink.error(format!("mcap: {}: {e}", place()))),
                };
                if header.id == 0 {
                    return Err(sink.error(format!("mcap: {}: schema id 0 is reserved", place())));
                }
                let def = (header.name, header.encoding);
                match self.schemas.get(&header.id) {
                    Some(old) if *old != def => Err(sink.error(format!(
                        "mcap: {}: schema {} redefined as {:?}, first defined as {:?}",
                        place(),
                        header.id,
                        def.0,
                        old.0
                    ))),
                    Some(_) => Ok(()),
                    None => {
                        self.schemas.insert(header.id, def);
                        Ok(())
                    }
                }
            }
            op::CHANNEL => {
                let ch = match mcap::parse_record(op, body) {
                    Ok(Record::Channel(ch)) => ch,
                    Ok(_) => unreachable!("parse_record gives the record of its opcode"),
                    Err(e) => return Err(sink.error(format!("mcap: {}: {e}", place()))),
                };
                let schema = if ch.schema_id == 0 {
                    String::new()
                } else {
                    match self.schemas.get(&ch.schema_id) {
                        Some((name, _)) => name.clone(),
                        None => {
                            return Err(sink.error(format!(
                                "mcap: {}: channel {} ({}) names schema {}, which no schema \
                                 record before it defines",
                                place(),
                                ch.id,
                                ch.topic,
                                ch.schema_id
                            )))
                        }
                    }
                };
                let at = self.channels.binary_search_by_key(&ch.id, |(c, _)| *c);
                if let Some((_, old)) = at.ok().and_then(|i| self.channels.get(i)) {
                    if old.topic != ch.topic
                        || old.schema != schema
                        || old.encoding != ch.message_encoding
                    {
                        return Err(sink.error(format!(
                            "mcap: {}: channel {} redefined as {} ({schema}), first defined as \
                             {} ({})",
                            place(),
                            ch.id,
                            ch.topic,
                            old.topic,
                            old.schema
                        )));
                    }
                    return Ok(());
                }
                let channel = Channel {
                    topic: ch.topic,
                    schema,
                    encoding: ch.message_encoding,
                    interned: None,
                };
                let at = at.unwrap_or_else(|i| i);
                self.channels.insert(at, (ch.id, channel));
                Ok(())
            }
            // Indexes, attachments, metadata and statistics say nothing trp reads.
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosbag::Bag;
    use mcap::records::MessageHeader;
    use mcap::{Compression, WriteOptions};
    use std::collections::BTreeMap;

    /// An MCAP file of `n` messages on two channels, written by the `mcap` crate with
    /// `compression` and small chunks (so that there are several).
    fn file(compression: Option<Compression>, n: u32) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        let mut w = WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(1000))
            .compression_threads(0)
            .create(&mut out)
            .unwrap();
        let schema = w
            .add_schema("geometry_msgs/msg/Twist", "ros2msg", b"")
            .unwrap();
        let chans: Vec<u16> = ["/a", "/b"]
            .iter()
            .map(|t| w.add_channel(schema, t, "cdr", &BTreeMap::new()).unwrap())
            .collect();
        for i in 0..n {
            let payload: Vec<u8> = (0..52).map(|k| (i as u8).wrapping_add(k)).collect();
            w.write_to_known_channel(
                &MessageHeader {
                    channel_id: chans[(i % 2) as usize],
                    sequence: i,
                    log_time: 1000 + u64::from(i),
                    publish_time: 1000 + u64::from(i),
                },
                &payload,
            )
            .unwrap();
        }
        w.finish().unwrap();
        drop(w);
        out.into_inner()
    }

    /// (topic, index, time, payload) of one message.
    type Read = (usize, u64, i64, Vec<u8>);

    /// Every message, read back.
    fn messages(bytes: &[u8]) -> Result<Vec<Read>, BagError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.mcap");
        std::fs::write(&path, bytes).unwrap();
        let mut got = Vec::new();
        Bag::open(&path)?.read(&mut |_, m| {
            got.push((m.topic, m.index, m.log_time, m.data.to_vec()));
            Ok(())
        })?;
        Ok(got)
    }

    /// The messages as the `mcap` crate's own reader sees them, in the same form.
    fn crate_messages(bytes: &[u8]) -> Vec<Read> {
        let mut counts = [0u64; 2];
        mcap::MessageStream::new(bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                let t = usize::from(m.channel.topic == "/b");
                counts[t] += 1;
                (t, counts[t] - 1, m.log_time as i64, m.data.to_vec())
            })
            .collect()
    }

    #[test]
    fn every_compression_reads_as_the_crate_reads_it() {
        for c in [None, Some(Compression::Zstd), Some(Compression::Lz4)] {
            let bytes = file(c, 200);
            let ours = messages(&bytes).unwrap();
            assert_eq!(ours.len(), 200, "{c:?}");
            assert_eq!(ours, crate_messages(&bytes), "{c:?}");
        }
    }

    #[test]
    fn damage_is_an_error_naming_the_place() {
        let bytes = file(Some(Compression::Zstd), 200);
        // Cut anywhere: an error, never a panic, and never more messages than were written.
        for cut in (0..bytes.len()).step_by(97) {
            let e = messages(&bytes[..cut]).unwrap_err();
            assert!(
                e.message.contains("mcap") || e.message.contains("bag"),
                "{e}"
            );
        }
        // A chunk whose CRC does not match its data.
        let mut bad = bytes.clone();
        let chunk = 8 + 9 + bad[9] as usize; // after the header record
        assert_eq!(bad[chunk], op::CHUNK);
        let crc = chunk + 9 + 24;
        bad[crc] ^= 0xFF;
        let e = messages(&bad).unwrap_err();
        assert!(e.message.contains("CRC"), "{e}");
        // A chunk claiming more than MAX_CHUNK decompressed.
        let mut big = bytes.clone();
        big[chunk + 9 + 16..chunk + 9 + 24].copy_from_slice(&(MAX_CHUNK + 1).to_le_bytes());
        let e = messages(&big).unwrap_err();
        assert!(e.message.contains("more than the"), "{e}");
    }
}
