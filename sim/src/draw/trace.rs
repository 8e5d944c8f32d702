//! Pictures of recorded traces: one tick in the robot's frame ([`draw_tick`]: the scan as
//! points, the robot, the landmarks by kind with a legend, as in Fig. 3(d) of the paper) and a
//! whole trace in world coordinates ([`draw_path`]: the path, with the scan and the landmarks
//! of every `every`-th tick). Pure: the caller reads the trace into [`Frame`]s.

use super::svg::{Svg, Xy};
use trp_runtime::{Action, Landmark, LandmarkKind, Point, Pose};

/// What is drawn of one tick.
#[derive(Debug, Clone, Default)]
pub struct Frame {
    /// Seconds since the start of the trace.
    pub t: f64,
    pub pose: Pose,
    /// Valid scan points in the robot frame (x ahead, y left); empty when the trace has none.
    pub scan: Vec<Xy>,
    pub landmarks: Vec<Landmark>,
    pub goal: Option<Point>,
    pub action: Option<Action>,
}

/// Decimals of pixel coordinates.
const DECIMALS: usize = 1;

/// A landmark's position in the robot frame.
fn landmark_xy(l: &Landmark) -> Xy {
    (l.dist * l.angle.cos(), l.dist * l.angle.sin())
}

/// Robot frame to world frame.
fn to_world(pose: &Pose, (x, y): Xy) -> Xy {
    let (s, c) = pose.theta.sin_cos();
    (pose.x + c * x - s * y, pose.y + s * x + c * y)
}

/// A number for a caption: fixed decimals in the usual range, scientific notation past it (a
/// pose at 1e300 m must not print 300 digits), `?` when it is not finite (a clock of ±inf).
fn caption_number(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        "?".to_string()
    } else if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:.2e}")
    } else {
        format!("{v:.decimals$}")
    }
}

fn finite(p: Xy) -> bool {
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
    fn fit(points: impl Iterator<Item = Xy>, size: f64, margin: f64) -> Self {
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

    fn px(&self, (x, y): Xy) -> Xy {
        (
            (x - self.min_x) * self.scale + self.margin,
            (self.max_y - y) * self.scale + self.margin,
        )
    }
}

/// The marker of a landmark kind: left and right discontinuities are triangles pointing to
/// their side, corners squares, walls diamonds, obstacle clusters triangles pointing up and
/// moving landmarks triangles pointing down.
fn marker(svg: &mut Svg, kind: LandmarkKind, (x, y): Xy, r: f64) {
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
        LandmarkKind::Obstacle => vec![(x, y - r), (x + r, y + r), (x - r, y + r)],
        LandmarkKind::Moving => vec![(x - r, y - r), (x + r, y - r), (x, y + r)],
    };
    svg.polygon(&pts, &style);
}

/// The landmark kinds' markers, then `extra` (colour, label) dots.
fn legend(svg: &mut Svg, at: Xy, extra: &[(&str, &str)]) {
    let rows = KIND_STYLE.len() + extra.len();
    svg.raw(&format!(
        r##"<rect x="{:.1}" y="{:.1}" width="190" height="{}" fill="#ffffff" fill-opacity="0.85" stroke="#999"/>"##,
        at.0,
        at.1,
        rows * 18 + 8
    ));
    let mut y = at.1 + 16.0;
    for (kind, _, label) in KIND_STYLE {
        marker(svg, kind, (at.0 + 12.0, y - 4.0), 5.0);
        svg.text((at.0 + 24.0, y), 12.0, label);
        y += 18.0;
    }
    for (colour, label) in extra {
        svg.circle(
            (at.0 + 12.0, y - 4.0),
            3.0,
            &format!(r#"fill="{colour}""#),
            None,
        );
        svg.text((at.0 + 24.0, y), 12.0, label);
        y += 18.0;
    }
}

/// Tick `n` in the robot frame, drawn with the robot's heading up the page and its left on
/// the left: drawing coordinates are (-y, x).
pub fn draw_tick(n: usize, frame: &Frame) -> String {
    let up = |(x, y): Xy| (-y, x);
    let points = frame
        .scan
        .iter()
        .copied()
        .chain(frame.landmarks.iter().map(landmark_xy))
        .map(up);
    let view = View::fit(points, 800.0, 60.0);
    // Wide enough for the caption even when the scan is a narrow corridor.
    // The legend gets a column of its own right of the drawing, so it hides nothing.
    let mut svg = Svg::new(
        (view.width + LEGEND_WIDTH).max(720.0),
        view.height + 30.0,
        DECIMALS,
    );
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
            None,
        );
    }
    for &p in &frame.scan {
        svg.circle(view.px(up(p)), 1.6, r##"fill="#9e9e9e""##, None);
    }
    let robot_r = 0.25 * view.scale;
    svg.circle(
        centre,
        robot_r,
        r##"fill="#ffcdd2" stroke="#c62828" stroke-width="1.5""##,
        None,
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
        marker(&mut svg, l.kind, p, 6.0);
        let label = match l.kind {
            LandmarkKind::Corner => "c".to_string(),
            kind => format!("{} {:.2}", kind.name().get(..1).unwrap_or(""), l.attr),
        };
        svg.text((p.0 + 8.0, p.1 - 6.0), 10.0, &label);
    }
    legend(
        &mut svg,
        (view.width + 4.0, 8.0),
        &[("#9e9e9e", "laser reading")],
    );
    let action = frame
        .action
        .map_or("-".to_string(), |a| a.name().to_string());
    svg.text(
        (8.0, view.height + 20.0),
        14.0,
        &format!(
            "tick {n}, t = {} s, action {action}, {} landmarks; robot frame, heading up, rings 1 m",
            caption_number(frame.t, 2),
            frame.landmarks.len()
        ),
    );
    svg.finish()
}

