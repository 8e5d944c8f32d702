//! `trp render`: SVG pictures of traces. `--tick N` draws one tick in the robot's frame (the
//! scan as points, the robot, the landmarks by kind with a legend, as in Fig. 3(d) of the
//! paper); without it the whole trace is drawn in world coordinates (the path, with the scan
//! and the landmarks every `--every` ticks). Accepts raw traces, CARMEN logs and high-level
//! traces (these have no scan points). All the drawing is in this module.

use crate::output::{self, Output};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use trp_learn::carmen::CarmenOptions;
use trp_learn::input::{self, Line, LineReader, DEFAULT_MAX_LINE};
use trp_learn::source::{self, Format};
use trp_learn::trace::{read_trace, TraceError};
use trp_runtime::landmarks::{self, LandmarkParams, Scratch};
use trp_runtime::{Action, Landmark, LandmarkKind, Point, Pose};

#[derive(clap::Args)]
pub struct Args {
    /// A raw trace, a high-level trace (.jsonl) or a CARMEN log, plain or gzip.
    #[arg(value_parser = output::input_file)]
    pub trace: PathBuf,
    /// Draw only this tick (0-based), in the robot's frame.
    #[arg(long)]
    pub tick: Option<usize>,
    /// In the whole-trace picture, draw the scan and landmarks every N ticks.
    #[arg(long, default_value_t = 10)]
    pub every: usize,
    /// The SVG file to write; `-` for standard output. It is replaced only when the drawing
    /// succeeds, and may not be the trace itself.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// What is drawn of one tick.
struct Frame {
    t: f64,
    pose: Pose,
    /// Valid scan points in the robot frame (x ahead, y left); empty for high-level traces.
    scan: Vec<(f64, f64)>,
    landmarks: Vec<Landmark>,
    goal: Option<Point>,
    action: Option<Action>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    output::refuse_same_file(&args.output, "-o", &[("the trace", &args.trace)])?;
    let every = args.every.max(1);
    let wanted = args.tick.map_or(usize::MAX, |n| n.saturating_add(1));
    // Only the ticks that are drawn keep their scan points.
    let keeps_scan = |i: usize| match args.tick {
        Some(n) => i == n,
        None => i.checked_rem(every) == Some(0),
    };
    let frames = match read_frames(&args.trace, wanted, keeps_scan) {
        Ok(frames) => frames,
        Err(err) if err.is_bad_record() => {
            eprintln!("error: {err}");
            return Ok(ExitCode::from(1));
        }
        Err(err) => return Err(err.into()),
    };
    let svg = match args.tick {
        Some(n) => {
            let Some(frame) = frames.get(n) else {
                eprintln!(
                    "error: {}: no tick {n}: the trace has {} ticks (0 to {})",
                    args.trace.display(),
                    frames.len(),
                    frames.len().saturating_sub(1)
                );
                return Ok(ExitCode::from(1));
            };
            draw_tick(n, frame)
        }
        None => {
            if frames.is_empty() {
                eprintln!("error: {}: no records to draw", args.trace.display());
                return Ok(ExitCode::from(1));
            }
            draw_path(&frames, every)
        }
    };
    let mut out = Output::create(&args.output)?;
    out.write_all(svg.as_bytes())?;
    out.commit()?;
    Ok(ExitCode::SUCCESS)
}

/// Whether the JSON trace at `path` is a high-level one (its first record has a `state`).
fn is_high_level(path: &Path) -> Result<bool, TraceError> {
    let name = path.display().to_string();
    let io_err = |e: std::io::Error| TraceError::Io {
        file: name.clone(),
        message: input::describe_read_error(&e),
    };
    let reader = input::open(path, None).map_err(io_err)?;
    let mut lines = LineReader::new(reader, DEFAULT_MAX_LINE);
    let mut buf = Vec::new();
    while let Some(kind) = lines.read_line(&mut buf).map_err(io_err)? {
        if kind == Line::Complete || kind == Line::Unterminated {
            if buf.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            let value: serde_json::Value = serde_json::from_slice(&buf).unwrap_or_default();
            return Ok(value.get("state").is_some());
        }
    }
    Ok(false)
}

/// Read at most `limit` frames; frame `i` keeps its scan points if `keeps_scan(i)`.
fn read_frames(
    path: &Path,
    limit: usize,
    keeps_scan: impl Fn(usize) -> bool,
) -> Result<Vec<Frame>, TraceError> {
    let mut frames = Vec::new();
    if is_high_level(path)? {
        for item in read_trace(path)?.take(limit) {
            let (_, rec) = item?;
            frames.push(Frame {
                t: rec.t,
                pose: rec.state.robot,
                scan: Vec::new(),
                landmarks: rec.state.landmarks,
                goal: rec.state.goal,
                action: Some(rec.action),
            });
        }
        return Ok(frames);
    }
    let params = LandmarkParams::default();
    let mut scratch = Scratch::default();
    for item in source::open(path, Format::Auto, CarmenOptions::default(), None)?.take(limit) {
        let (_, raw) = item?;
        let mut lms = Vec::new();
        landmarks::extract_into(&raw.scan, &params, &mut scratch, &mut lms);
        let beams = if keeps_scan(frames.len()) {
            raw.scan.ranges.len()
        } else {
            0
        };
        let scan = (0..beams)
            .filter(|&i| raw.scan.is_valid(i) && raw.scan.ranges.get(i).is_some_and(|&r| r > 0.0))
            .filter_map(|i| {
                let r = *raw.scan.ranges.get(i)?;
                let a = raw.scan.angle(i);
                Some((r * a.cos(), r * a.sin()))
            })
            .collect();
        frames.push(Frame {
            t: raw.t,
            pose: raw.pose,
            scan,
            landmarks: lms,
            goal: raw.goal,
            action: raw.action,
        });
    }
    Ok(frames)
}

/// A landmark's position in the robot frame.
fn landmark_xy(l: &Landmark) -> (f64, f64) {
    (l.dist * l.angle.cos(), l.dist * l.angle.sin())
}

/// Robot frame to world frame.
fn to_world(pose: &Pose, (x, y): (f64, f64)) -> (f64, f64) {
    let (s, c) = pose.theta.sin_cos();
    (pose.x + c * x - s * y, pose.y + s * x + c * y)
}

fn finite(p: (f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// Width of the legend's column, pixels.
const LEGEND_WIDTH: f64 = 200.0;

const KIND_STYLE: [(LandmarkKind, &str, &str); 6] = [
    (LandmarkKind::Left, "#e07b00", "left discontinuity"),
    (LandmarkKind::Right, "#8e24aa", "right discontinuity"),
    (LandmarkKind::Corner, "#2e7d32", "corner"),
    (LandmarkKind::Wall, "#1565c0", "wall (nearest point)"),
    (LandmarkKind::Obstacle, "#6d4c41", "obstacle (cluster)"),
    (LandmarkKind::Moving, "#d81b60", "moving"),
];

fn colour(kind: LandmarkKind) -> &'static str {
    KIND_STYLE
        .iter()
        .find(|(k, _, _)| *k == kind)
        .map_or("#000", |(_, c, _)| c)
}

/// Maps metres to pixels: screen x grows right, screen y grows down.
struct View {
    min_x: f64,
    max_y: f64,
    scale: f64,
    margin: f64,
    width: f64,
    height: f64,
}

impl View {
    /// A view fitting `points` (in drawing coordinates: x right, y up) into about `size` px.
    fn fit(points: impl Iterator<Item = (f64, f64)>, size: f64, margin: f64) -> Self {
        let (mut min_x, mut min_y, mut max_x, mut max_y) = (-1.0f64, -1.0f64, 1.0f64, 1.0f64);
        for (x, y) in points.filter(|&p| finite(p)) {
            min_x = min_x.min(x);
            min_y = min_y.min(y);
            max_x = max_x.max(x);
            max_y = max_y.max(y);
        }
        let span = (max_x - min_x).max(max_y - min_y).max(1e-6);
        let scale = size / span;
        Self {
            min_x,
            max_y,
            scale,
            margin,
            width: (max_x - min_x) * scale + 2.0 * margin,
            height: (max_y - min_y) * scale + 2.0 * margin,
        }
    }

    fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            (x - self.min_x) * self.scale + self.margin,
            (self.max_y - y) * self.scale + self.margin,
        )
    }
}

