//! The message types trp reads from bags, and their decoders over either wire format:
//! sensor_msgs/LaserScan, nav_msgs/Odometry, geometry_msgs/Twist and TwistStamped,
//! tf2_msgs/TFMessage (ROS 1's tf/tfMessage has the same layout). Other types are skipped by
//! name and counted by the callers.

use super::wire::{Encoding, Reader, WireError, WireResult};

/// The kinds of message decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    LaserScan,
    Odometry,
    Twist,
    TwistStamped,
    Tf,
    /// trp's own tick channel (JSON) in the MCAP files it writes.
    Tick,
}

impl Kind {
    /// The kind of a message type name, in ROS 2 (`pkg/msg/Type`) or ROS 1 (`pkg/Type`) form;
    /// `None` for types trp does not read.
    pub fn of_type(name: &str) -> Option<Self> {
        let short = name.replacen("/msg/", "/", 1);
        Some(match short.as_str() {
            "sensor_msgs/LaserScan" => Self::LaserScan,
            "nav_msgs/Odometry" => Self::Odometry,
            "geometry_msgs/Twist" => Self::Twist,
            "geometry_msgs/TwistStamped" => Self::TwistStamped,
            "tf2_msgs/TFMessage" | "tf/tfMessage" => Self::Tf,
            super::write::TICK_SCHEMA => Self::Tick,
            _ => return None,
        })
    }
}

