//! ROS 1 bags, format 2.0: a magic line, then records (a header of `name=value` fields, then
//! data). Chunks (op 0x05; uncompressed, bz2 or lz4) hold connection records (op 0x07) and
//! message data records (op 0x02); the index records after them (ops 0x04, 0x06, and
//! connections again) are not needed to read every message in order and are skipped.
//!
//! Written here rather than taken from a crate because the format is small and because every
//! length in it must be checked against the bytes present: no record, field or chunk length is
//! trusted before it is.

use super::{BagError, Sink};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

const MAGIC: &[u8] = b"#ROSBAG V2.0\n";
const OP_MSG_DATA: u8 = 0x02;
const OP_BAG_HEADER: u8 = 0x03;
const OP_CHUNK: u8 = 0x05;
const OP_CONNECTION: u8 = 0x07;

/// Largest bag file read (it is read into memory whole).
pub const MAX_FILE: u64 = 4 << 30;

/// The largest decompressed size a chunk may claim (rosbag writes 768 KiB chunks).
pub const MAX_CHUNK: usize = 256 << 20;

/// A header field: name and value.
type Field<'a> = (&'a [u8], &'a [u8]);

/// One record: its header fields and its data.
struct Record<'a> {
    fields: Vec<Field<'a>>,
    data: &'a [u8],
    /// Offset of the record in its buffer.
    at: usize,
}

impl<'a> Record<'a> {
    fn field(&self, name: &str) -> Option<&'a [u8]> {
        self.fields
            .iter()
            .find(|(k, _)| *k == name.as_bytes())
            .map(|(_, v)| *v)
    }

    fn op(&self) -> Option<u8> {
        self.field("op").and_then(|v| v.first()).copied()
    }

    fn u32_field(&self, name: &str) -> Result<u32, String> {
        let v = self
            .field(name)
            .ok_or_else(|| format!("record at byte {}: no '{name}' field", self.at))?;
        let b: [u8; 4] = v.try_into().map_err(|_| {
            format!(
                "record at byte {}: field '{name}' has {} bytes, not 4",
                self.at,
                v.len()
            )
        })?;
        Ok(u32::from_le_bytes(b))
    }

    fn str_field(&self, name: &str) -> Result<&'a str, String> {
        let v = self
            .field(name)
            .ok_or_else(|| format!("record at byte {}: no '{name}' field", self.at))?;
        std::str::from_utf8(v)
            .map_err(|_| format!("record at byte {}: field '{name}' is not UTF-8", self.at))
    }
}

fn u32_at(buf: &[u8], pos: usize) -> Option<u32> {
    buf.get(pos..pos.checked_add(4)?)
        .and_then(|b| b.try_into().ok())
        .map(u32::from_le_bytes)
}

/// The `name=value` fields of a header block.
fn fields(mut block: &[u8], at: usize) -> Result<Vec<Field<'_>>, String> {
    let mut out = Vec::new();
    while !block.is_empty() {
        let len = u32_at(block, 0)
            .ok_or_else(|| format!("record at byte {at}: a header field length is cut off"))?
            as usize;
        let field = block.get(4..4usize.saturating_add(len)).ok_or_else(|| {
            format!(
                "record at byte {at}: a header field claims {len} bytes, {} remain",
                block.len() - 4
            )
        })?;
        let eq = field
            .iter()
            .position(|&b| b == b'=')
            .ok_or_else(|| format!("record at byte {at}: a header field has no '='"))?;
        out.push((&field[..eq], &field[eq + 1..]));
        block = &block[4 + len..];
    }
    Ok(out)
}

