//! Writing runs as MCAP, so that Foxglove (or any ROS 2 tool) can replay them and
//! `trp abstract` can read them back.
//!
//! [`McapTraceWriter`] streams one tick at a time, like the JSON Lines writers: per tick a
//! `sensor_msgs/msg/LaserScan` on `/scan` (frame `base_link`, the robot's), a
//! `nav_msgs/msg/Odometry` on `/odom` (frame `map` to `base_link`: the pose and the measured
//! velocity), a `tf2_msgs/msg/TFMessage` on `/tf` (`map` to `base_link`, so that a 3D view
//! places the scan), the commanded `geometry_msgs/msg/Twist` on `/cmd_vel`, and the tick on
//! the JSON channel [`TICK_TOPIC`] (the decided action, the chain of rules that fired, the goal
//! and the sonar ranges, which have no standard message of their own here). The world goes
//! first, once, as a `nav_msgs/msg/OccupancyGrid` on `/map` ([`OccupancyMap`]).
//!
//! ROS messages are CDR (little-endian XCDR1) with `ros2msg` schemas, the JSON channel has a
//! JSON Schema. Chunks are zstd-compressed, single-threaded so that the same run gives the
//! same bytes on any machine; log and header times are the run's own clock (seconds since its
//! start, from 0), never the wall clock.

use super::msgs::Quaternion;
use mcap::records::MessageHeader;
use mcap::write::{NoSeek, WriteOptions, Writer};
use mcap::Compression;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{self, Seek, Write};
use trp_runtime::trace::RawRecord;
use trp_runtime::{Action, Point};

/// The topic of the JSON channel of ticks.
pub const TICK_TOPIC: &str = "/trp/tick";
/// Its schema's name, by which readers recognise it.
pub const TICK_SCHEMA: &str = "trp/Tick";

/// The world as an occupancy grid (row-major from the lower-left cell, as ROS has it):
/// 100 occupied, 0 free, -1 unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyMap {
    /// Metres per cell.
    pub resolution: f64,
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: Point,
    pub width: u32,
    pub height: u32,
    pub cells: Vec<i8>,
}

/// One fired rule of a decision: the TRP's name and the rule's index in it (0-based).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FiredRule {
    pub trp: String,
    pub rule: u32,
}

/// What a tick adds to its raw record: the velocity commanded for its action (m/s, rad/s)
/// and the rules that chose it.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    pub command: (f64, f64),
    pub chain: &'a [FiredRule],
}

/// The JSON message of a tick on [`TICK_TOPIC`].
#[derive(Serialize)]
struct TickJson<'a> {
    t: f64,
    action: Option<Action>,
    chain: &'a [FiredRule],
    goal: Option<Point>,
    sonar: Option<&'a [f64]>,
}

const TICK_JSON_SCHEMA: &str = r#"{"title":"trp/Tick","description":"One tick of a trp run: the decided action, the rules that fired (top TRP first), the goal and the sonar ranges","type":"object","properties":{"t":{"type":"number","description":"seconds since the start of the run"},"action":{"type":["string","null"],"enum":["go_fwd","go_backward","turn_left","turn_right","stop","nil",null]},"chain":{"type":"array","items":{"type":"object","properties":{"trp":{"type":"string"},"rule":{"type":"integer","minimum":0}},"required":["trp","rule"]}},"goal":{"type":["object","null"],"properties":{"x":{"type":"number"},"y":{"type":"number"}}},"sonar":{"type":["array","null"],"items":{"type":"number"}}},"required":["t","action","chain"]}"#;

const SEP: &str =
    "\n================================================================================\n";

