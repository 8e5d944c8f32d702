//! A loaded world: static geometry (an occupancy grid, wall segments in a BVH, or both), named
//! regions, the moving obstacles and the leader as specified, and the sensor parameters.
//! Everything here is immutable during an episode; what moves lives in [`crate::sim::Sim`].

use crate::bvh::Bvh;
use crate::error::{invalid, Result, SimError};
use crate::geometry::{pt, Aabb, Segment};
use crate::grid::{field_name, parse_message, Grid};
use crate::world_file::{LaserFile, MoverFile, OdometryFile, RegionKind, SonarFile, WorldFile, XY};
use std::path::{Path, PathBuf};
use trp_runtime::{Point, Pose};

/// A named axis-aligned region of the world.
#[derive(Debug, Clone)]
pub struct Region {
    pub name: String,
    pub kind: RegionKind,
    pub area: Aabb,
    /// Traps: direction into the dead end, radians.
    pub heading: Option<f64>,
}

/// How a moving obstacle moves.
#[derive(Debug, Clone)]
pub enum Motion {
    Path { points: Vec<Point>, looped: bool },
    RandomWalk { area: Aabb },
}

#[derive(Debug, Clone)]
pub struct MoverSpec {
    pub name: String,
    pub radius: f64,
    pub speed: f64,
    pub start: Point,
    pub motion: Motion,
}

pub type LaserParams = LaserFile;
pub type SonarParams = SonarFile;
pub type OdometryParams = OdometryFile;

/// A closed obstacle, a box or a polygon: its inside is solid, not free space (the walls
/// alone would leave a hollow room inside it).
#[derive(Debug, Clone)]
pub struct Solid {
    /// Where it comes from in the world file: `boxes[2]`, `polygons[0]`.
    pub name: String,
    pub points: Vec<Point>,
    pub bounds: Aabb,
}

impl Solid {
    fn new(name: String, points: Vec<Point>) -> Solid {
        let bounds = points
            .iter()
            .fold(Aabb::EMPTY, |acc, &p| acc.union(&Aabb { min: p, max: p }));
        Solid {
            name,
            points,
            bounds,
        }
    }

    /// Whether `p` lies inside (the even-odd rule).
    pub fn contains(&self, p: Point) -> bool {
        if !self.bounds.contains(p) {
            return false;
        }
        let n = self.points.len();
        let mut inside = false;
        for i in 0..n {
            let (a, b) = (self.points[i], self.points[(i + n - 1) % n]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
                inside = !inside;
            }
        }
        inside
    }
}

#[derive(Debug, Clone)]
pub struct World {
    pub name: String,
    /// The file it was loaded from.
    pub source: PathBuf,
    pub grid: Option<Grid>,
    pub walls: Bvh,
    /// The boxes and polygons, whose insides are solid.
    pub solids: Vec<Solid>,
    pub bounds: Aabb,
    pub regions: Vec<Region>,
    pub movers: Vec<MoverSpec>,
    pub leader: Option<MoverSpec>,
    pub robot_start: Option<Pose>,
    pub goal: Option<Point>,
    pub laser: LaserParams,
    pub sonar: SonarParams,
    pub odometry: OdometryParams,
}

impl World {
    /// Load a vector world file or a ROS map_server YAML (told apart by its `image` key).
    /// Only regular files of at most [`MAX_WORLD_BYTES`] are read (not pipes or devices).
    pub fn load(path: &Path) -> Result<World> {
        let text = read_text(path)?;
        Self::from_text(path, &text)
    }

