//! Natural landmark extraction from one laser scan (the paper's Sec. IV).
//!
//! Three detectors run over the valid readings of a [`Scan`], in the robot frame (x ahead,
//! y to the left):
//!
//! * **Discontinuities**: consecutive valid readings whose ranges differ by more than
//!   [`LandmarkParams::jump`]. The nearer reading is the landmark; its kind says on which side
//!   of the jump it lies: nearer reading on the left (larger bearing) => [`LandmarkKind::Left`],
//!   on the right => [`LandmarkKind::Right`]. `attr` is the depth `|r1 - r2|`. Jumps that a
//!   wall seen nearly edge on would make are not discontinuities
//!   ([`LandmarkParams::grazing_angle`]). A full-circle
//!   scan is also checked across its seam (last and first valid readings).
//! * **Walls**: split-and-merge line fitting over runs of neighbouring points, each segment
//!   refined by total least squares (orthogonal regression). `attr` is the length; `dist` and
//!   `angle` are those of the segment's point nearest to the robot.
//! * **Corners**: where two consecutive fitted walls meet at a large enough angle; `dist` and
//!   `angle` are those of the intersection of the two lines, `attr` is 0.
//! * **Obstacles** (not in the paper): the scan's valid readings split at its discontinuities
//!   into **clusters** (runs of consecutive valid readings, the seam of a full-circle scan
//!   joined; a jump over [`LandmarkParams::jump`] between readings more than
//!   [`LandmarkParams::max_gap`] apart also ends a cluster, where the grazing rule would join
//!   a person to the wall behind across beams with no return). A cluster whose nearest reading has no landmark within
//!   [`LandmarkParams::obstacle_cover`] gets an [`LandmarkKind::Obstacle`] at that reading;
//!   `attr` is the cluster's extent (first to last reading). At most
//!   [`LandmarkParams::max_obstacles`] are added, the nearest clusters first. So the nearest
//!   landmark is never farther than the nearest valid reading plus `obstacle_cover`: the
//!   paper's three detectors miss pillars, door jambs, ragged map edges and walls broken into
//!   pieces shorter than a wall, and a program that sees only them drives into those.
//!
//! Extraction allocates nothing once the caller's [`Scratch`] and output `Vec` have grown to the
//! size of the scans seen: [`extract_into`] reuses both. Invalid readings (NaN, infinite,
//! negative, below `range_min`, at or beyond `range_max`) are skipped, and a scan whose angles
//! are not finite yields no landmarks; nothing here panics on any scan.

use crate::{Landmark, LandmarkKind, Scan};
use nalgebra::Vector2;

/// Parameters of the three detectors. [`Default`] gives the documented values, anchored on the
/// paper (0.20 m jumps) and on common public line extractors (the wall parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkParams {
    /// Range difference between consecutive valid readings that makes a discontinuity, metres.
    /// Default 0.20.
    pub jump: f64,
    /// A jump is also required to be wider than a surface seen at this incidence angle would
    /// make it (the adaptive breakpoint rule of Borges & Aldon): two points `dphi` apart whose
    /// gap is under `r * sin(dphi) / sin(grazing_angle - dphi)` may lie on one wall seen edge
    /// on, as a corridor's walls are far ahead, and make no discontinuity. Radians; default
    /// 10 degrees; 0 keeps the paper's rule alone.
    pub grazing_angle: f64,
    /// A point farther than this from the chord of a segment splits it, metres. Default 0.05.
    pub split_distance: f64,
    /// Fewest points a wall is fitted from. Default 9.
    pub min_wall_points: usize,
    /// Shortest wall reported, metres. Default 0.5.
    pub min_wall_length: f64,
    /// Neighbouring points farther apart than this are not on the same wall, metres.
    /// Default 0.4.
    pub max_gap: f64,
    /// Neighbouring segments whose directions differ by less than this are merged when their
    /// joint fit stays within `split_distance`, radians. Default 5 degrees.
    pub merge_angle: f64,
    /// Two walls make a corner only if the end of one is this close to the start of the next,
    /// and their intersection this close to both ends, metres. Default 0.3.
    pub corner_max_gap: f64,
    /// Two walls make a corner only if their directions differ by at least this, radians.
    /// Default 30 degrees.
    pub corner_min_angle: f64,
    /// A cluster gets an obstacle landmark unless another landmark lies this close to its
    /// nearest reading, metres. Default 0.05.
    pub obstacle_cover: f64,
    /// Most obstacle landmarks added to one scan (the nearest uncovered clusters win), which
    /// bounds the state a noisy scan makes. Default 16.
    pub max_obstacles: usize,
}