fn schema(main: &str, deps: &[(&str, &str)]) -> String {
    let mut s = main.to_string();
    for (name, def) in deps {
        s.push_str(SEP);
        s.push_str("MSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(def);
    }
    s
}

const TIME: (&str, &str) = ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec");
const HEADER: (&str, &str) = (
    "std_msgs/Header",
    "builtin_interfaces/Time stamp\nstring frame_id",
);
const VECTOR3: (&str, &str) = ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z");
const POINT: (&str, &str) = ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z");
const QUATERNION: (&str, &str) = (
    "geometry_msgs/Quaternion",
    "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
);
const POSE: (&str, &str) = (
    "geometry_msgs/Pose",
    "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
);
const TWIST_DEF: &str = "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular";

fn laser_scan_schema() -> String {
    schema(
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n\
         float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n\
         float32[] ranges\nfloat32[] intensities",
        &[HEADER, TIME],
    )
}

fn odometry_schema() -> String {
    schema(
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n\
         geometry_msgs/TwistWithCovariance twist",
        &[
            HEADER,
            TIME,
            (
                "geometry_msgs/PoseWithCovariance",
                "geometry_msgs/Pose pose\nfloat64[36] covariance",
            ),
            POSE,
            POINT,
            QUATERNION,
            (
                "geometry_msgs/TwistWithCovariance",
                "geometry_msgs/Twist twist\nfloat64[36] covariance",
            ),
            ("geometry_msgs/Twist", TWIST_DEF),
            VECTOR3,
        ],
    )
}

fn twist_schema() -> String {
    schema(TWIST_DEF, &[VECTOR3])
}

fn tf_schema() -> String {
    schema(
        "geometry_msgs/TransformStamped[] transforms",
        &[
            (
                "geometry_msgs/TransformStamped",
                "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform",
            ),
            HEADER,
            TIME,
            (
                "geometry_msgs/Transform",
                "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation",
            ),
            VECTOR3,
            QUATERNION,
        ],
    )
}

fn occupancy_grid_schema() -> String {
    schema(
        "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data",
        &[
            HEADER,
            TIME,
            (
                "nav_msgs/MapMetaData",
                "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\n\
                 uint32 height\ngeometry_msgs/Pose origin",
            ),
            POSE,
            POINT,
            QUATERNION,
        ],
    )
}

/// A little-endian CDR (XCDR1) message being built: the encapsulation header, then fields
/// aligned to their size counted from the end of the header.
struct Cdr<'a> {
    buf: &'a mut Vec<u8>,
}

impl<'a> Cdr<'a> {
    fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.clear();
        buf.extend_from_slice(&[0, 1, 0, 0]);
        Self { buf }
    }

    fn align(&mut self, n: usize) {
        while !(self.buf.len() - 4).is_multiple_of(n) {
            self.buf.push(0);
        }
    }

    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn len(&mut self, n: usize) -> io::Result<()> {
        let n = u32::try_from(n).map_err(|_| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("a sequence of {n} elements is too long for CDR"),
            )
        })?;
        self.u32(n);
        Ok(())
    }

    fn string(&mut self, s: &str) -> io::Result<()> {
        self.len(s.len() + 1)?;
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        Ok(())
    }

    /// std_msgs/Header at `ns` nanoseconds (not negative: run clocks start at 0).
    fn header(&mut self, ns: u64, frame: &str) -> io::Result<()> {
        self.time(ns);
        self.string(frame)
    }

    fn time(&mut self, ns: u64) {
        let sec = i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX);
        self.i32(sec);
        self.u32((ns % 1_000_000_000) as u32);
    }

    fn vector3(&mut self, x: f64, y: f64, z: f64) {
        self.f64(x);
        self.f64(y);
        self.f64(z);
    }

    fn quaternion(&mut self, q: Quaternion) {
        self.f64(q.x);
        self.f64(q.y);
        self.f64(q.z);
        self.f64(q.w);
    }

    fn zeros(&mut self, n: usize) {
        for _ in 0..n {
            self.f64(0.0);
        }
    }
}