    /// Load a world from its text; `path` names it in errors and locates the files it refers
    /// to (a map_server YAML's image, a vector world's `map`).
    pub fn from_text(path: &Path, text: &str) -> Result<World> {
        check_nesting(path, text)?;
        let value: serde_norway::Value =
            serde_norway::from_str(text).map_err(|e| SimError::Parse {
                path: path.to_path_buf(),
                field: "(file)".into(),
                message: e.to_string(),
            })?;
        if value.get("image").is_some() {
            let grid = Grid::load(path)?;
            return Ok(World::from_grid(path, grid));
        }
        // A map_server YAML that lost its `image:` line: say that, not that its other keys
        // are unknown to a vector world.
        if let Some(key) = ["resolution", "occupied_thresh", "free_thresh", "negate"]
            .into_iter()
            .find(|k| value.get(k).is_some())
        {
            return Err(invalid(
                path,
                "image",
                format!(
                    "missing: this looks like a map_server map YAML (it has `{key}:`), which \
                     needs `image:`, the map picture's file name"
                ),
            ));
        }
        let de = serde_norway::Deserializer::from_str(text);
        let file: WorldFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = field_name(e.path());
            SimError::Parse {
                path: path.to_path_buf(),
                message: parse_message(&field, e.inner().to_string()),
                field,
            }
        })?;
        World::from_file(path, &file)
    }

    /// A world that is just a map, with default sensors.
    pub fn from_grid(path: &Path, grid: Grid) -> World {
        let (min, max) = grid.extent();
        World {
            name: stem(path),
            source: path.to_path_buf(),
            grid: Some(grid),
            walls: Bvh::default(),
            solids: Vec::new(),
            bounds: Aabb { min, max },
            regions: Vec::new(),
            movers: Vec::new(),
            leader: None,
            robot_start: None,
            goal: None,
            laser: LaserParams::default(),
            sonar: SonarParams::default(),
            odometry: OdometryParams::default(),
        }
    }

    /// Build a world from a parsed file; `path` locates relative paths and names errors.
    pub fn from_file(path: &Path, file: &WorldFile) -> Result<World> {
        let p = |field: String, xy: XY| -> Result<Point> {
            if xy.iter().all(|&v| sane(v)) {
                Ok(pt(xy[0], xy[1]))
            } else {
                Err(invalid(path, field, COORDINATES))
            }
        };
        let positive = |field: String, v: f64| -> Result<f64> {
            if v.is_finite() && v > 0.0 && v <= MAX_COORD {
                Ok(v)
            } else {
                Err(invalid(
                    path,
                    field,
                    format!("must be a positive number of at most {MAX_COORD:e} m"),
                ))
            }
        };
        let grid = match &file.map {
            Some(map) => Some(Grid::load(
                &path.parent().unwrap_or(Path::new(".")).join(map),
            )?),
            None => None,
        };
        let mut segments = Vec::new();
        let mut solids = Vec::new();
        for (k, wall) in file.walls.iter().enumerate() {
            let a = p(format!("walls[{k}].from"), wall.from)?;
            let b = p(format!("walls[{k}].to"), wall.to)?;
            segments.extend(wall_with_doors(path, k, a, b, &wall.doors)?);
        }
        for (k, bx) in file.boxes.iter().enumerate() {
            let c = p(format!("boxes[{k}].center"), bx.center)?;
            let w = positive(format!("boxes[{k}].size"), bx.size[0])?;
            let h = positive(format!("boxes[{k}].size"), bx.size[1])?;
            if !bx.angle_deg.is_finite() {
                return Err(invalid(
                    path,
                    format!("boxes[{k}].angle_deg"),
                    "must be a finite number",
                ));
            }
            let (s, co) = bx.angle_deg.to_radians().sin_cos();
            let corner = |dx: f64, dy: f64| pt(c.x + dx * co - dy * s, c.y + dx * s + dy * co);
            let pts = [
                corner(-w / 2., -h / 2.),
                corner(w / 2., -h / 2.),
                corner(w / 2., h / 2.),
                corner(-w / 2., h / 2.),
            ];
            segments.extend(closed(&pts));
            solids.push(Solid::new(format!("boxes[{k}]"), pts.to_vec()));
        }
        for (k, poly) in file.polygons.iter().enumerate() {
            if poly.points.len() < 3 {
                return Err(invalid(
                    path,
                    format!("polygons[{k}].points"),
                    "needs at least 3 points",
                ));
            }
            let pts = poly
                .points
                .iter()
                .enumerate()
                .map(|(i, &xy)| p(format!("polygons[{k}].points[{i}]"), xy))
                .collect::<Result<Vec<_>>>()?;
            segments.extend(closed(&pts));
            solids.push(Solid::new(format!("polygons[{k}]"), pts));
        }
        let mut regions = Vec::new();
        for (k, r) in file.regions.iter().enumerate() {
            let area = rect(path, &format!("regions[{k}]"), r.min, r.max)?;
            if r.heading_deg.is_some_and(|h| !h.is_finite()) {
                return Err(invalid(
                    path,
                    format!("regions[{k}].heading_deg"),
                    "must be a finite number",
                ));
            }
            if r.kind == RegionKind::Trap && r.heading_deg.is_none() {
                return Err(invalid(
                    path,
                    format!("regions[{k}].heading_deg"),
                    "a trap needs the direction into it",
                ));
            }
            regions.push(Region {
                name: r.name.clone(),
                kind: r.kind,
                area,
                heading: r.heading_deg.map(f64::to_radians),
            });
        }
        let movers = file
            .movers
            .iter()
            .enumerate()
            .map(|(k, m)| mover(path, &format!("movers[{k}]"), k, m))
            .collect::<Result<Vec<_>>>()?;
        let leader = match &file.leader {
            Some(m) => {
                let spec = mover(path, "leader", 0, m)?;
                if !matches!(spec.motion, Motion::Path { .. }) {
                    return Err(invalid(path, "leader.path", "the leader walks a path"));
                }
                Some(spec)
            }
            None => None,
        };
        let robot_start = match file.robot.as_ref().and_then(|r| r.start) {
            Some([x, y, deg]) if sane(x) && sane(y) && sane(deg) => Some(Pose {
                x,
                y,
                theta: trp_runtime::nav::normalize_angle(deg.to_radians()),
            }),
            Some(_) => {
                return Err(invalid(
                    path,
                    "robot.start",
                    format!(
                        "must be [x, y, theta_deg] of finite numbers, all within ±{MAX_COORD:e}"
                    ),
                ))
            }
            None => None,
        };
        let goal = file.goal.map(|g| p("goal".into(), g)).transpose()?;
        let laser = file.laser.clone();
        if laser.beams < 2 || laser.beams > 10_000 {
            return Err(invalid(path, "laser.beams", "must be between 2 and 10000"));
        }
        positive("laser.max_range".into(), laser.max_range)?;
        if !(laser.fov_deg.is_finite() && laser.fov_deg > 0.0 && laser.fov_deg <= 360.0) {
            return Err(invalid(
                path,
                "laser.fov_deg",
                format!(
                    "is {} degrees; the field of view must be more than 0 and at most 360 degrees",
                    laser.fov_deg
                ),
            ));
        }
        // Noise beyond these would only turn readings into infinities.
        for (field, v, max) in [
            ("laser.noise_sigma", laser.noise_sigma, 100.0),
            ("laser.range_min", laser.range_min, MAX_COORD),
            ("sonar.noise_sigma", file.sonar.noise_sigma, 100.0),
            ("odometry.noise", file.odometry.noise, 100.0),
            ("sonar.rear_threshold", file.sonar.rear_threshold, MAX_COORD),
        ] {
            if !(v.is_finite() && v >= 0.0 && v <= max) {
                return Err(invalid(
                    path,
                    field,
                    format!("must be a non-negative number of at most {max:e}"),
                ));
            }
        }
        positive("sonar.max_range".into(), file.sonar.max_range)?;
        if file.sonar.count > 64 {
            return Err(invalid(path, "sonar.count", "at most 64 sonars"));
        }
        let bounds = match (&file.bounds, &grid) {
            (Some(b), _) => rect(path, "bounds", b.min, b.max)?,
            (None, Some(g)) => {
                let (min, max) = g.extent();
                Aabb { min, max }
            }
            (None, None) => segments
                .iter()
                .fold(Aabb::EMPTY, |acc, s| acc.union(&s.bounds())),
        };
        if bounds.is_empty() || bounds.width() <= 0.0 || bounds.height() <= 0.0 {
            return Err(invalid(
                path,
                "bounds",
                "the world is empty: give walls, a map or bounds",
            ));
        }
        let mut world = World {
            name: file.name.clone().unwrap_or_else(|| stem(path)),
            source: path.to_path_buf(),
            grid,
            walls: Bvh::new(segments),
            solids,
            bounds,
            regions,
            movers,
            leader,
            robot_start,
            goal,
            laser,
            sonar: file.sonar.clone(),
            odometry: file.odometry.clone(),
        };
        world.place_random_walkers(path)?;
        Ok(world)
    }

    /// Each `random_walk` mover needs free room in its area: an area inside a solid box (or
    /// all walls and map) is an error naming the mover. Its start is the free place nearest
    /// the area's centre, so that even a mover that never finds a target is not inside a box.
    fn place_random_walkers(&mut self, path: &Path) -> Result<()> {
        // A fixed lattice: deterministic, and fine enough for any area a person walks in.
        const STEPS: usize = 24;
        let mut movers = std::mem::take(&mut self.movers);
        for (k, m) in movers.iter_mut().enumerate() {
            let Motion::RandomWalk { area } = m.motion else {
                continue;
            };
            let centre = m.start;
            let lattice = (0..=STEPS).flat_map(|i| {
                (0..=STEPS).map(move |j| {
                    pt(
                        area.min.x + area.width() * i as f64 / STEPS as f64,
                        area.min.y + area.height() * j as f64 / STEPS as f64,
                    )
                })
            });
            let nearest = std::iter::once(centre)
                .chain(lattice)
                .filter(|&q| self.place_is_free(q, m.radius))
                .min_by(|a, b| {
                    let da = (a.x - centre.x).hypot(a.y - centre.y);
                    let db = (b.x - centre.x).hypot(b.y - centre.y);
                    da.total_cmp(&db)
                });
            match nearest {
                Some(q) => m.start = q,
                None => {
                    return Err(invalid(
                        path,
                        format!("movers[{k}].random_walk"),
                        format!(
                            "mover `{}` has no free place in its area (from [{}, {}] to [{}, {}]) \
                             for a disc of radius {} m: the area lies inside a solid obstacle \
                             or a wall",
                            m.name, area.min.x, area.min.y, area.max.x, area.max.y, m.radius
                        ),
                    ))
                }
            }
        }
        self.movers = movers;
        Ok(())
    }

    /// The first static obstacle (map cell or wall) along a ray, if nearer than `max`.
    #[inline]
    pub fn cast_static(&self, origin: Point, dir: Point, max: f64) -> Option<f64> {
        let grid_hit = self.grid.as_ref().and_then(|g| g.cast(origin, dir, max));
        let wall_hit = self.walls.cast(origin, dir, grid_hit.unwrap_or(max));
        wall_hit.or(grid_hit)
    }

    /// Whether a disc of `radius` at `p` touches no static obstacle and stays inside the
    /// bounds (beyond them nothing is known, so it counts as blocked).
    pub fn disc_is_free(&self, p: Point, radius: f64) -> bool {
        let inside = p.x - radius >= self.bounds.min.x
            && p.x + radius <= self.bounds.max.x
            && p.y - radius >= self.bounds.min.y
            && p.y + radius <= self.bounds.max.y;
        inside
            && self.grid.as_ref().is_none_or(|g| g.disc_is_free(p, radius))
            && self.walls.distance(p, radius) >= radius
    }

    /// The static obstacle `p` lies in, if any: a box or polygon (named as in the world file),
    /// a blocked map cell, or the outside of the world.
    pub fn obstacle_at(&self, p: Point) -> Option<String> {
        if !self.bounds.contains(p) {
            return Some("outside the world's bounds".into());
        }
        if let Some(s) = self.solids.iter().find(|s| s.contains(p)) {
            return Some(s.name.clone());
        }
        if self.grid.as_ref().is_some_and(|g| g.blocked_at(p)) {
            return Some("a blocked or unknown map cell".into());
        }
        None
    }

    /// [`World::disc_is_free`], and not inside a box or polygon: a place the robot (or a
    /// mover) can be put down.
    pub fn place_is_free(&self, p: Point, radius: f64) -> bool {
        self.disc_is_free(p, radius) && !self.solids.iter().any(|s| s.contains(p))
    }

    /// A lower bound on the distance from `p` to the nearest static obstacle, capped at `limit`.
    pub fn clearance(&self, p: Point, limit: f64) -> f64 {
        let b = &self.bounds;
        let to_bounds = (p.x - b.min.x)
            .min(b.max.x - p.x)
            .min(p.y - b.min.y)
            .min(b.max.y - p.y)
            .max(0.0);
        let mut c = limit.min(to_bounds);
        if let Some(g) = &self.grid {
            c = c.min(g.clearance(p));
        }
        self.walls.distance(p, c)
    }

    pub fn regions_of(&self, kind: RegionKind) -> impl Iterator<Item = &Region> {
        self.regions.iter().filter(move |r| r.kind == kind)
    }
}