/// The record at `pos` of `buf` and the position after it.
fn record(buf: &[u8], pos: usize) -> Result<(Record<'_>, usize), String> {
    let cut = |what: &str| format!("record at byte {pos}: the file ends inside its {what}");
    let hlen = u32_at(buf, pos).ok_or_else(|| cut("header length"))? as usize;
    let hstart = pos + 4;
    let header = buf
        .get(hstart..hstart.saturating_add(hlen))
        .ok_or_else(|| cut("header"))?;
    let dpos = hstart + hlen;
    let dlen = u32_at(buf, dpos).ok_or_else(|| cut("data length"))? as usize;
    let data = buf
        .get(dpos + 4..(dpos + 4).saturating_add(dlen))
        .ok_or_else(|| {
            format!(
                "record at byte {pos}: its data claims {dlen} bytes, {} remain",
                buf.len().saturating_sub(dpos + 4)
            )
        })?;
    Ok((
        Record {
            fields: fields(header, pos)?,
            data,
            at: pos,
        },
        dpos + 4 + dlen,
    ))
}

/// Decompress a chunk's data into `out`, which must come to exactly `size` bytes.
fn decompress(
    compression: &str,
    data: &[u8],
    size: usize,
    out: &mut Vec<u8>,
) -> Result<(), String> {
    out.clear();
    if size > MAX_CHUNK {
        return Err(format!(
            "the chunk claims {size} bytes decompressed, more than the {MAX_CHUNK} accepted"
        ));
    }
    // Read at most one byte more than claimed, to notice a chunk that is longer.
    let limit = size as u64 + 1;
    let result = match compression {
        "none" => {
            out.extend_from_slice(data);
            Ok(data.len())
        }
        "bz2" => bzip2::read::BzDecoder::new(data)
            .take(limit)
            .read_to_end(out),
        "lz4" => lz4_flex::frame::FrameDecoder::new(data)
            .take(limit)
            .read_to_end(out),
        other => {
            return Err(format!(
                "chunk compression '{other}' is not supported (none, bz2, lz4)"
            ))
        }
    };
    result.map_err(|e| format!("{compression} chunk: {e}"))?;
    if out.len() != size {
        return Err(format!(
            "the {compression} chunk holds {} bytes, its header says {size}",
            if out.len() > size {
                "more than".to_string()
            } else {
                out.len().to_string()
            }
        ));
    }
    Ok(())
}

pub fn read(path: &Path, sink: &mut Sink<'_>) -> Result<(), BagError> {
    let len = std::fs::metadata(path)
        .map_err(|e| sink.error(e.to_string()))?
        .len();
    if len > MAX_FILE {
        return Err(sink.error(format!(
            "{len} bytes is more than the {MAX_FILE} bytes a bag may have here"
        )));
    }
    let buf = std::fs::read(path).map_err(|e| sink.error(e.to_string()))?;
    if !buf.starts_with(MAGIC) {
        let line: String = buf
            .iter()
            .take_while(|&&b| b != b'\n')
            .take(20)
            .map(|&b| char::from(b))
            .collect();
        return Err(sink.error(format!(
            "only ROS 1 bag format 2.0 is read; this file starts {line:?}"
        )));
    }
    // Connection id to topic.
    let mut conns: HashMap<u32, usize> = HashMap::new();
    let mut chunk = Vec::new();
    let mut pos = MAGIC.len();
    while pos < buf.len() {
        let (rec, next) = record(&buf, pos).map_err(|m| sink.error(m))?;
        match rec.op() {
            Some(OP_CHUNK) => {
                let compression = rec.str_field("compression").map_err(|m| sink.error(m))?;
                let size = rec.u32_field("size").map_err(|m| sink.error(m))? as usize;
                decompress(compression, rec.data, size, &mut chunk)
                    .map_err(|m| sink.error(format!("chunk at byte {pos}: {m}")))?;
                let mut cpos = 0;
                while cpos < chunk.len() {
                    let (inner, cnext) = record(&chunk, cpos)
                        .map_err(|m| sink.error(format!("chunk at byte {pos}: {m}")))?;
                    inner_record(&inner, &mut conns, sink).map_err(|e| relocate(e, pos))?;
                    cpos = cnext;
                }
            }
            Some(OP_CONNECTION | OP_MSG_DATA) => inner_record(&rec, &mut conns, sink)?,
            Some(OP_BAG_HEADER) | Some(_) => {}
            None => return Err(sink.error(format!("record at byte {pos}: no 'op' field"))),
        }
        pos = next;
    }
    Ok(())
}