impl Default for LandmarkParams {
    fn default() -> Self {
        Self {
            jump: 0.20,
            grazing_angle: 10f64.to_radians(),
            split_distance: 0.05,
            min_wall_points: 9,
            min_wall_length: 0.5,
            max_gap: 0.4,
            merge_angle: 5f64.to_radians(),
            corner_max_gap: 0.3,
            corner_min_angle: 30f64.to_radians(),
            obstacle_cover: 0.05,
            max_obstacles: 16,
        }
    }
}

/// One valid reading in the robot frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScanPoint {
    pub(crate) range: f64,
    pub(crate) angle: f64,
    pub(crate) p: Vector2<f64>,
}

/// A cluster: valid readings `first..=last` of the scratch point list with no discontinuity
/// between neighbours. With a full-circle scan whose seam is not a discontinuity, the last
/// cluster continues into the first: `last < first` then, and the cluster wraps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cluster {
    pub(crate) first: usize,
    pub(crate) last: usize,
    /// Index of the nearest reading.
    pub(crate) nearest: usize,
    /// Distance from the first to the last reading, metres.
    pub(crate) extent: f64,
}

/// A fitted wall: a line through `centroid` with unit `direction`, clipped to `[start, end]`,
/// fitted from points `first..=last` of the scratch point list.
#[derive(Debug, Clone, Copy)]
struct Segment {
    first: usize,
    last: usize,
    start: Vector2<f64>,
    end: Vector2<f64>,
    direction: Vector2<f64>,
    /// Largest orthogonal distance of a fitted point from the line.
    max_residual: f64,
    /// Index of the run of neighbouring points the segment belongs to.
    run: usize,
}

/// Buffers reused across calls of [`extract_into`], so that steady-state extraction allocates
/// nothing. Create one per thread with [`Scratch::default`] and keep it.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    /// `(sin, cos)` of every beam's bearing, kept while the scan geometry stays the same:
    /// the trigonometry would otherwise be most of the cost of an extraction.
    beam_dirs: Vec<(f64, f64)>,
    /// The `(angle_min, angle_increment)` bits `beam_dirs` was computed for.
    beam_key: (u64, u64),
    pub(crate) points: Vec<ScanPoint>,
    /// Indices `i` of the points that end a cluster: a discontinuity between point `i` and the
    /// next, or a jump across more than [`LandmarkParams::max_gap`] (the last index for the
    /// seam of a full-circle scan).
    breaks: Vec<usize>,
    pub(crate) clusters: Vec<Cluster>,
    /// Obstacle candidates `(distance, cluster)` of the current scan.
    candidates: Vec<(f64, usize)>,
    /// Pending `(first, last)` point ranges of the split phase.
    stack: Vec<(usize, usize)>,
    segments: Vec<Segment>,
}

/// Extract the landmarks of `scan` into `out` (cleared first), reusing `scratch`.
///
/// Output order: discontinuities, then walls, then corners, then obstacles, each in increasing
/// beam order.
pub fn extract_into(
    scan: &Scan,
    params: &LandmarkParams,
    scratch: &mut Scratch,
    out: &mut Vec<Landmark>,
) {
    out.clear();
    collect_points(scan, scratch);
    let wraps = is_full_circle(scan);
    discontinuities(
        &scratch.points,
        params,
        scan.angle_increment,
        wraps,
        &mut scratch.breaks,
        out,
    );
    clusters(
        &scratch.points,
        &scratch.breaks,
        wraps,
        &mut scratch.clusters,
    );
    fit_walls(scratch, params);
    for seg in &scratch.segments {
        let nearest = nearest_point_on_segment(seg.start, seg.end);
        out.push(Landmark {
            dist: nearest.norm(),
            angle: nearest.y.atan2(nearest.x),
            attr: (seg.end - seg.start).norm(),
            kind: LandmarkKind::Wall,
        });
    }
    corners(&scratch.segments, params, out);
    obstacles(scratch, params, out);
}

/// Convenience form of [`extract_into`] that allocates its own buffers.
pub fn extract(scan: &Scan, params: &LandmarkParams) -> Vec<Landmark> {
    let mut out = Vec::new();
    extract_into(scan, params, &mut Scratch::default(), &mut out);
    out
}