/// The largest coordinate (and size) a world may use, metres: far beyond any building, and
/// small enough that 0.1 mm steps still change a coordinate (at 1e17 `x + 0.1 == x`).
pub const MAX_COORD: f64 = 1e6;

const COORDINATES: &str = "coordinates must be finite numbers within ±1e6 m";

/// A finite coordinate within ±[`MAX_COORD`].
pub(crate) fn sane(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_COORD
}

/// The largest world or map YAML file read, bytes (64 MiB; real ones are a few kB).
pub const MAX_WORLD_BYTES: u64 = 64 << 20;

/// Open `path` for reading if it is a regular file of at most `max` bytes: a FIFO, a device
/// or a directory is refused before it is opened (opening a FIFO would block).
pub(crate) fn open_regular(path: &Path, max: u64, what: &str) -> Result<std::fs::File> {
    let io = |cause| SimError::Io {
        path: path.to_path_buf(),
        cause,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    check_regular(path, &meta, max, what)?;
    let file = std::fs::File::open(path).map_err(io)?;
    // Checked again on the open file, in case the path changed in between.
    check_regular(path, &file.metadata().map_err(io)?, max, what)?;
    Ok(file)
}

fn check_regular(path: &Path, meta: &std::fs::Metadata, max: u64, what: &str) -> Result<()> {
    let file_error = |message: String| SimError::File {
        path: path.to_path_buf(),
        message,
    };
    let kind = meta.file_type();
    if !kind.is_file() {
        let name = if kind.is_dir() {
            "a directory"
        } else {
            special_kind(&kind)
        };
        return Err(file_error(format!(
            "is {name}, not a regular file; {what} is read from regular files only"
        )));
    }
    if meta.len() > max {
        return Err(file_error(format!(
            "is {} bytes, more than the {} MiB limit for {what}",
            meta.len(),
            max >> 20
        )));
    }
    Ok(())
}

#[cfg(unix)]
fn special_kind(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_fifo() {
        "a named pipe (FIFO)"
    } else if kind.is_char_device() || kind.is_block_device() {
        "a device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

/// The text of a world or map YAML file: a regular file of at most [`MAX_WORLD_BYTES`], UTF-8.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let file = open_regular(path, MAX_WORLD_BYTES, "a world or map file")?;
    let mut bytes = Vec::new();
    file.take(MAX_WORLD_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|cause| SimError::Io {
            path: path.to_path_buf(),
            cause,
        })?;
    if bytes.len() as u64 > MAX_WORLD_BYTES {
        return Err(SimError::File {
            path: path.to_path_buf(),
            message: format!(
                "is more than the {} MiB limit for a world or map file",
                MAX_WORLD_BYTES >> 20
            ),
        });
    }
    String::from_utf8(bytes).map_err(|e| SimError::File {
        path: path.to_path_buf(),
        message: format!(
            "is not UTF-8 text (byte {}): give a YAML world or map file",
            e.utf8_error().valid_up_to()
        ),
    })
}

/// The deepest nesting of YAML collections accepted; a world file needs five or six levels.
pub const MAX_NESTING: usize = 64;

/// Reject YAML nested deeper than [`MAX_NESTING`] before the parser sees it (the parser
/// takes time quadratic in the depth before it reports its own recursion limit). Counts flow
/// brackets `[` `{` outside quotes and comments, and block levels by indentation and `- `
/// markers; block scalars (`|`, `>`) are skipped.
pub(crate) fn check_nesting(path: &Path, text: &str) -> Result<()> {
    let too_deep = |line: usize| {
        SimError::Parse {
        path: path.to_path_buf(),
        field: "(file)".into(),
        message: format!(
            "line {line}: collections nested more than {MAX_NESTING} levels deep (a world file needs only a few)"
        ),
    }
    };
    let mut flow = 0usize;
    // The open quote (' or ") carried over from an earlier line.
    let mut quote: Option<char> = None;
    // Columns of the open block levels.
    let mut indents: Vec<usize> = Vec::new();
    // A block scalar's header indentation: lines indented more belong to it.
    let mut scalar: Option<usize> = None;
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let indent = line.len() - line.trim_start_matches(' ').len();
        let rest = &line[indent..];
        if let Some(col) = scalar {
            if rest.trim().is_empty() || indent > col {
                continue;
            }
            scalar = None;
        }
        if flow == 0 && quote.is_none() {
            if rest.trim().is_empty() || rest.starts_with('#') {
                continue;
            }
            while indents.last().is_some_and(|&c| c >= indent) {
                indents.pop();
            }
            indents.push(indent);
            // `- - - x`: each marker opens a level.
            let mut r = rest;
            let mut col = indent;
            while let Some(after) = r.strip_prefix("- ").or_else(|| r.strip_prefix("? ")) {
                let skipped = r.len() - after.trim_start_matches(' ').len();
                col += skipped;
                r = &r[skipped..];
                indents.push(col);
            }
            if indents.len() > MAX_NESTING {
                return Err(too_deep(line_no));
            }
        }
        let mut prev = ' ';
        let mut chars = line.char_indices().peekable();
        while let Some((i, c)) = chars.next() {
            match quote {
                Some('"') => {
                    if c == '\\' {
                        chars.next();
                    } else if c == '"' {
                        quote = None;
                    }
                }
                Some(_) => {
                    if c == '\'' {
                        if chars.peek().is_some_and(|&(_, d)| d == '\'') {
                            chars.next();
                        } else {
                            quote = None;
                        }
                    }
                }
                None => match c {
                    '#' if prev.is_whitespace() || i == 0 => break,
                    '\'' | '"' if " \t[{,:-?".contains(prev) || i == 0 => quote = Some(c),
                    '[' | '{' => {
                        flow += 1;
                        if flow + indents.len() > MAX_NESTING {
                            return Err(too_deep(line_no));
                        }
                    }
                    ']' | '}' => flow = flow.saturating_sub(1),
                    _ => {}
                },
            }
            prev = c;
        }
        if flow == 0 && quote.is_none() {
            let end = line.split(" #").next().unwrap_or("").trim_end();
            let header = end.trim_end_matches(|c: char| c.is_ascii_digit() || c == '+' || c == '-');
            if (header.ends_with('|') || header.ends_with('>'))
                && (header.len() == 1 || header[..header.len() - 1].ends_with([' ', ':', '-']))
            {
                scalar = Some(indent);
            }
        }
    }
    Ok(())
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "world".into())
}

