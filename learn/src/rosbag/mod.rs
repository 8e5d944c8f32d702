//! ROS bags: rosbag2 folders and files (SQLite `.db3`, MCAP) and ROS 1 bags (v2.0), read into
//! trp's raw trace records.
//!
//! * [`Bag`]: one recording, opened by content (a folder with `metadata.yaml`, or a file whose
//!   first bytes say SQLite, MCAP or ROS 1), and read message by message in file order.
//! * [`wire`], [`msgs`]: the CDR and ROS 1 wire formats and the message types decoded.
//! * [`sqlite`], [`mcap`], [`ros1`]: the three containers.
//! * [`info`]: what `trp info` prints (topics, counts, duration, laser geometry).
//! * [`raw`]: scans paired with odometry, commands and the laser's mounting, as raw records.
//!
//! Every error names the file, and where it concerns a message its topic and its index within
//! the topic (0-based); nothing in a bag can make the readers panic or allocate without bound.

pub mod info;
pub mod mcap;
pub mod msgs;
pub mod raw;
pub mod ros1;
pub mod sqlite;
pub mod wire;
pub mod write;

use msgs::Kind;
use std::collections::HashMap;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use wire::Encoding;

/// An error reading a bag: the file, and the topic and message index when it concerns one.
#[derive(Debug, Clone, PartialEq)]
pub struct BagError {
    pub file: String,
    pub topic: Option<String>,
    /// The index of the message within its topic, 0-based.
    pub index: Option<u64>,
    pub message: String,
}

impl fmt::Display for BagError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.file)?;
        match (&self.topic, self.index) {
            (Some(t), Some(i)) => write!(f, "topic {t}, message {i}: ")?,
            (Some(t), None) => write!(f, "topic {t}: ")?,
            (None, Some(i)) => write!(f, "message {i}: ")?,
            (None, None) => {}
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for BagError {}

impl BagError {
    pub fn file(file: &Path, message: impl Into<String>) -> Self {
        Self {
            file: file.display().to_string(),
            topic: None,
            index: None,
            message: message.into(),
        }
    }
}

/// The storage formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    Sqlite3,
    Mcap,
    Ros1,
}

impl Storage {
    pub fn name(self) -> &'static str {
        match self {
            Self::Sqlite3 => "sqlite3",
            Self::Mcap => "mcap",
            Self::Ros1 => "rosbag v2.0",
        }
    }
}

const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";
const ROS1_MAGIC: &[u8] = b"#ROSBAG V";

/// What the first bytes of a file say it is, if a bag.
pub fn sniff(head: &[u8]) -> Option<Storage> {
    if head.starts_with(SQLITE_MAGIC) {
        Some(Storage::Sqlite3)
    } else if head.starts_with(MCAP_MAGIC) {
        Some(Storage::Mcap)
    } else if head.starts_with(ROS1_MAGIC) {
        Some(Storage::Ros1)
    } else {
        None
    }
}

/// Whether `path` is a bag: a folder holding `metadata.yaml`, or a file starting with the
/// magic bytes of SQLite, MCAP or a ROS 1 bag.
pub fn is_bag(path: &Path) -> bool {
    if path.is_dir() {
        return path.join("metadata.yaml").is_file();
    }
    let mut head = [0u8; 16];
    let Ok(mut file) = std::fs::File::open(path) else {
        return false;
    };
    let mut n = 0;
    while n < head.len() {
        match file.read(&mut head[n..]) {
            Ok(0) | Err(_) => break,
            Ok(k) => n += k,
        }
    }
    sniff(&head[..n]).is_some()
}

/// One topic (ROS 1 connections of the same topic and type are merged).
#[derive(Debug, Clone, PartialEq)]
pub struct Topic {
    pub name: String,
    pub type_name: String,
    /// The serialisation as the bag names it (`cdr`, `ros1`, ...).
    pub serialization: String,
    /// The wire format, when trp reads it.
    pub encoding: Option<Encoding>,
    /// The message kind, when trp decodes this type.
    pub kind: Option<Kind>,
    pub count: u64,
}

impl Topic {
    /// Whether messages of this topic are decoded.
    pub fn decoded(&self) -> bool {
        self.encoding.is_some() && self.kind.is_some()
    }
}