/// The valid readings of `scan` as points, in beam order, into `scratch.points`.
fn collect_points(scan: &Scan, scratch: &mut Scratch) {
    let points = &mut scratch.points;
    points.clear();
    if !(scan.angle_min.is_finite() && scan.angle_increment.is_finite()) {
        return;
    }
    let key = (scan.angle_min.to_bits(), scan.angle_increment.to_bits());
    let dirs = &mut scratch.beam_dirs;
    if scratch.beam_key != key {
        dirs.clear();
        scratch.beam_key = key;
    }
    // Extend the table to this scan's beam count (a longer scan of the same geometry only adds
    // entries).
    for i in dirs.len()..scan.ranges.len() {
        dirs.push(scan.angle(i).sin_cos());
    }
    for ((i, &range), &(sin, cos)) in scan.ranges.iter().enumerate().zip(dirs.iter()) {
        // `range > 0` also rejects a negative or zero `range_min` letting junk through.
        if !(range.is_finite() && range > 0.0 && range >= scan.range_min && range < scan.range_max)
        {
            continue;
        }
        points.push(ScanPoint {
            range,
            angle: scan.angle(i),
            p: Vector2::new(range * cos, range * sin),
        });
    }
}

/// The absolute difference of two bearings, wrapped into [0, pi].
fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// Whether the scan goes once round the full circle, so that its last beam neighbours its first.
fn is_full_circle(scan: &Scan) -> bool {
    let step = scan.angle_increment.abs();
    let n = scan.ranges.len();
    n >= 3 && step > 0.0 && (n as f64 * step - std::f64::consts::TAU).abs() < 0.5 * step
}

/// Discontinuities between consecutive valid points; with `wraps`, also between the last and
/// the first (a full-circle scan's seam). `step` is the scan's angle increment; its sign gives the
/// direction of the sweep.
fn discontinuities(
    points: &[ScanPoint],
    params: &LandmarkParams,
    step: f64,
    wraps: bool,
    breaks: &mut Vec<usize>,
    out: &mut Vec<Landmark>,
) {
    breaks.clear();
    let counter_clockwise = step >= 0.0;
    let step = step.abs();
    let step_factor = step.sin() / (params.grazing_angle - step).sin();
    // `earlier` comes before `later` in the sweep; the landmark is the nearer of the two.
    let mut check = |earlier: &ScanPoint, later: &ScanPoint| -> bool {
        let depth = (earlier.range - later.range).abs();
        if depth <= params.jump {
            return false;
        }
        let near_is_later = later.range < earlier.range;
        let near = if near_is_later { later } else { earlier };
        if params.grazing_angle > 0.0 {
            let dphi = angle_between(earlier.angle, later.angle);
            if dphi < params.grazing_angle {
                // Neighbouring beams, the usual case, share one factor: no trigonometry.
                let factor = if (dphi - step).abs() < 1e-12 {
                    step_factor
                } else {
                    dphi.sin() / (params.grazing_angle - dphi).sin()
                };
                let surface_gap = near.range * factor;
                if (earlier.p - later.p).norm() <= surface_gap {
                    return false;
                }
            }
        }
        // The later reading of a counter-clockwise sweep lies to the left of the jump (and to
        // the right in a clockwise one).
        let kind = if near_is_later == counter_clockwise {
            LandmarkKind::Left
        } else {
            LandmarkKind::Right
        };
        out.push(Landmark {
            dist: near.range,
            angle: near.angle,
            attr: depth,
            kind,
        });
        true
    };
    // Clusters also end where the grazing rule joins readings too far apart to be known to
    // lie on one surface (across a run of no-return beams, say).
    let apart = |a: &ScanPoint, b: &ScanPoint| {
        (a.range - b.range).abs() > params.jump && (a.p - b.p).norm() > params.max_gap
    };
    for (i, pair) in points.windows(2).enumerate() {
        if check(&pair[0], &pair[1]) | apart(&pair[0], &pair[1]) {
            breaks.push(i);
        }
    }
    if let (true, Some(last), Some(first)) = (wraps, points.last(), points.first()) {
        if points.len() >= 2 && check(last, first) | apart(last, first) {
            breaks.push(points.len() - 1);
        }
    }
}

