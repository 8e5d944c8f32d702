//! The vector world file format (YAML, parsed with `serde_norway`): what a user writes. Every
//! struct here mirrors a section of the format documented in `book/src/reference/worlds.md`;
//! unknown fields are rejected so a typo is an error, not a silently ignored line.
//! [`crate::world::World::load`] turns a parsed file into a world.

use serde::Deserialize;
use std::path::PathBuf;

/// `[x, y]` in metres.
pub type XY = [f64; 2];

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    #[serde(default)]
    pub name: Option<String>,
    /// A ROS map_server YAML underneath the vector objects, relative to the world file.
    #[serde(default)]
    pub map: Option<PathBuf>,
    /// The area used for random starts and goals and for drawing; defaults to the map's extent
    /// or the bounding box of all walls.
    #[serde(default)]
    pub bounds: Option<Rect>,
    #[serde(default)]
    pub walls: Vec<Wall>,
    #[serde(default)]
    pub boxes: Vec<BoxObstacle>,
    #[serde(default)]
    pub polygons: Vec<Polygon>,
    #[serde(default)]
    pub regions: Vec<RegionSpec>,
    #[serde(default)]
    pub movers: Vec<MoverFile>,
    #[serde(default)]
    pub leader: Option<MoverFile>,
    #[serde(default)]
    pub robot: Option<RobotFile>,
    #[serde(default)]
    pub goal: Option<XY>,
    #[serde(default)]
    pub laser: LaserFile,
    #[serde(default)]
    pub sonar: SonarFile,
    #[serde(default)]
    pub odometry: OdometryFile,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    pub min: XY,
    pub max: XY,
}

/// A wall from `from` to `to`, optionally with door gaps.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    pub from: XY,
    pub to: XY,
    #[serde(default)]
    pub doors: Vec<Door>,
}

/// A gap of `width` metres centred `at` metres from the wall's `from` end.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Door {
    pub at: f64,
    pub width: f64,
}

/// A rectangle of `size` `[w, h]` centred at `center`, rotated by `angle_deg`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxObstacle {
    pub center: XY,
    pub size: XY,
    #[serde(default)]
    pub angle_deg: f64,
}

/// A closed polygon (the last point joins the first).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polygon {
    pub points: Vec<XY>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionKind {
    /// Where random starts are drawn (all free space when the world has none).
    Start,
    /// Where random goals are drawn.
    Goal,
    /// A narrow dead end; `heading_deg` points into it.
    Trap,
    /// Open space where turning towards a goal is safe.
    Safe,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    pub name: String,
    pub kind: RegionKind,
    pub min: XY,
    pub max: XY,
    /// For traps: the direction from the mouth into the dead end, degrees.
    #[serde(default)]
    pub heading_deg: Option<f64>,
}

/// A moving disc: walks `path` (looping back to the start when `loop`, else turning back at
/// the end) or, with `random_walk`, walks to random points of an area like a person.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoverFile {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default = "default_mover_radius")]
    pub radius: f64,
    #[serde(default = "default_mover_speed")]
    pub speed: f64,
    #[serde(default)]
    pub path: Vec<XY>,
    #[serde(default, rename = "loop")]
    pub looped: bool,
    #[serde(default)]
    pub random_walk: Option<Rect>,
}

fn default_mover_radius() -> f64 {
    0.25
}
fn default_mover_speed() -> f64 {
    0.4
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// `[x, y, theta_deg]`.
    #[serde(default)]
    pub start: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LaserFile {
    pub beams: usize,
    pub fov_deg: f64,
    pub range_min: f64,
    pub max_range: f64,
    pub noise_sigma: f64,
}

impl Default for LaserFile {
    /// SICK LMS200 as Player/Stage models it.
    fn default() -> Self {
        LaserFile {
            beams: 361,
            fov_deg: 180.0,
            range_min: 0.02,
            max_range: 8.0,
            noise_sigma: 0.01,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SonarFile {
    /// Sonars spread evenly over the back half, from the left side (+90 deg) round to the right.
    pub count: usize,
    pub max_range: f64,
    pub noise_sigma: f64,
    /// `rear` holds when a sonar less than 45 deg from straight back reads less than this from the
    /// robot's surface, metres.
    pub rear_threshold: f64,
}

impl Default for SonarFile {
    fn default() -> Self {
        SonarFile {
            count: 5,
            max_range: 5.0,
            noise_sigma: 0.02,
            rear_threshold: 0.3,
        }
    }
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OdometryFile {
    /// Relative standard deviation of the reported speeds (0 = exact).
    pub noise: f64,
}