/// The rotation by `yaw` about the vertical.
pub fn quaternion_of_yaw(yaw: f64) -> Quaternion {
    let (s, c) = (yaw / 2.0).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

struct Channels {
    scan: u16,
    odom: u16,
    tf: u16,
    cmd: u16,
    tick: u16,
}

/// Writes a run as MCAP, one tick at a time; [`McapTraceWriter::finish`] writes the summary
/// (an MCAP cut short before it can still be read up to its last complete chunk).
pub struct McapTraceWriter<W: Write + Seek> {
    mcap: Writer<W>,
    channels: Channels,
    /// The record and JSON buffers, reused.
    buf: Vec<u8>,
    json: Vec<u8>,
    sequence: u32,
}

/// The ROS frame of the world and of the robot.
pub const WORLD_FRAME: &str = "map";
pub const ROBOT_FRAME: &str = "base_link";

fn mcap_error(e: mcap::McapError) -> io::Error {
    match e {
        mcap::McapError::Io(e) => e,
        other => io::Error::other(format!("mcap: {other}")),
    }
}

/// Seconds to nanoseconds on a clock from 0 (a negative or non-finite time is 0).
fn nanos(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

impl<W: Write> McapTraceWriter<NoSeek<W>> {
    /// A writer onto a stream that cannot seek (a pipe, or a file written through a
    /// temporary): the summary is kept in memory until [`McapTraceWriter::finish`].
    pub fn streaming(out: W, map: Option<&OccupancyMap>) -> io::Result<Self> {
        Self::with_options(NoSeek::new(out), map, true)
    }
}

impl<W: Write + Seek> McapTraceWriter<W> {
    /// A writer onto a seekable file.
    pub fn new(out: W, map: Option<&OccupancyMap>) -> io::Result<Self> {
        Self::with_options(out, map, false)
    }

    fn with_options(out: W, map: Option<&OccupancyMap>, no_seek: bool) -> io::Result<Self> {
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .profile("ros2")
            .library(concat!("trp ", env!("CARGO_PKG_VERSION")))
            .disable_seeking(no_seek);
        let mut mcap = options.create(out).map_err(mcap_error)?;
        let none = BTreeMap::new();
        let channel = |mcap: &mut Writer<W>, topic: &str, ty: &str, def: &str| {
            let schema = mcap
                .add_schema(ty, "ros2msg", def.as_bytes())
                .map_err(mcap_error)?;
            mcap.add_channel(schema, topic, "cdr", &none)
                .map_err(mcap_error)
        };
        let map_channel = match map {
            Some(_) => Some(channel(
                &mut mcap,
                "/map",
                "nav_msgs/msg/OccupancyGrid",
                &occupancy_grid_schema(),
            )?),
            None => None,
        };
        let scan = channel(
            &mut mcap,
            "/scan",
            "sensor_msgs/msg/LaserScan",
            &laser_scan_schema(),
        )?;
        let odom = channel(
            &mut mcap,
            "/odom",
            "nav_msgs/msg/Odometry",
            &odometry_schema(),
        )?;
        let tf = channel(&mut mcap, "/tf", "tf2_msgs/msg/TFMessage", &tf_schema())?;
        let cmd = channel(
            &mut mcap,
            "/cmd_vel",
            "geometry_msgs/msg/Twist",
            &twist_schema(),
        )?;
        let tick_schema = mcap
            .add_schema(TICK_SCHEMA, "jsonschema", TICK_JSON_SCHEMA.as_bytes())
            .map_err(mcap_error)?;
        let tick = mcap
            .add_channel(tick_schema, TICK_TOPIC, "json", &none)
            .map_err(mcap_error)?;
        let mut w = Self {
            mcap,
            channels: Channels {
                scan,
                odom,
                tf,
                cmd,
                tick,
            },
            buf: Vec::new(),
            json: Vec::new(),
            sequence: 0,
        };
        if let (Some(ch), Some(map)) = (map_channel, map) {
            w.write_map(ch, map)?;
        }
        Ok(w)
    }

    fn emit(&mut self, channel: u16, ns: u64, json: bool) -> io::Result<()> {
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let data = if json { &self.json } else { &self.buf };
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(mcap_error)
    }

    fn write_map(&mut self, channel: u16, map: &OccupancyMap) -> io::Result<()> {
        let expected = u64::from(map.width) * u64::from(map.height);
        if map.cells.len() as u64 != expected {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "occupancy map of {}x{} cells has {} values",
                    map.width,
                    map.height,
                    map.cells.len()
                ),
            ));
        }
        let mut c = Cdr::new(&mut self.buf);
        c.header(0, WORLD_FRAME)?;
        c.time(0);
        c.f32(map.resolution as f32);
        c.u32(map.width);
        c.u32(map.height);
        c.vector3(map.origin.x, map.origin.y, 0.0);
        c.quaternion(Quaternion::default());
        c.len(map.cells.len())?;
        c.buf.extend(map.cells.iter().map(|&v| v as u8));
        self.emit(channel, 0, false)
    }

    /// Write one tick: its record and what was decided in it.
    pub fn write(&mut self, r: &RawRecord, tick: Tick<'_>) -> io::Result<()> {
        let ns = nanos(r.t);
        let q = quaternion_of_yaw(r.pose.theta);
        let s = &r.scan;
        let n = s.ranges.len();
        let angle_max = s.angle_min + s.angle_increment * n.saturating_sub(1) as f64;

        let mut c = Cdr::new(&mut self.buf);
        c.header(ns, ROBOT_FRAME)?;
        c.f32(s.angle_min as f32);
        c.f32(angle_max as f32);
        c.f32(s.angle_increment as f32);
        c.f32(0.0);
        c.f32(0.0);
        c.f32(s.range_min as f32);
        c.f32(s.range_max as f32);
        c.len(n)?;
        for &range in &s.ranges {
            c.f32(range as f32);
        }
        c.len(0)?;
        self.emit(self.channels.scan, ns, false)?;

        let mut c = Cdr::new(&mut self.buf);
        c.header(ns, WORLD_FRAME)?;
        c.string(ROBOT_FRAME)?;
        c.vector3(r.pose.x, r.pose.y, 0.0);
        c.quaternion(q);
        c.zeros(36);
        c.vector3(r.odom.v, 0.0, 0.0);
        c.vector3(0.0, 0.0, r.odom.w);
        c.zeros(36);
        self.emit(self.channels.odom, ns, false)?;

        let mut c = Cdr::new(&mut self.buf);
        c.len(1)?;
        c.header(ns, WORLD_FRAME)?;
        c.string(ROBOT_FRAME)?;
        c.vector3(r.pose.x, r.pose.y, 0.0);
        c.quaternion(q);
        self.emit(self.channels.tf, ns, false)?;

        let mut c = Cdr::new(&mut self.buf);
        c.vector3(tick.command.0, 0.0, 0.0);
        c.vector3(0.0, 0.0, tick.command.1);
        self.emit(self.channels.cmd, ns, false)?;

        self.json.clear();
        serde_json::to_writer(
            &mut self.json,
            &TickJson {
                t: r.t,
                action: r.action,
                chain: tick.chain,
                goal: r.goal,
                sonar: r.sonar.as_deref(),
            },
        )?;
        self.emit(self.channels.tick, ns, true)
    }

    /// Write the summary and the footer; give back the output.
    pub fn finish(mut self) -> io::Result<W> {
        self.mcap.finish().map_err(mcap_error)?;
        Ok(self.mcap.into_inner())
    }
}