/// The clusters between the discontinuities `breaks` (sorted point indices), in point order.
/// A full-circle scan (`wraps`) whose seam is no discontinuity joins its last cluster to its
/// first; one with no discontinuity at all is one cluster, from the first to the last point.
fn clusters(points: &[ScanPoint], breaks: &[usize], wraps: bool, out: &mut Vec<Cluster>) {
    out.clear();
    let Some(end) = points.len().checked_sub(1) else {
        return;
    };
    let seam_breaks = breaks.last() == Some(&end);
    let make = |first: usize, last: usize| {
        // A wrapping cluster is `first..=end` then `0..=last`.
        let wraps = first > last;
        let head = first..=if wraps { end } else { last };
        let tail = wraps.then_some(0..=last);
        let nearest = head
            .chain(tail.into_iter().flatten())
            .min_by(|&i, &j| points[i].range.total_cmp(&points[j].range))
            .unwrap_or(first);
        Cluster {
            first,
            last,
            nearest,
            extent: (points[last].p - points[first].p).norm(),
        }
    };
    let mut start = 0;
    for &b in breaks.iter().filter(|&&b| b < end) {
        out.push(make(start, b));
        start = b + 1;
    }
    if wraps && !seam_breaks && !out.is_empty() {
        // The seam is no discontinuity: the last run continues into the first cluster.
        let head = out[0];
        out[0] = make(start, head.last);
    } else {
        out.push(make(start, end));
    }
}

/// An obstacle landmark for each cluster whose nearest reading no landmark already in `out`
/// represents, the nearest [`LandmarkParams::max_obstacles`] of them, in beam order.
fn obstacles(scratch: &mut Scratch, params: &LandmarkParams, out: &mut Vec<Landmark>) {
    let Scratch {
        points,
        clusters,
        candidates,
        ..
    } = scratch;
    candidates.clear();
    let cover2 = params.obstacle_cover * params.obstacle_cover;
    for (c, cluster) in clusters.iter().enumerate() {
        let Some(near) = points.get(cluster.nearest) else {
            continue;
        };
        let covered = out.iter().any(|l| {
            let at = Vector2::new(l.dist * l.angle.cos(), l.dist * l.angle.sin());
            (at - near.p).norm_squared() <= cover2
        });
        if !covered {
            candidates.push((near.range, c));
        }
    }
    if candidates.len() > params.max_obstacles {
        candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        candidates.truncate(params.max_obstacles);
        candidates.sort_unstable_by_key(|&(_, c)| c);
    }
    for &(_, c) in candidates.iter() {
        if let Some(near) = clusters
            .get(c)
            .and_then(|cl| points.get(cl.nearest).map(|p| (cl, p)))
        {
            out.push(Landmark {
                dist: near.1.range,
                angle: near.1.angle,
                attr: near.0.extent,
                kind: LandmarkKind::Obstacle,
            });
        }
    }
}

/// Split-and-merge over runs of neighbouring points; leaves the accepted walls, in point
/// order, in `scratch.segments`.
fn fit_walls(scratch: &mut Scratch, params: &LandmarkParams) {
    let Scratch {
        points,
        stack,
        segments,
        ..
    } = scratch;
    segments.clear();
    let min_points = params.min_wall_points.max(2);
    let mut run = 0;
    let mut run_start = 0;
    for i in 0..points.len() {
        let ends_run = match points.get(i + 1) {
            None => true,
            Some(next) => {
                let cur = &points[i];
                (next.range - cur.range).abs() > params.jump
                    || (next.p - cur.p).norm() > params.max_gap
            }
        };
        if !ends_run {
            continue;
        }
        if i + 1 - run_start >= min_points {
            split(points, run_start, i, run, params, stack, segments);
        }
        run += 1;
        run_start = i + 1;
    }
    merge(points, params, segments);
    segments.retain(|s| {
        s.last + 1 - s.first >= min_points && (s.end - s.start).norm() >= params.min_wall_length
    });
}

/// Recursive splitting of the run `first..=last`, done with an explicit stack; segments come
/// out in point order because the left half is always processed first.
fn split(
    points: &[ScanPoint],
    first: usize,
    last: usize,
    run: usize,
    params: &LandmarkParams,
    stack: &mut Vec<(usize, usize)>,
    segments: &mut Vec<Segment>,
) {
    let min_points = params.min_wall_points.max(2);
    stack.clear();
    stack.push((first, last));
    while let Some((a, b)) = stack.pop() {
        let (pa, pb) = (points[a].p, points[b].p);
        let chord = pb - pa;
        let chord_len = chord.norm();
        let mut worst = (a, 0.0);
        if chord_len > f64::EPSILON {
            for (k, pt) in points.iter().enumerate().take(b).skip(a + 1) {
                let d = (chord.perp(&(pt.p - pa))).abs() / chord_len;
                if d > worst.1 {
                    worst = (k, d);
                }
            }
        }
        if worst.1 > params.split_distance && worst.0 > a && worst.0 < b {
            // Right half first so the left half is popped (and emitted) first.
            stack.push((worst.0, b));
            stack.push((a, worst.0));
        } else if b + 1 - a >= min_points {
            if let Some(seg) = fit_segment(points, a, b, run) {
                segments.push(seg);
            }
        }
    }
}