fn rect(path: &Path, field: &str, min: XY, max: XY) -> Result<Aabb> {
    if !(min.iter().chain(max.iter()).all(|&v| sane(v)) && min[0] < max[0] && min[1] < max[1]) {
        return Err(invalid(
            path,
            field,
            format!("needs finite min < max in x and y, within ±{MAX_COORD:e} m"),
        ));
    }
    Ok(Aabb {
        min: pt(min[0], min[1]),
        max: pt(max[0], max[1]),
    })
}

fn closed(pts: &[Point]) -> Vec<Segment> {
    (0..pts.len())
        .map(|i| Segment::new(pts[i], pts[(i + 1) % pts.len()]))
        .collect()
}

/// Split a wall at its doors into the solid pieces between them.
fn wall_with_doors(
    path: &Path,
    k: usize,
    a: Point,
    b: Point,
    doors: &[crate::world_file::Door],
) -> Result<Vec<Segment>> {
    let len = crate::geometry::dist(a, b);
    if len == 0.0 {
        return Err(invalid(
            path,
            format!("walls[{k}]"),
            "`from` and `to` are the same point",
        ));
    }
    let mut gaps = Vec::new();
    for (d, door) in doors.iter().enumerate() {
        let (lo, hi) = (door.at - door.width / 2.0, door.at + door.width / 2.0);
        if !(door.width > 0.0 && lo >= 0.0 && hi <= len) {
            return Err(invalid(
                path,
                format!("walls[{k}].doors[{d}]"),
                format!(
                    "the gap must lie within the wall (0 to {len:.2} m) and have a positive width"
                ),
            ));
        }
        gaps.push((lo, hi));
    }
    gaps.sort_by(|x, y| x.0.total_cmp(&y.0));
    let along = |s: f64| pt(a.x + (b.x - a.x) * s / len, a.y + (b.y - a.y) * s / len);
    let mut pieces = Vec::new();
    let mut from = 0.0;
    for (lo, hi) in gaps {
        if lo > from {
            pieces.push(Segment::new(along(from), along(lo)));
        }
        from = from.max(hi);
    }
    if from < len {
        pieces.push(Segment::new(along(from), along(len)));
    }
    Ok(pieces)
}