/// A raw trace being written: JSON Lines or MCAP, as the output's name asks.
pub enum RawOutput<W: Write> {
    Jsonl(crate::trace::RawTraceWriter<W>),
    Mcap(Box<McapTraceWriter<NoSeek<W>>>),
}

impl<W: Write> RawOutput<W> {
    /// MCAP when `mcap`, else JSON Lines.
    pub fn new(out: W, mcap: bool, map: Option<&OccupancyMap>) -> io::Result<Self> {
        Ok(if mcap {
            Self::Mcap(Box::new(McapTraceWriter::streaming(out, map)?))
        } else {
            Self::Jsonl(crate::trace::RawTraceWriter::new(out))
        })
    }

    /// Write one tick (JSON Lines keeps only the record).
    pub fn write(&mut self, r: &RawRecord, tick: Tick<'_>) -> io::Result<()> {
        match self {
            Self::Jsonl(w) => w.write(r),
            Self::Mcap(w) => w.write(r, tick),
        }
    }

    /// End the trace (MCAP writes its summary) and give back the output.
    pub fn finish(self) -> io::Result<W> {
        match self {
            Self::Jsonl(w) => Ok(w.into_inner()),
            Self::Mcap(w) => Ok(w.finish()?.into_inner()),
        }
    }
}

