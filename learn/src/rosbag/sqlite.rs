//! rosbag2's SQLite storage (`.db3`): a `topics` table (id, name, type, serialization_format)
//! and a `messages` table (topic_id, timestamp in ns, data), read in timestamp order (ties by
//! rowid; the table is read front to back in rowid order when that is the same order, as it is
//! when rosbag2 wrote the rows as messages arrived); the bytes of messages of types trp does
//! not decode are not fetched (they are delivered empty). Opened
//! read-only and immutable, so nothing is written next to the bag (it may be on a read-only
//! disk).

use super::{BagError, Sink};
use rusqlite::{Connection, OpenFlags};
use std::collections::HashMap;
use std::path::Path;

/// A `file:` URI for SQLite with the characters it treats specially escaped.
fn uri(path: &Path) -> String {
    let mut out = String::from("file:");
    for b in path.to_string_lossy().bytes() {
        match b {
            b'%' | b'?' | b'#' => out.push_str(&format!("%{b:02X}")),
            _ => out.push(char::from(b)),
        }
    }
    out.push_str("?immutable=1");
    out
}

pub fn read(path: &Path, sink: &mut Sink<'_>) -> Result<(), BagError> {
    let flags = OpenFlags::SQLITE_OPEN_READ_ONLY
        | OpenFlags::SQLITE_OPEN_URI
        | OpenFlags::SQLITE_OPEN_NO_MUTEX;
    // Non-ASCII paths go through lossily; open them plainly instead.
    let conn = if path.to_str().is_some() {
        Connection::open_with_flags(uri(path), flags)
    } else {
        Connection::open_with_flags(path, flags - OpenFlags::SQLITE_OPEN_URI)
    }
    .map_err(|e| sink.error(format!("sqlite: {e}")))?;
    // Map the file rather than copy every page through read(): one pass over the whole bag.
    // SQLite caps the size at its compile-time maximum, and falls back to reads without mmap.
    conn.pragma_update(None, "mmap_size", 1i64 << 32)
        .map_err(|e| sink.error(format!("sqlite: {e}")))?;

    let mut topics: HashMap<i64, usize> = HashMap::new();
    {
        let mut stmt = conn
            .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
            .map_err(|e| sink.error(format!("sqlite: table 'topics': {e}")))?;
        let mut rows = stmt
            .query([])
            .map_err(|e| sink.error(format!("sqlite: table 'topics': {e}")))?;
        loop {
            let row = match rows.next() {
                Ok(Some(row)) => row,
                Ok(None) => break,
                Err(e) => return Err(sink.error(format!("sqlite: table 'topics': {e}"))),
            };
            let get = |i: usize| -> Result<String, BagError> {
                row.get::<_, String>(i)
                    .map_err(|e| sink.error(format!("sqlite: table 'topics', column {i}: {e}")))
            };
            let id: i64 = row
                .get(0)
                .map_err(|e| sink.error(format!("sqlite: table 'topics', column 'id': {e}")))?;
            let (name, ty, ser) = (get(1)?, get(2)?, get(3)?);
            topics.insert(id, sink.topics.intern(&name, &ty, &ser));
        }
    }

    // Only the bytes of messages trp decodes are fetched: SQLite then skips the overflow pages
    // of the others (point clouds, custom types), which are only counted.
    let mut wanted: Vec<i64> = topics
        .iter()
        .filter(|(_, &t)| sink.topics.list.get(t).is_some_and(|t| t.decoded()))
        .map(|(&id, _)| id)
        .collect();
    wanted.sort_unstable();
    // A CASE of plain comparisons: `topic_id IN (...)` made SQLite seek an ephemeral index for
    // every row, a tenth of the whole reading.
    let fetch = if wanted.is_empty() {
        "NULL".to_string()
    } else {
        let whens: String = wanted
            .iter()
            .map(|id| format!(" WHEN {id} THEN data"))
            .collect();
        format!("CASE topic_id{whens} END")
    };
    let order = if rowid_order_is_time_order(&conn).map_err(|e| sink.error(e))? {
        "id"
    } else {
        "timestamp, id"
    };
    let query = format!("SELECT topic_id, timestamp, {fetch} FROM messages ORDER BY {order}");
    // Topic ids to topics, by binary search (a bag has a few dozen topics at most).
    let mut topics: Vec<(i64, usize)> = topics.into_iter().collect();
    topics.sort_unstable();
    let mut stmt = conn
        .prepare(&query)
        .map_err(|e| sink.error(format!("sqlite: table 'messages': {e}")))?;
    let mut rows = stmt
        .query([])
        .map_err(|e| sink.error(format!("sqlite: table 'messages': {e}")))?;
    loop {
        let row = match rows.next() {
            Ok(Some(row)) => row,
            Ok(None) => break,
            Err(e) => return Err(sink.error(format!("sqlite: table 'messages': {e}"))),
        };
        let topic_id: i64 = row
            .get(0)
            .map_err(|e| sink.error(format!("sqlite: column 'topic_id': {e}")))?;
        let found = topics.binary_search_by_key(&topic_id, |&(id, _)| id);
        let Some(&(_, topic)) = found.ok().and_then(|i| topics.get(i)) else {
            return Err(sink.error(format!(
                "sqlite: a message of topic id {topic_id}, which the 'topics' table lacks"
            )));
        };
        let time: i64 = row
            .get(1)
            .map_err(|e| sink.topic_error(topic, format!("sqlite: column 'timestamp': {e}")))?;
        let data = match row.get_ref(2) {
            Ok(rusqlite::types::ValueRef::Blob(b)) => b,
            // Not fetched (a type trp does not decode), or stored as NULL.
            Ok(rusqlite::types::ValueRef::Null) => &[],
            Ok(other) => {
                return Err(sink.topic_error(
                    topic,
                    format!(
                        "sqlite: column 'data' holds {:?}, not a blob",
                        other.data_type()
                    ),
                ))
            }
            Err(e) => return Err(sink.topic_error(topic, format!("sqlite: column 'data': {e}"))),
        };
        sink.message(topic, time, data)?;
    }
    Ok(())
}

/// Whether reading the messages in rowid order gives them in time order (ties by rowid), as
/// it does when rosbag2 wrote them as they arrived. Then the table is read front to back,
/// page after page; otherwise `ORDER BY timestamp` walks the index and seeks the table once
/// per row, which cost about as much as the rest of the reading. The check reads the two
/// integer columns only: from `timestamp_idx` alone where the bag has it, else by a sort.
fn rowid_order_is_time_order(conn: &Connection) -> Result<bool, String> {
    let mut stmt = conn
        .prepare("SELECT id FROM messages ORDER BY timestamp, id")
        .map_err(|e| format!("sqlite: table 'messages': {e}"))?;
    let mut rows = stmt
        .query([])
        .map_err(|e| format!("sqlite: table 'messages': {e}"))?;
    let mut last = i64::MIN;
    loop {
        match rows.next() {
            Ok(Some(row)) => {
                let id: i64 = row
                    .get(0)
                    .map_err(|e| format!("sqlite: column 'id': {e}"))?;
                if id < last {
                    return Ok(false);
                }
                last = id;
            }
            Ok(None) => return Ok(true),
            Err(e) => return Err(format!("sqlite: table 'messages': {e}")),
        }
    }
}