/// Merge neighbours of the same run that are nearly collinear and still fit one line.
fn merge(points: &[ScanPoint], params: &LandmarkParams, segments: &mut Vec<Segment>) {
    let mut write = 0;
    for read in 0..segments.len() {
        let next = segments[read];
        if write > 0 {
            let prev = segments[write - 1];
            let angle = prev.direction.dot(&next.direction).abs().min(1.0).acos();
            if prev.run == next.run && angle < params.merge_angle {
                if let Some(joined) = fit_segment(points, prev.first, next.last, prev.run) {
                    if joined.max_residual <= params.split_distance {
                        segments[write - 1] = joined;
                        continue;
                    }
                }
            }
        }
        segments[write] = next;
        write += 1;
    }
    segments.truncate(write);
}

/// Total least squares fit of points `first..=last`: the line through the centroid along the
/// principal axis of the scatter, clipped to the projections of the end points.
fn fit_segment(points: &[ScanPoint], first: usize, last: usize, run: usize) -> Option<Segment> {
    let pts = points.get(first..=last)?;
    let n = pts.len() as f64;
    let centroid = pts.iter().fold(Vector2::zeros(), |acc, pt| acc + pt.p) / n;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for pt in pts {
        let d = pt.p - centroid;
        sxx += d.x * d.x;
        syy += d.y * d.y;
        sxy += d.x * d.y;
    }
    // Closed form of the 2x2 symmetric eigenproblem: the major axis angle.
    let axis = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let direction = Vector2::new(axis.cos(), axis.sin());
    let project = |p: Vector2<f64>| centroid + direction * direction.dot(&(p - centroid));
    let start = project(pts.first()?.p);
    let end = project(pts.last()?.p);
    let normal = Vector2::new(-direction.y, direction.x);
    let max_residual = pts
        .iter()
        .map(|pt| normal.dot(&(pt.p - centroid)).abs())
        .fold(0.0, f64::max);
    if !(start.x.is_finite() && start.y.is_finite() && end.x.is_finite() && end.y.is_finite()) {
        return None;
    }
    Some(Segment {
        first,
        last,
        start,
        end,
        direction,
        max_residual,
        run,
    })
}

/// The point of segment `[a, b]` nearest to the robot (the origin).
fn nearest_point_on_segment(a: Vector2<f64>, b: Vector2<f64>) -> Vector2<f64> {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 <= f64::EPSILON {
        return a;
    }
    let t = (-a.dot(&ab) / len2).clamp(0.0, 1.0);
    a + ab * t
}