/// A tiny SVG writer: elements are appended as text.
struct Svg {
    body: String,
    width: f64,
    height: f64,
}

impl Svg {
    fn new(width: f64, height: f64) -> Self {
        let mut svg = Self {
            body: String::new(),
            width,
            height,
        };
        svg.raw(&format!(
            r##"<rect x="0" y="0" width="{width:.0}" height="{height:.0}" fill="#ffffff"/>"##
        ));
        svg
    }

    fn raw(&mut self, element: &str) {
        self.body.push_str(element);
        self.body.push('\n');
    }

    fn circle(&mut self, (x, y): (f64, f64), r: f64, style: &str) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" {style}/>"#
        );
    }

    fn line(&mut self, (x1, y1): (f64, f64), (x2, y2): (f64, f64), style: &str) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" {style}/>"#
        );
    }

    fn polygon(&mut self, points: &[(f64, f64)], style: &str) {
        let pts: Vec<String> = points
            .iter()
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            self.body,
            r#"<polygon points="{}" {style}/>"#,
            pts.join(" ")
        );
    }

    fn polyline(&mut self, points: &[(f64, f64)], style: &str) {
        let pts: Vec<String> = points
            .iter()
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            self.body,
            r#"<polyline points="{}" fill="none" {style}/>"#,
            pts.join(" ")
        );
    }

    fn text(&mut self, (x, y): (f64, f64), size: f64, text: &str) {
        let escaped = text
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let _ = writeln!(
            self.body,
            r##"<text x="{x:.1}" y="{y:.1}" font-family="sans-serif" font-size="{size:.0}" fill="#222">{escaped}</text>"##
        );
    }

    /// The marker of a landmark kind: left and right discontinuities are triangles pointing
    /// to their side, corners squares, walls diamonds, obstacles and moving landmarks
    /// triangles pointing up and down.
    fn marker(&mut self, kind: LandmarkKind, (x, y): (f64, f64), r: f64) {
        let style = format!(
            r##"fill="{}" stroke="#000" stroke-width="0.6""##,
            colour(kind)
        );
        let pts = match kind {
            LandmarkKind::Left => vec![(x - r, y), (x + r, y - r), (x + r, y + r)],
            LandmarkKind::Right => vec![(x + r, y), (x - r, y - r), (x - r, y + r)],
            LandmarkKind::Corner => vec![
                (x - r, y - r),
                (x + r, y - r),
                (x + r, y + r),
                (x - r, y + r),
            ],
            LandmarkKind::Wall => vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)],
            // Obstacles and moving landmarks: a triangle pointing up, and down.
            LandmarkKind::Obstacle => vec![(x, y - r), (x + r, y + r), (x - r, y + r)],
            LandmarkKind::Moving => vec![(x - r, y - r), (x + r, y - r), (x, y + r)],
        };
        self.polygon(&pts, &style);
    }

    fn legend(&mut self, at: (f64, f64), extra: &[(&str, &str)]) {
        let rows = KIND_STYLE.len() + extra.len();
        self.raw(&format!(
            r##"<rect x="{:.1}" y="{:.1}" width="190" height="{}" fill="#ffffff" fill-opacity="0.85" stroke="#999"/>"##,
            at.0,
            at.1,
            rows * 18 + 8
        ));
        let mut y = at.1 + 16.0;
        for (kind, _, label) in KIND_STYLE {
            self.marker(kind, (at.0 + 12.0, y - 4.0), 5.0);
            self.text((at.0 + 24.0, y), 12.0, label);
            y += 18.0;
        }
        for (colour, label) in extra {
            self.circle((at.0 + 12.0, y - 4.0), 3.0, &format!(r#"fill="{colour}""#));
            self.text((at.0 + 24.0, y), 12.0, label);
            y += 18.0;
        }
    }

    fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

/// One tick in the robot frame, drawn with the robot's heading up the page and its left on
/// the left: drawing coordinates are (-y, x).
fn draw_tick(n: usize, frame: &Frame) -> String {
    let up = |(x, y): (f64, f64)| (-y, x);
    let points = frame
        .scan
        .iter()
        .copied()
        .chain(frame.landmarks.iter().map(landmark_xy))
        .map(up);
    let view = View::fit(points, 800.0, 60.0);
    // Wide enough for the caption even when the scan is a narrow corridor.
    // The legend gets a column of its own right of the drawing, so it hides nothing.
    let mut svg = Svg::new((view.width + LEGEND_WIDTH).max(720.0), view.height + 30.0);
    // Range rings every metre help to read distances.
    let max_r = frame
        .scan
        .iter()
        .map(|&(x, y)| x.hypot(y))
        .chain(frame.landmarks.iter().map(|l| l.dist))
        .filter(|d| d.is_finite())
        .fold(1.0f64, f64::max)
        .min(100.0);
    let centre = view.px((0.0, 0.0));
    for ring in 1..=(max_r.ceil() as usize) {
        svg.circle(
            centre,
            ring as f64 * view.scale,
            r##"fill="none" stroke="#e6e6e6" stroke-width="1""##,
        );
    }
    for &p in &frame.scan {
        svg.circle(view.px(up(p)), 1.6, r##"fill="#9e9e9e""##);
    }
    let robot_r = 0.25 * view.scale;
    svg.circle(
        centre,
        robot_r,
        r##"fill="#ffcdd2" stroke="#c62828" stroke-width="1.5""##,
    );
    svg.line(
        centre,
        view.px(up((0.5, 0.0))),
        r##"stroke="#c62828" stroke-width="2""##,
    );
    for l in &frame.landmarks {
        let at = landmark_xy(l);
        if !finite(at) {
            continue;
        }
        let p = view.px(up(at));
        svg.line(centre, p, r##"stroke="#cfd8dc" stroke-width="0.7""##);
        svg.marker(l.kind, p, 6.0);
        let label = match l.kind {
            LandmarkKind::Corner => "c".to_string(),
            kind => format!("{} {:.2}", kind.name().get(..1).unwrap_or(""), l.attr),
        };
        svg.text((p.0 + 8.0, p.1 - 6.0), 10.0, &label);
    }
    svg.legend((view.width + 4.0, 8.0), &[("#9e9e9e", "laser reading")]);
    let action = frame
        .action
        .map_or("-".to_string(), |a| a.name().to_string());
    svg.text(
        (8.0, view.height + 20.0),
        14.0,
        &format!(
            "tick {n}, t = {:.2} s, action {action}, {} landmarks; robot frame, heading up, rings 1 m",
            frame.t,
            frame.landmarks.len()
        ),
    );
    svg.finish()
}

/// The whole trace in world coordinates.
fn draw_path(frames: &[Frame], every: usize) -> String {
    let sampled = || frames.iter().step_by(every);
    let world_points = frames
        .iter()
        .map(|f| (f.pose.x, f.pose.y))
        .chain(sampled().flat_map(|f| {
            f.landmarks
                .iter()
                .map(move |l| to_world(&f.pose, landmark_xy(l)))
        }))
        .chain(frames.iter().filter_map(|f| f.goal.map(|g| (g.x, g.y))));
    let view = View::fit(world_points, 1000.0, 40.0);
    let mut svg = Svg::new(view.width + LEGEND_WIDTH, view.height + 30.0);
    for f in sampled() {
        for &p in &f.scan {
            let w = to_world(&f.pose, p);
            if finite(w) {
                svg.circle(view.px(w), 0.8, r##"fill="#bdbdbd""##);
            }
        }
    }
    let path: Vec<_> = frames
        .iter()
        .map(|f| (f.pose.x, f.pose.y))
        .filter(|&p| finite(p))
        .map(|p| view.px(p))
        .collect();
    svg.polyline(&path, r##"stroke="#c62828" stroke-width="1.5""##);
    for f in sampled() {
        for l in &f.landmarks {
            let w = to_world(&f.pose, landmark_xy(l));
            if finite(w) {
                svg.marker(l.kind, view.px(w), 3.0);
            }
        }
    }
    if let (Some(first), Some(last)) = (path.first(), path.last()) {
        svg.circle(*first, 5.0, r##"fill="#43a047" stroke="#000""##);
        svg.circle(*last, 5.0, r##"fill="#000000""##);
    }
    if let Some(goal) = frames.iter().find_map(|f| f.goal) {
        let p = view.px((goal.x, goal.y));
        svg.circle(p, 7.0, r##"fill="none" stroke="#f9a825" stroke-width="3""##);
    }
    svg.legend(
        (view.width + 4.0, 8.0),
        &[
            ("#bdbdbd", "laser readings"),
            ("#c62828", "path"),
            ("#43a047", "start"),
            ("#000000", "end"),
        ],
    );
    let duration = frames.last().map_or(0.0, |f| f.t) - frames.first().map_or(0.0, |f| f.t);
    svg.text(
        (8.0, view.height + 20.0),
        14.0,
        &format!(
            "{} ticks over {duration:.1} s; scan and landmarks every {every} ticks; world frame, 1 px = {:.3} m",
            frames.len(),
            1.0 / view.scale
        ),
    );
    svg.finish()
}
