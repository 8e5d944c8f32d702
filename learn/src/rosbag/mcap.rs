//! MCAP files (as `ros2 bag record -s mcap` and `rosbags-convert` write them): messages read
//! in file order with the `mcap` crate, chunks decompressed (zstd, lz4) and CRCs checked by it.
//! A channel's topic type is its schema's name; its serialisation its message encoding.

use super::{BagError, Sink};
use std::collections::HashMap;
use std::path::Path;

/// Largest MCAP file read (it is read into memory whole).
pub const MAX_FILE: u64 = 4 << 30;

/// The largest decompressed size a chunk may claim: far above what recorders write (a few MB),
/// a bound on what one hostile chunk header can make the reader allocate.
pub const MAX_CHUNK: u64 = 256 << 20;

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
    check_chunk_sizes(&buf).map_err(|m| sink.error(m))?;
    // The raw stream lends each message's bytes from its chunk (the plain stream copies every
    // message into a buffer of its own) and gives the channel only by id.
    let mut stream =
        mcap::read::RawMessageStream::new(&buf).map_err(|e| sink.error(format!("mcap: {e}")))?;
    let mut channels: HashMap<u16, usize> = HashMap::new();
    while let Some(item) = stream.next() {
        let msg = item.map_err(|e| sink.error(format!("mcap: {e}")))?;
        let id = msg.header.channel_id;
        let topic = match channels.get(&id) {
            Some(&t) => t,
            None => {
                let Some(channel) = stream.get_channel(id) else {
                    return Err(sink.error(format!(
                        "mcap: a message of channel {id}, which no channel record defines"
                    )));
                };
                let ty = channel.schema.as_ref().map_or("", |s| s.name.as_str());
                let t = sink
                    .topics
                    .intern(&channel.topic, ty, &channel.message_encoding);
                channels.insert(id, t);
                t
            }
        };
        let time = i64::try_from(msg.header.log_time).map_err(|_| {
            sink.topic_error(
                topic,
                format!("log time {} ns is out of range", msg.header.log_time),
            )
        })?;
        sink.message(topic, time, &msg.data)?;
    }
    Ok(())
}

/// Walk the records of the data section (without decompressing) and refuse a chunk that
/// claims a decompressed size above [`MAX_CHUNK`], before the `mcap` crate allocates it.
/// Damage of any other kind is left for the crate to report.
fn check_chunk_sizes(buf: &[u8]) -> Result<(), String> {
    const CHUNK: u8 = 0x06;
    const FOOTER: u8 = 0x02;
    const DATA_END: u8 = 0x0F;
    let mut pos = 8usize;
    while let Some(&op) = buf.get(pos) {
        let Some(len) = buf
            .get(pos + 1..pos + 9)
            .and_then(|b| b.try_into().ok())
            .map(u64::from_le_bytes)
        else {
            return Ok(());
        };
        let body = pos + 9;
        if op == CHUNK {
            // message_start_time u64, message_end_time u64, uncompressed_size u64, ...
            if let Some(size) = buf
                .get(body + 16..body + 24)
                .and_then(|b| b.try_into().ok())
                .map(u64::from_le_bytes)
            {
                if size > MAX_CHUNK {
                    return Err(format!(
                        "mcap: the chunk at byte {pos} claims {size} bytes decompressed, more \
                         than the {MAX_CHUNK} accepted"
                    ));
                }
            }
        }
        if op == FOOTER || op == DATA_END {
            return Ok(());
        }
        match usize::try_from(len).ok().and_then(|l| body.checked_add(l)) {
            Some(next) => pos = next,
            None => return Ok(()),
        }
    }
    Ok(())
}