/// std_msgs/Header without the ROS 1 sequence number.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// Nanoseconds since the epoch (may be negative for a bad clock).
    pub stamp: i64,
    pub frame_id: String,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct LaserScan {
    pub header: Header,
    pub angle_min: f32,
    pub angle_max: f32,
    pub angle_increment: f32,
    pub time_increment: f32,
    pub scan_time: f32,
    pub range_min: f32,
    pub range_max: f32,
    pub ranges: Vec<f32>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Quaternion {
    /// The rotation of a (not necessarily unit) quaternion as a 3x3 matrix, rows.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        let n = (self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w).sqrt();
        let (x, y, z, w) = if n > 0.0 && n.is_finite() {
            (self.x / n, self.y / n, self.z / n, self.w / n)
        } else {
            (0.0, 0.0, 0.0, 1.0)
        };
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - z * w),
                2.0 * (x * z + y * w),
            ],
            [
                2.0 * (x * y + z * w),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - x * w),
            ],
            [
                2.0 * (x * z - y * w),
                2.0 * (y * z + x * w),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// The heading (rotation about z) of a planar robot.
    pub fn yaw(&self) -> f64 {
        (2.0 * (self.w * self.z + self.x * self.y))
            .atan2(1.0 - 2.0 * (self.y * self.y + self.z * self.z))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub position: Vector3,
    pub orientation: Quaternion,
    pub twist: Twist,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Transform {
    pub header: Header,
    pub child_frame_id: String,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// A decoded message.
#[derive(Debug, Clone, PartialEq)]
pub enum Msg {
    LaserScan(LaserScan),
    Odometry(Odometry),
    Twist(Twist),
    TwistStamped(Header, Twist),
    Tf(Vec<Transform>),
    Tick(TickMsg),
}

/// A tick of trp's JSON channel, as read back: what a raw record needs beyond the ROS
/// messages (the decided action, the goal, the sonar ranges).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct TickMsg {
    pub action: Option<trp_runtime::Action>,
    #[serde(default)]
    pub goal: Option<trp_runtime::Point>,
    #[serde(default)]
    pub sonar: Option<Vec<f64>>,
}

/// Decode one message of `kind`. Trailing bytes are allowed (a newer message revision may add
/// fields at the end).
pub fn decode(kind: Kind, data: &[u8], encoding: Encoding) -> WireResult<Msg> {
    if kind == Kind::Tick {
        return decode_tick(data, encoding);
    }
    let mut r = Reader::new(data, encoding)?;
    Ok(match kind {
        Kind::LaserScan => {
            let mut scan = LaserScan::default();
            decode_scan_into(&mut r, &mut scan)?;
            Msg::LaserScan(scan)
        }
        Kind::Odometry => Msg::Odometry(odometry(&mut r)?),
        Kind::Twist => Msg::Twist(twist(&mut r, ["linear", "angular"])?),
        Kind::TwistStamped => {
            let h = header(&mut r)?;
            Msg::TwistStamped(h, twist(&mut r, ["twist.linear", "twist.angular"])?)
        }
        Kind::Tick => return decode_tick(data, encoding),
        Kind::Tf => {
            // Each TransformStamped takes at least 60 bytes (ROS 1) or more (CDR).
            let n = r.seq_len("transforms", 60)?;
            let mut out = Vec::with_capacity(n);
            for _ in 0..n {
                let header = header(&mut r)?;
                let child_frame_id = r.string("transforms[].child_frame_id")?;
                let translation = vector3(&mut r, "transforms[].transform.translation")?;
                let rotation = quaternion(&mut r, "transforms[].transform.rotation")?;
                out.push(Transform {
                    header,
                    child_frame_id,
                    translation,
                    rotation,
                });
            }
            Msg::Tf(out)
        }
    })
}

fn decode_tick(data: &[u8], encoding: Encoding) -> WireResult<Msg> {
    if encoding != Encoding::Json {
        return Err(WireError {
            field: "(encoding)".to_string(),
            message: "trp/Tick messages are JSON".to_string(),
        });
    }
    serde_json::from_slice(data)
        .map(Msg::Tick)
        .map_err(|e| WireError {
            field: "(json)".to_string(),
            message: e.to_string(),
        })
}

/// Decode a LaserScan into `scan`, reusing its range buffer.
pub fn decode_scan(data: &[u8], encoding: Encoding, scan: &mut LaserScan) -> WireResult<()> {
    let mut r = Reader::new(data, encoding)?;
    decode_scan_into(&mut r, scan)
}

fn decode_scan_into(r: &mut Reader<'_>, scan: &mut LaserScan) -> WireResult<()> {
    scan.header = header(r)?;
    scan.angle_min = r.f32("angle_min")?;
    scan.angle_max = r.f32("angle_max")?;
    scan.angle_increment = r.f32("angle_increment")?;
    scan.time_increment = r.f32("time_increment")?;
    scan.scan_time = r.f32("scan_time")?;
    scan.range_min = r.f32("range_min")?;
    scan.range_max = r.f32("range_max")?;
    r.f32_seq_into("ranges", &mut scan.ranges)?;
    r.skip_seq("intensities", 4)
}

fn header(r: &mut Reader<'_>) -> WireResult<Header> {
    let (sec, nsec) = if r.is_ros1() {
        r.u32("header.seq")?;
        (
            i64::from(r.u32("header.stamp.secs")?),
            r.u32("header.stamp.nsecs")?,
        )
    } else {
        (
            i64::from(r.i32("header.stamp.sec")?),
            r.u32("header.stamp.nanosec")?,
        )
    };
    let frame_id = r.string("header.frame_id")?;
    Ok(Header {
        stamp: sec * 1_000_000_000 + i64::from(nsec),
        frame_id,
    })
}

fn vector3(r: &mut Reader<'_>, field: &str) -> WireResult<Vector3> {
    Ok(Vector3 {
        x: r.f64(field)?,
        y: r.f64(field)?,
        z: r.f64(field)?,
    })
}

fn quaternion(r: &mut Reader<'_>, field: &str) -> WireResult<Quaternion> {
    Ok(Quaternion {
        x: r.f64(field)?,
        y: r.f64(field)?,
        z: r.f64(field)?,
        w: r.f64(field)?,
    })
}

/// A Twist, its two fields named `fields` in errors (`linear`, `angular` with the path of the
/// enclosing message: static, so decoding allocates nothing for the names).
fn twist(r: &mut Reader<'_>, fields: [&str; 2]) -> WireResult<Twist> {
    Ok(Twist {
        linear: vector3(r, fields[0])?,
        angular: vector3(r, fields[1])?,
    })
}

fn odometry(r: &mut Reader<'_>) -> WireResult<Odometry> {
    let header = header(r)?;
    let child_frame_id = r.string("child_frame_id")?;
    let position = vector3(r, "pose.pose.position")?;
    let orientation = quaternion(r, "pose.pose.orientation")?;
    r.skip_f64s("pose.covariance", 36)?;
    let twist = twist(r, ["twist.twist.linear", "twist.twist.angular"])?;
    r.skip_f64s("twist.covariance", 36)?;
    Ok(Odometry {
        header,
        child_frame_id,
        position,
        orientation,
        twist,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names_of_both_ros_versions() {
        assert_eq!(
            Kind::of_type("sensor_msgs/msg/LaserScan"),
            Some(Kind::LaserScan)
        );
        assert_eq!(
            Kind::of_type("sensor_msgs/LaserScan"),
            Some(Kind::LaserScan)
        );
        assert_eq!(Kind::of_type("tf/tfMessage"), Some(Kind::Tf));
        assert_eq!(Kind::of_type("neato2_interfaces/msg/Bump"), None);
    }

    proptest::proptest! {
        /// Any bytes, as any kind in either encoding, decode or give an error; never a panic.
        #[test]
        fn arbitrary_bytes_never_panic(data in proptest::collection::vec(proptest::num::u8::ANY, 0..600), k in 0usize..5, ros1 in proptest::bool::ANY) {
            let kind = [Kind::LaserScan, Kind::Odometry, Kind::Twist, Kind::TwistStamped, Kind::Tf][k];
            let enc = if ros1 { Encoding::Ros1 } else { Encoding::Cdr };
            let _ = decode(kind, &data, enc);
        }
    }

    #[test]
    fn quaternion_yaw_and_matrix_agree() {
        let half = 0.3f64;
        let q = Quaternion {
            x: 0.0,
            y: 0.0,
            z: half.sin(),
            w: half.cos(),
        };
        assert!((q.yaw() - 0.6).abs() < 1e-12);
        let m = q.matrix();
        assert!((m[1][0].atan2(m[0][0]) - 0.6).abs() < 1e-12);
    }
}