/// One message as stored: its topic, its index within the topic, its log (receive) time in
/// nanoseconds since the epoch, and its serialised bytes (which a container may leave empty
/// for a topic that is not [`Topic::decoded`]).
#[derive(Debug, Clone, Copy)]
pub struct Message<'a> {
    pub topic: usize,
    pub index: u64,
    pub log_time: i64,
    pub data: &'a [u8],
}

/// The topics met so far; containers intern their channels or connections here.
#[derive(Debug, Default)]
pub struct Topics {
    pub list: Vec<Topic>,
    by_key: HashMap<(String, String, String), usize>,
}

impl Topics {
    /// The index of topic `name` of `type_name` serialised as `serialization`.
    pub fn intern(&mut self, name: &str, type_name: &str, serialization: &str) -> usize {
        let key = (
            name.to_string(),
            type_name.to_string(),
            serialization.to_string(),
        );
        if let Some(&i) = self.by_key.get(&key) {
            return i;
        }
        let encoding = match serialization {
            "cdr" => Some(Encoding::Cdr),
            "ros1" => Some(Encoding::Ros1),
            "json" => Some(Encoding::Json),
            _ => None,
        };
        self.list.push(Topic {
            name: name.to_string(),
            type_name: type_name.to_string(),
            serialization: serialization.to_string(),
            encoding,
            kind: Kind::of_type(type_name),
            count: 0,
        });
        self.by_key.insert(key, self.list.len() - 1);
        self.list.len() - 1
    }

    /// Count one more message of `topic`, giving its index within the topic.
    fn next_index(&mut self, topic: usize) -> u64 {
        match self.list.get_mut(topic) {
            Some(t) => {
                t.count += 1;
                t.count - 1
            }
            None => 0,
        }
    }
}

/// What a visitor of messages returns on an error: a message, wrapped by the reader into a
/// [`BagError`] naming the file, topic and index.
pub type VisitResult = Result<(), String>;

/// A bag: one or more files of one recording.
#[derive(Debug, Clone)]
pub struct Bag {
    /// The path given (a folder or a file).
    pub path: PathBuf,
    /// The files, in order, with their storage.
    pub files: Vec<(PathBuf, Storage)>,
}

impl Bag {
    /// Open a bag: a rosbag2 folder (its `metadata.yaml` lists the files) or a single file
    /// recognised by its first bytes.
    pub fn open(path: &Path) -> Result<Self, BagError> {
        let files = if path.is_dir() {
            folder_files(path)?
        } else {
            vec![(path.to_path_buf(), sniff_file(path)?)]
        };
        Ok(Self {
            path: path.to_path_buf(),
            files,
        })
    }

    /// The storage of the first file (a recording uses one).
    pub fn storage(&self) -> Option<Storage> {
        self.files.first().map(|(_, s)| s).copied()
    }

    /// Total size of the files, bytes.
    pub fn size(&self) -> u64 {
        self.files
            .iter()
            .filter_map(|(p, _)| std::fs::metadata(p).ok())
            .map(|m| m.len())
            .sum()
    }

    /// Read every message in file order, calling `visit` with the topics so far and the
    /// message. Returns the topics with their message counts.
    pub fn read(
        &self,
        visit: &mut dyn FnMut(&[Topic], Message<'_>) -> VisitResult,
    ) -> Result<Vec<Topic>, BagError> {
        let mut topics = Topics::default();
        for (file, storage) in &self.files {
            let mut sink = Sink {
                file,
                topics: &mut topics,
                visit,
                last: None,
            };
            match storage {
                Storage::Sqlite3 => sqlite::read(file, &mut sink)?,
                Storage::Mcap => mcap::read(file, &mut sink)?,
                Storage::Ros1 => ros1::read(file, &mut sink)?,
            }
        }
        Ok(topics.list)
    }
}

/// Where containers deliver messages: counts them per topic and wraps visitor errors.
pub struct Sink<'s> {
    file: &'s Path,
    pub topics: &'s mut Topics,
    visit: &'s mut dyn FnMut(&[Topic], Message<'_>) -> VisitResult,
    /// The last message delivered: topic and index.
    last: Option<(usize, u64)>,
}