/// The whole trace in world coordinates; the scan and landmarks of every `every`-th frame
/// (`every` 0 counts as 1).
pub fn draw_path(frames: &[Frame], every: usize) -> String {
    let every = every.max(1);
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
    let mut svg = Svg::new(view.width + LEGEND_WIDTH, view.height + 30.0, DECIMALS);
    for f in sampled() {
        for &p in &f.scan {
            let w = to_world(&f.pose, p);
            if finite(w) {
                svg.circle(view.px(w), 0.8, r##"fill="#bdbdbd""##, None);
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
                marker(&mut svg, l.kind, view.px(w), 3.0);
            }
        }
    }
    if let (Some(first), Some(last)) = (path.first(), path.last()) {
        svg.circle(*first, 5.0, r##"fill="#43a047" stroke="#000""##, None);
        svg.circle(*last, 5.0, r##"fill="#000000""##, None);
    }
    if let Some(goal) = frames.iter().find_map(|f| f.goal) {
        let p = view.px((goal.x, goal.y));
        svg.circle(
            p,
            7.0,
            r##"fill="none" stroke="#f9a825" stroke-width="3""##,
            None,
        );
    }
    legend(
        &mut svg,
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
            "{} ticks over {} s; scan and landmarks every {every} ticks; world frame, 1 px = {} m",
            frames.len(),
            caption_number(duration, 1),
            caption_number(1.0 / view.scale, 3)
        ),
    );
    svg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(t: f64, x: f64) -> Frame {
        Frame {
            t,
            pose: Pose {
                x,
                y: 0.0,
                theta: 0.0,
            },
            scan: vec![(1.0, 0.0), (0.0, 1.0)],
            landmarks: vec![Landmark {
                dist: 1.0,
                angle: 0.0,
                attr: 0.5,
                kind: LandmarkKind::Left,
            }],
            goal: Some(Point { x: 3.0, y: 0.0 }),
            action: Some(Action::GoFwd),
        }
    }

    #[test]
    fn a_tick_shows_each_reading_each_landmark_and_a_caption() {
        let svg = draw_tick(4, &frame(0.4, 0.0));
        // Two readings and the legend's dot.
        assert_eq!(svg.matches(r##"fill="#9e9e9e""##).count(), 3);
        // One landmark and a legend marker per kind.
        assert_eq!(svg.matches("<polygon").count(), 1 + KIND_STYLE.len());
        assert!(svg.contains("tick 4, t = 0.40 s, action go_fwd, 1 landmarks"));
        assert!(svg.contains(">l 0.50</text>"));
    }

    #[test]
    fn a_path_is_one_polyline_from_start_to_end() {
        let frames: Vec<Frame> = (0..5)
            .map(|i| frame(f64::from(i) * 0.1, f64::from(i)))
            .collect();
        let svg = draw_path(&frames, 2);
        assert_eq!(svg.matches("<polyline").count(), 1);
        // Frames 0, 2 and 4 are sampled: two readings each.
        assert_eq!(svg.matches(r##"fill="#bdbdbd""##).count(), 6 + 1);
        assert!(svg.contains("5 ticks over 0.4 s; scan and landmarks every 2 ticks"));
        assert_eq!(draw_path(&frames, 0), draw_path(&frames, 1));
        // A non-finite pose is left out of the path, not drawn at NaN.
        let mut broken = frames.clone();
        broken[1].pose.x = f64::NAN;
        assert!(!draw_path(&broken, 1).contains("NaN"));
    }
}