fn corners(segments: &[Segment], params: &LandmarkParams, out: &mut Vec<Landmark>) {
    for pair in segments.windows(2) {
        let (s1, s2) = (&pair[0], &pair[1]);
        if (s2.start - s1.end).norm() > params.corner_max_gap {
            continue;
        }
        let cos = s1.direction.dot(&s2.direction).abs().min(1.0);
        if cos.acos() < params.corner_min_angle {
            continue;
        }
        // Intersection of s1.start + t * d1 with s2.start + u * d2.
        let denom = s1.direction.perp(&s2.direction);
        if denom.abs() <= f64::EPSILON {
            continue;
        }
        let t = (s2.start - s1.start).perp(&s2.direction) / denom;
        let corner = s1.start + s1.direction * t;
        if (corner - s1.end).norm() > params.corner_max_gap
            || (corner - s2.start).norm() > params.corner_max_gap
        {
            continue;
        }
        out.push(Landmark {
            dist: corner.norm(),
            angle: corner.y.atan2(corner.x),
            attr: 0.0,
            kind: LandmarkKind::Corner,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    /// A line segment obstacle of the synthetic world, robot frame.
    type Wall = ((f64, f64), (f64, f64));

    /// Ray-cast `walls` from the origin: `beams` readings over `fov` radians centred ahead.
    fn cast(walls: &[Wall], beams: usize, fov: f64, range_max: f64) -> Scan {
        let angle_increment = if beams > 1 {
            fov / (beams - 1) as f64
        } else {
            0.0
        };
        let angle_min = -fov / 2.0;
        let ranges = (0..beams)
            .map(|i| {
                let a = angle_min + i as f64 * angle_increment;
                let d = Vector2::new(a.cos(), a.sin());
                walls
                    .iter()
                    .filter_map(|&((x1, y1), (x2, y2))| {
                        let p = Vector2::new(x1, y1);
                        let e = Vector2::new(x2 - x1, y2 - y1);
                        let denom = d.perp(&e);
                        if denom.abs() < 1e-12 {
                            return None;
                        }
                        let t = p.perp(&e) / denom;
                        let u = p.perp(&d) / denom;
                        (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .map(|r| if r.is_finite() { r } else { range_max })
            .collect();
        Scan {
            angle_min,
            angle_increment,
            range_min: 0.02,
            range_max,
            ranges,
        }
    }

    fn of_kind(lms: &[Landmark], kind: LandmarkKind) -> Vec<Landmark> {
        lms.iter().copied().filter(|l| l.kind == kind).collect()
    }

    #[test]
    fn a_wall_ahead_gives_one_wall_with_its_distance_and_length() {
        // A 4 m wall 2 m ahead, from y = -2 to y = 2.
        let scan = cast(&[((2.0, -2.0), (2.0, 2.0))], 361, PI, 8.0);
        let lms = extract(&scan, &LandmarkParams::default());
        let walls = of_kind(&lms, LandmarkKind::Wall);
        assert_eq!(walls.len(), 1, "{lms:?}");
        eprintln!(
            "wall 2 m ahead, 4 m long: distance error {:.4} m, length error {:.4} m",
            walls[0].dist - 2.0,
            walls[0].attr - 4.0
        );
        assert!((walls[0].dist - 2.0).abs() < 0.05, "{:?}", walls[0]);
        assert!(walls[0].angle.abs() < 0.05, "{:?}", walls[0]);
        // The outermost beams that hit are within one beam (0.5 deg) of the wall's ends.
        assert!((walls[0].attr - 4.0).abs() < 0.05, "{:?}", walls[0]);
    }

    #[test]
    fn an_oblique_wall_reports_its_nearest_point() {
        // Wall along x + y = 3: nearest point (1.5, 1.5), 2.121 m at 45 degrees.
        let scan = cast(&[((3.0, 0.0), (0.0, 3.0))], 361, PI, 8.0);
        let walls = of_kind(
            &extract(&scan, &LandmarkParams::default()),
            LandmarkKind::Wall,
        );
        assert_eq!(walls.len(), 1, "{walls:?}");
        assert!((walls[0].dist - 4.5f64.sqrt()).abs() < 0.05, "{walls:?}");
        assert!((walls[0].angle - PI / 4.0).abs() < 0.02, "{walls:?}");
    }

    #[test]
    fn a_box_before_a_wall_gives_discontinuities_at_its_edges() {
        // Back wall 4 m ahead; box face 1.5 m ahead from y = -0.4 to y = 0.4.
        let scan = cast(
            &[((4.0, -6.0), (4.0, 6.0)), ((1.5, -0.4), (1.5, 0.4))],
            361,
            PI,
            8.0,
        );
        let beam = scan.angle_increment;
        let lms = extract(&scan, &LandmarkParams::default());
        let left = of_kind(&lms, LandmarkKind::Left);
        let right = of_kind(&lms, LandmarkKind::Right);
        assert_eq!((left.len(), right.len()), (1, 1), "{lms:?}");
        // Scanning right to left, the box's right edge is where the nearer reading lies on the
        // left of the jump: a `left` discontinuity; its left edge a `right` one.
        let right_edge = (-0.4f64).atan2(1.5);
        let left_edge = 0.4f64.atan2(1.5);
        eprintln!(
            "box edges: left discontinuity {:.3} beams off, right {:.3} beams off",
            (left[0].angle - right_edge).abs() / beam,
            (right[0].angle - left_edge).abs() / beam
        );
        assert!((left[0].angle - right_edge).abs() <= beam, "{left:?}");
        assert!((right[0].angle - left_edge).abs() <= beam, "{right:?}");
        for d in [left[0], right[0]] {
            assert!((d.attr - (4.0 / d.angle.cos() - 1.5 / d.angle.cos())).abs() < 0.05);
            assert!((d.dist - 1.5 / d.angle.cos()).abs() < 0.01);
        }
    }

    #[test]
    fn a_full_circle_scan_finds_a_discontinuity_across_its_seam() {
        // 360 beams of 1 degree from -180: the last beam (179 deg) neighbours the first.
        // Behind the robot, a wall 4 m away (4 m long) and a box 1.5 m away whose edge lies
        // between those two beams.
        let mut scan = cast(&[], 360, 2.0 * PI * 359.0 / 360.0, 8.0);
        scan.angle_min = -PI;
        scan.ranges = (0..360)
            .map(|i| {
                let a = -PI + (i as f64).to_radians();
                let (dx, dy) = (a.cos(), a.sin());
                let box_t = -1.5 / dx;
                let y = box_t * dy;
                if dx < 0.0 && (0.013..=0.8).contains(&y) {
                    box_t
                } else if dx < 0.0 && (-4.0 / dx * dy).abs() <= 2.0 {
                    -4.0 / dx
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        let lms = extract(&scan, &LandmarkParams::default());
        let right = of_kind(&lms, LandmarkKind::Right);
        let left = of_kind(&lms, LandmarkKind::Left);
        assert_eq!((left.len(), right.len()), (1, 1), "{lms:?}");
        // The seam: the nearer reading (179 deg) is the earlier one of the sweep => right.
        assert!(
            (right[0].angle - 179f64.to_radians()).abs() < 1e-9,
            "{right:?}"
        );
        assert!((left[0].angle - (PI - 0.8f64.atan2(1.5))).abs() < 1f64.to_radians());
    }

    #[test]
    fn a_clockwise_scan_keeps_the_left_right_convention() {
        let mut scan = cast(
            &[((4.0, -6.0), (4.0, 6.0)), ((1.5, -0.4), (1.5, 0.4))],
            361,
            PI,
            8.0,
        );
        scan.ranges.reverse();
        scan.angle_min = PI / 2.0;
        scan.angle_increment = -scan.angle_increment;
        let lms = extract(&scan, &LandmarkParams::default());
        let left = of_kind(&lms, LandmarkKind::Left);
        let right = of_kind(&lms, LandmarkKind::Right);
        assert_eq!((left.len(), right.len()), (1, 1), "{lms:?}");
        assert!(left[0].angle < 0.0 && right[0].angle > 0.0, "{lms:?}");
    }

    #[test]
    fn a_corridor_seen_edge_on_gives_no_discontinuities() {
        // Side walls 1 m either side: far ahead the readings along each wall jump by more than
        // 0.20 m from beam to beam, but the surface is continuous. A 5 m range sees the walls
        // at incidences down to 11.5 degrees, above the default grazing angle (below it the
        // rule cannot tell a wall from a jump, a documented limit).
        let corridor = [((-10.0, 1.0), (10.0, 1.0)), ((-10.0, -1.0), (10.0, -1.0))];
        let scan = cast(&corridor, 181, PI, 5.0);
        let count = |params: &LandmarkParams| {
            let lms = extract(&scan, params);
            lms.iter()
                .filter(|l| matches!(l.kind, LandmarkKind::Left | LandmarkKind::Right))
                .count()
        };
        assert_eq!(count(&LandmarkParams::default()), 0);
        let papers_rule = LandmarkParams {
            grazing_angle: 0.0,
            ..LandmarkParams::default()
        };
        assert!(count(&papers_rule) > 4);
    }

    #[test]
    fn the_corner_of_a_room_gives_a_corner_landmark() {
        // Walls x = 3 and y = 2 meet at (3, 2).
        let scan = cast(
            &[((3.0, -5.0), (3.0, 2.0)), ((3.0, 2.0), (-5.0, 2.0))],
            361,
            PI,
            8.0,
        );
        let lms = extract(&scan, &LandmarkParams::default());
        let corners = of_kind(&lms, LandmarkKind::Corner);
        assert_eq!(corners.len(), 1, "{lms:?}");
        let c = corners[0];
        let at = Vector2::new(c.dist * c.angle.cos(), c.dist * c.angle.sin());
        eprintln!(
            "room corner: {:.4} m from the true corner",
            (at - Vector2::new(3.0, 2.0)).norm()
        );
        assert!((at - Vector2::new(3.0, 2.0)).norm() < 0.10, "{c:?}");
        assert_eq!(c.attr, 0.0);
        assert_eq!(of_kind(&lms, LandmarkKind::Wall).len(), 2, "{lms:?}");
    }

    #[test]
    fn works_for_the_usual_beam_counts_and_fields_of_view() {
        let room = [
            ((3.0, -3.0), (3.0, 3.0)),
            ((3.0, 3.0), (-3.0, 3.0)),
            ((-3.0, 3.0), (-3.0, -3.0)),
            ((-3.0, -3.0), (3.0, -3.0)),
        ];
        for (beams, fov) in [
            (180, PI * 179.0 / 180.0),
            (181, PI),
            (360, 2.0 * PI * 359.0 / 360.0),
            (361, PI),
            (361, 4.0 / 3.0 * PI),
        ] {
            let lms = extract(&cast(&room, beams, fov, 8.0), &LandmarkParams::default());
            assert!(
                of_kind(&lms, LandmarkKind::Wall).len() >= 2,
                "{beams} beams over {fov}: {lms:?}"
            );
            assert!(
                !of_kind(&lms, LandmarkKind::Corner).is_empty(),
                "{beams} beams over {fov}: {lms:?}"
            );
        }
    }

    #[test]
    fn invalid_readings_are_skipped() {
        let mut scan = cast(&[((2.0, -2.0), (2.0, 2.0))], 361, PI, 8.0);
        let clean = extract(&scan, &LandmarkParams::default());
        // Poison a few beams inside the wall with every kind of invalid reading; a single
        // missing beam must not break the wall or create discontinuities.
        for (i, r) in [
            (100, f64::NAN),
            (150, f64::INFINITY),
            (200, -1.0),
            (250, 0.0),
            (300, 8.0),
        ] {
            scan.ranges[i] = r;
        }
        let poisoned = extract(&scan, &LandmarkParams::default());
        assert_eq!(of_kind(&poisoned, LandmarkKind::Wall).len(), 1);
        assert_eq!(poisoned.len(), clean.len(), "{poisoned:?}");
    }

    #[test]
    fn a_degenerate_scan_gives_nothing() {
        for scan in [
            Scan::default(),
            Scan {
                angle_min: f64::NAN,
                angle_increment: 0.01,
                range_min: 0.0,
                range_max: 8.0,
                ranges: vec![1.0; 50],
            },
            Scan {
                angle_min: 0.0,
                angle_increment: 0.0,
                range_min: 0.0,
                range_max: 8.0,
                ranges: vec![1.0; 50],
            },
        ] {
            let lms = extract(&scan, &LandmarkParams::default());
            assert!(lms.iter().all(|l| l.kind != LandmarkKind::Wall), "{lms:?}");
        }
    }

    #[test]
    fn reusing_the_buffers_gives_the_same_answer() {
        let params = LandmarkParams::default();
        let a = cast(
            &[((2.0, -2.0), (2.0, 2.0)), ((1.0, -0.3), (1.0, 0.3))],
            361,
            PI,
            8.0,
        );
        let b = cast(
            &[((3.0, -5.0), (3.0, 2.0)), ((3.0, 2.0), (-5.0, 2.0))],
            181,
            PI,
            8.0,
        );
        let mut scratch = Scratch::default();
        let mut out = Vec::new();
        extract_into(&a, &params, &mut scratch, &mut out);
        extract_into(&b, &params, &mut scratch, &mut out);
        assert_eq!(out, extract(&b, &params));
        extract_into(&a, &params, &mut scratch, &mut out);
        assert_eq!(out, extract(&a, &params));
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 512,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x3079),
            ..ProptestConfig::default()
        })]

        #[test]
        fn never_panics_and_gives_finite_landmarks(
            ranges in proptest::collection::vec(
                prop_oneof![
                    -1.0f64..10.0,
                    Just(f64::NAN),
                    Just(f64::INFINITY),
                    Just(f64::NEG_INFINITY),
                ],
                0..400,
            ),
            angle_min in -4.0f64..4.0,
            angle_increment in -0.05f64..0.05,
            range_min in -1.0f64..1.0,
            range_max in 0.0f64..12.0,
        ) {
            let scan = Scan { angle_min, angle_increment, range_min, range_max, ranges };
            for l in extract(&scan, &LandmarkParams::default()) {
                prop_assert!(l.dist.is_finite() && l.angle.is_finite() && l.attr.is_finite());
                prop_assert!(l.dist >= 0.0 && l.attr >= 0.0);
            }
        }
    }
}