impl Sink<'_> {
    /// Deliver one message of `topic`.
    pub fn message(&mut self, topic: usize, log_time: i64, data: &[u8]) -> Result<(), BagError> {
        let index = self.topics.next_index(topic);
        self.last = Some((topic, index));
        let msg = Message {
            topic,
            index,
            log_time,
            data,
        };
        (self.visit)(&self.topics.list, msg).map_err(|message| BagError {
            file: self.file.display().to_string(),
            topic: self.topics.list.get(topic).map(|t| t.name.clone()),
            index: Some(index),
            message,
        })
    }

    /// An error at the current position of the file (the container itself is damaged): names
    /// the last message delivered before it, by topic and index.
    pub fn error(&self, message: impl fmt::Display) -> BagError {
        let (topic, index) = match self.last {
            Some((t, i)) => (self.topics.list.get(t).map(|t| t.name.clone()), Some(i)),
            None => (None, None),
        };
        let place = match (&topic, index) {
            (Some(t), Some(i)) => format!(" (after topic {t}, message {i})"),
            _ => " (before the first message)".to_string(),
        };
        BagError::file(self.file, format!("{message}{place}"))
    }

    /// An error about the next message of `topic` (not yet delivered).
    pub fn topic_error(&self, topic: usize, message: impl Into<String>) -> BagError {
        let t = self.topics.list.get(topic);
        BagError {
            file: self.file.display().to_string(),
            topic: t.map(|t| t.name.clone()),
            index: t.map(|t| t.count),
            message: message.into(),
        }
    }

    pub fn file(&self) -> &Path {
        self.file
    }
}

fn sniff_file(path: &Path) -> Result<Storage, BagError> {
    let mut head = [0u8; 16];
    let mut file = std::fs::File::open(path).map_err(|e| BagError::file(path, e.to_string()))?;
    let mut n = 0;
    while n < head.len() {
        match file.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) => return Err(BagError::file(path, e.to_string())),
        }
    }
    sniff(&head[..n]).ok_or_else(|| {
        BagError::file(
            path,
            "not a bag: neither SQLite (rosbag2 .db3), MCAP nor a ROS 1 bag",
        )
    })
}

/// The files of a rosbag2 folder, from its `metadata.yaml`.
fn folder_files(dir: &Path) -> Result<Vec<(PathBuf, Storage)>, BagError> {
    let meta_path = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta_path)
        .map_err(|e| BagError::file(&meta_path, format!("not a rosbag2 folder: {e}")))?;
    let meta: serde_norway::Value = serde_norway::from_str(&text)
        .map_err(|e| BagError::file(&meta_path, format!("not YAML: {e}")))?;
    let info = meta.get("rosbag2_bagfile_information").ok_or_else(|| {
        BagError::file(
            &meta_path,
            "no 'rosbag2_bagfile_information' (not rosbag2 metadata)",
        )
    })?;
    if let Some(mode) = info.get("compression_mode").and_then(|v| v.as_str()) {
        if !mode.is_empty() && !mode.eq_ignore_ascii_case("none") {
            return Err(BagError::file(
                &meta_path,
                format!(
                    "field 'compression_mode': {mode} compression of whole files is not \
                     supported (MCAP's own chunk compression is)"
                ),
            ));
        }
    }
    let paths = info
        .get("relative_file_paths")
        .and_then(|v| v.as_sequence())
        .ok_or_else(|| BagError::file(&meta_path, "field 'relative_file_paths': missing"))?;
    let mut files = Vec::new();
    for (i, p) in paths.iter().enumerate() {
        let rel = p.as_str().ok_or_else(|| {
            BagError::file(
                &meta_path,
                format!("field 'relative_file_paths[{i}]': not a string"),
            )
        })?;
        let rel_path = Path::new(rel);
        // A relative path must stay inside the folder.
        if rel_path.is_absolute()
            || rel_path
                .components()
                .any(|c| matches!(c, std::path::Component::ParentDir))
        {
            return Err(BagError::file(
                &meta_path,
                format!("field 'relative_file_paths[{i}]': {rel:?} leaves the folder"),
            ));
        }
        let path = dir.join(rel_path);
        let storage = sniff_file(&path)?;
        if storage == Storage::Ros1 {
            return Err(BagError::file(&path, "a ROS 1 bag inside a rosbag2 folder"));
        }
        files.push((path, storage));
    }
    if files.is_empty() {
        return Err(BagError::file(&meta_path, "the folder lists no bag files"));
    }
    Ok(files)
}