/// Say which chunk an error inside one comes from.
fn relocate(mut e: BagError, chunk_at: usize) -> BagError {
    if e.topic.is_none() {
        e.message = format!("chunk at byte {chunk_at}: {}", e.message);
    }
    e
}

/// A connection or message data record (inside a chunk, or outside in an unchunked bag).
fn inner_record(
    rec: &Record<'_>,
    conns: &mut HashMap<u32, usize>,
    sink: &mut Sink<'_>,
) -> Result<(), BagError> {
    match rec.op() {
        Some(OP_CONNECTION) => {
            let id = rec.u32_field("conn").map_err(|m| sink.error(m))?;
            let topic = rec.str_field("topic").map_err(|m| sink.error(m))?;
            // The data is a header block too: type, md5sum, message_definition, ...
            let info = Record {
                fields: fields(rec.data, rec.at).map_err(|m| sink.error(m))?,
                data: &[],
                at: rec.at,
            };
            let ty = info.str_field("type").map_err(|m| sink.error(m))?;
            let t = sink.topics.intern(topic, ty, "ros1");
            conns.insert(id, t);
            Ok(())
        }
        Some(OP_MSG_DATA) => {
            let id = rec.u32_field("conn").map_err(|m| sink.error(m))?;
            let &topic = conns.get(&id).ok_or_else(|| {
                sink.error(format!(
                    "record at byte {}: a message of connection {id}, not defined before it",
                    rec.at
                ))
            })?;
            let time = rec
                .field("time")
                .and_then(|v| <[u8; 8]>::try_from(v).ok())
                .ok_or_else(|| {
                    sink.topic_error(topic, "its 'time' field is missing or not 8 bytes")
                })?;
            let sec = u32::from_le_bytes([time[0], time[1], time[2], time[3]]);
            let nsec = u32::from_le_bytes([time[4], time[5], time[6], time[7]]);
            let t = i64::from(sec) * 1_000_000_000 + i64::from(nsec);
            sink.message(topic, t, rec.data)
        }
        _ => Ok(()),
    }
}

/// Rewrite the chunks of a ROS 1 bag with another compression (`none`, `bz2` or `lz4`),
/// keeping everything else; the index records' chunk positions are then stale, which this
/// reader does not use. For tests of the decompressors on real bags.
pub fn recompress(bag: &[u8], compression: &str) -> Result<Vec<u8>, String> {
    use std::io::Write;
    if !bag.starts_with(MAGIC) {
        return Err("not a ROS 1 bag v2.0".into());
    }
    let mut out = MAGIC.to_vec();
    let mut pos = MAGIC.len();
    let mut plain = Vec::new();
    while pos < bag.len() {
        let (rec, next) = record(bag, pos)?;
        if rec.op() != Some(OP_CHUNK) {
            out.extend_from_slice(&bag[pos..next]);
            pos = next;
            continue;
        }
        let size = rec.u32_field("size")? as usize;
        decompress(rec.str_field("compression")?, rec.data, size, &mut plain)?;
        let packed = match compression {
            "none" => plain.clone(),
            "bz2" => {
                let mut e = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::best());
                e.write_all(&plain).map_err(|e| e.to_string())?;
                e.finish().map_err(|e| e.to_string())?
            }
            "lz4" => {
                let mut e = lz4_flex::frame::FrameEncoder::new(Vec::new());
                e.write_all(&plain).map_err(|e| e.to_string())?;
                e.finish().map_err(|e| e.to_string())?
            }
            other => return Err(format!("unknown compression {other}")),
        };
        let mut header = Vec::new();
        let mut put = |name: &[u8], value: &[u8]| {
            header.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
            header.extend_from_slice(name);
            header.push(b'=');
            header.extend_from_slice(value);
        };
        put(b"op", &[OP_CHUNK]);
        put(b"compression", compression.as_bytes());
        put(b"size", &(size as u32).to_le_bytes());
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        out.extend_from_slice(&(packed.len() as u32).to_le_bytes());
        out.extend_from_slice(&packed);
        pos = next;
    }
    Ok(out)
}