fn mover(path: &Path, field: &str, k: usize, m: &MoverFile) -> Result<MoverSpec> {
    if !(m.radius.is_finite() && m.radius > 0.0 && m.radius < 5.0) {
        return Err(invalid(
            path,
            format!("{field}.radius"),
            format!(
                "is {} m; must be more than 0 and less than 5 m (a person is about 0.25 m)",
                m.radius
            ),
        ));
    }
    if !(m.speed.is_finite() && m.speed >= 0.0 && m.speed < 5.0) {
        return Err(invalid(
            path,
            format!("{field}.speed"),
            format!("is {} m/s; must be at least 0 and less than 5 m/s", m.speed),
        ));
    }
    let points = m
        .path
        .iter()
        .enumerate()
        .map(|(i, xy)| {
            if xy.iter().all(|&v| sane(v)) {
                Ok(pt(xy[0], xy[1]))
            } else {
                Err(invalid(path, format!("{field}.path[{i}]"), COORDINATES))
            }
        })
        .collect::<Result<Vec<_>>>()?;
    let (start, motion) = match (&m.random_walk, points.first()) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                path,
                field,
                "give either `path` or `random_walk`, not both",
            ))
        }
        (Some(r), None) => {
            let area = rect(path, &format!("{field}.random_walk"), r.min, r.max)?;
            let centre = pt(
                (area.min.x + area.max.x) / 2.0,
                (area.min.y + area.max.y) / 2.0,
            );
            (centre, Motion::RandomWalk { area })
        }
        (None, Some(&first)) => (
            first,
            Motion::Path {
                points,
                looped: m.looped,
            },
        ),
        (None, None) => {
            return Err(invalid(
                path,
                field,
                "needs a `path` or a `random_walk` area",
            ))
        }
    };
    Ok(MoverSpec {
        name: m.name.clone().unwrap_or_else(|| format!("mover{k}")),
        radius: m.radius,
        speed: m.speed,
        start,
        motion,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<World> {
        let file: WorldFile = serde_norway::from_str(text).map_err(|e| SimError::Parse {
            path: "t.yaml".into(),
            field: "(file)".into(),
            message: e.to_string(),
        })?;
        World::from_file(Path::new("t.yaml"), &file)
    }

    #[test]
    fn doors_split_a_wall_into_its_solid_pieces() {
        let w = parse("walls: [{from: [0, 0], to: [10, 0], doors: [{at: 2, width: 1}, {at: 6, width: 2}]}]\nbounds: {min: [0, -1], max: [10, 1]}\n").unwrap();
        let mut pieces: Vec<(f64, f64)> = w
            .walls
            .segments()
            .iter()
            .map(|s| (s.a.x.min(s.b.x), s.a.x.max(s.b.x)))
            .collect();
        pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(pieces, [(0.0, 1.5), (2.5, 5.0), (7.0, 10.0)]);
        // The ray through the door gets out; the one beside it does not.
        assert_eq!(w.walls.cast(pt(2.0, -0.5), pt(0.0, 1.0), 5.0), None);
        assert_eq!(w.walls.cast(pt(1.0, -0.5), pt(0.0, 1.0), 5.0), Some(0.5));
    }

    #[test]
    fn nonsense_values_name_their_field() {
        let cases = [
            (
                "walls: [{from: [0, 0], to: [1, 0], doors: [{at: 0.9, width: 0.5}]}]",
                "walls[0].doors[0]",
            ),
            ("walls: [{from: [0, 0], to: [0, 0]}]", "walls[0]"),
            ("boxes: [{center: [1, 1], size: [0, 1]}]", "boxes[0].size"),
            (
                "boxes: [{center: [1, 1], size: [1, 1], angle_deg: .nan}]",
                "boxes[0].angle_deg",
            ),
            (
                "polygons: [{points: [[0, 0], [1, 1]]}]",
                "polygons[0].points",
            ),
            (
                "regions: [{name: t, kind: trap, min: [0, 0], max: [1, 1]}]",
                "regions[0].heading_deg",
            ),
            (
                "regions: [{name: t, kind: start, min: [1, 0], max: [0, 1]}]",
                "regions[0]",
            ),
            ("movers: [{speed: 1, path: []}]", "movers[0]"),
            (
                "movers: [{path: [[0, 0]], random_walk: {min: [0, 0], max: [1, 1]}}]",
                "movers[0]",
            ),
            (
                "leader: {random_walk: {min: [0, 0], max: [1, 1]}}",
                "leader.path",
            ),
            ("laser: {beams: 1}", "laser.beams"),
            ("laser: {noise_sigma: -0.1}", "laser.noise_sigma"),
            ("robot: {start: [0, 0, .inf]}", "robot.start"),
            ("goal: [.nan, 0]", "goal"),
        ];
        for (extra, field) in cases {
            let text = format!("bounds: {{min: [-5, -5], max: [5, 5]}}\n{extra}\n");
            match parse(&text) {
                Err(SimError::Invalid { field: f, .. }) => assert_eq!(f, field, "{extra}"),
                other => panic!("{extra}: expected an error on {field}, got {other:?}"),
            }
        }
        assert!(
            matches!(parse("name: empty\n"), Err(SimError::Invalid { field, .. }) if field == "bounds")
        );
    }
}