/// Whether a trace output's name asks for MCAP: it ends in `.mcap` (any case).
pub fn is_mcap_name(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosbag::msgs::{self, Kind, Msg};
    use crate::rosbag::wire::Encoding;
    use trp_runtime::trace::Odom;
    use trp_runtime::{Pose, Scan};

    fn record(t: f64) -> RawRecord {
        RawRecord {
            t,
            pose: Pose {
                x: 1.25,
                y: -2.5,
                theta: 2.0,
            },
            odom: Odom { v: 0.3, w: -0.1 },
            scan: Scan {
                angle_min: -1.5,
                angle_increment: 0.5,
                range_min: 0.02,
                range_max: 8.0,
                ranges: vec![1.0, 2.5, 8.0, 0.75, 3.0, 4.0, 0.5],
            },
            sonar: Some(vec![0.5, 1.5]),
            goal: Some(Point { x: 3.0, y: 4.0 }),
            action: Some(Action::TurnLeft),
        }
    }

    fn write(ticks: usize) -> Vec<u8> {
        let map = OccupancyMap {
            resolution: 0.5,
            origin: Point { x: -1.0, y: -2.0 },
            width: 3,
            height: 2,
            cells: vec![0, 100, 0, -1, 0, 100],
        };
        let chain = [FiredRule {
            trp: "wander".into(),
            rule: 2,
        }];
        let mut w = McapTraceWriter::new(io::Cursor::new(Vec::new()), Some(&map)).unwrap();
        for k in 0..ticks {
            let tick = Tick {
                command: (0.0, 0.5),
                chain: &chain,
            };
            w.write(&record(k as f64 / 10.0), tick).unwrap();
        }
        w.finish().unwrap().into_inner()
    }

    /// Every message written decodes with trp's own reader to what was written (float32 for
    /// the LaserScan's fields, as the message defines them).
    #[test]
    fn what_is_written_reads_back() {
        let bytes = write(3);
        let mut seen = BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            let schema = m.channel.schema.as_ref().unwrap();
            *seen.entry(m.channel.topic.clone()).or_insert(0) += 1;
            if m.channel.topic == "/map" {
                let text = std::str::from_utf8(&schema.data).unwrap();
                assert!(text.contains("MSG: nav_msgs/MapMetaData"));
                // header 4 + stamp 8 + frame "map" 8 + load time 8 + res 4 + w 4 + h 4,
                // pose 56 (8-aligned), data length 4 and 6 cells.
                assert_eq!(&m.data[m.data.len() - 6..], &[0, 100, 0, 255, 0, 100]);
                continue;
            }
            let kind = Kind::of_type(&schema.name).unwrap();
            let enc = if m.channel.message_encoding == "json" {
                Encoding::Json
            } else {
                Encoding::Cdr
            };
            let r = record(m.log_time as f64 / 1e9);
            match msgs::decode(kind, &m.data, enc).unwrap() {
                Msg::LaserScan(s) => {
                    assert_eq!(s.header.frame_id, ROBOT_FRAME);
                    assert_eq!(s.header.stamp as u64, m.log_time);
                    assert_eq!(s.angle_min, -1.5);
                    assert_eq!(s.angle_max, 1.5);
                    let want: Vec<f32> = r.scan.ranges.iter().map(|&x| x as f32).collect();
                    assert_eq!(s.ranges, want);
                }
                Msg::Odometry(o) => {
                    assert_eq!(o.child_frame_id, ROBOT_FRAME);
                    assert_eq!((o.position.x, o.position.y), (1.25, -2.5));
                    assert!((o.orientation.yaw() - 2.0).abs() < 1e-12);
                    assert_eq!((o.twist.linear.x, o.twist.angular.z), (0.3, -0.1));
                }
                Msg::Tf(t) => {
                    assert_eq!(t.len(), 1);
                    assert_eq!(t[0].header.frame_id, WORLD_FRAME);
                    assert_eq!(t[0].translation.x, 1.25);
                }
                Msg::Twist(t) => assert_eq!((t.linear.x, t.angular.z), (0.0, 0.5)),
                Msg::Tick(k) => {
                    assert_eq!(k.action, Some(Action::TurnLeft));
                    assert_eq!(k.goal, Some(Point { x: 3.0, y: 4.0 }));
                    assert_eq!(k.sonar, Some(vec![0.5, 1.5]));
                }
                other => panic!("unexpected {other:?}"),
            }
        }
        let counts: Vec<(&str, i32)> = seen.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        assert_eq!(
            counts,
            [
                ("/cmd_vel", 3),
                ("/map", 1),
                ("/odom", 3),
                ("/scan", 3),
                ("/tf", 3),
                ("/trp/tick", 3)
            ]
        );
    }

    /// Chunks are zstd, and the same run gives the same bytes (no wall clock, one thread).
    #[test]
    fn chunks_are_zstd_and_output_is_deterministic() {
        let a = write(50);
        assert_eq!(a, write(50));
        let summary = mcap::Summary::read(&a).unwrap().unwrap();
        assert!(!summary.chunk_indexes.is_empty());
        for c in &summary.chunk_indexes {
            assert_eq!(c.compression, "zstd");
        }
        assert_eq!(summary.stats.unwrap().message_count, 50 * 5 + 1);
    }

    /// A stream that cannot seek gets the same file as a seekable one.
    #[test]
    fn streaming_writes_the_same_file() {
        let mut w = McapTraceWriter::streaming(Vec::new(), None).unwrap();
        let mut s = McapTraceWriter::new(io::Cursor::new(Vec::new()), None).unwrap();
        for k in 0..5 {
            let tick = Tick {
                command: (0.3, 0.0),
                chain: &[],
            };
            w.write(&record(k as f64), tick).unwrap();
            s.write(&record(k as f64), tick).unwrap();
        }
        let streamed = w.finish().unwrap().into_inner();
        let seeked = s.finish().unwrap().into_inner();
        assert!(mcap::MessageStream::new(&streamed).unwrap().count() == 25);
        assert_eq!(
            mcap::Summary::read(&streamed).unwrap().unwrap().stats,
            mcap::Summary::read(&seeked).unwrap().unwrap().stats
        );
    }
}
