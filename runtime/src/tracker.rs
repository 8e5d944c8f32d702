//! Moving landmarks: which clusters of laser returns moved since an earlier scan.
//!
//! The [`Tracker`] keeps the last second or so of scans with the robot's pose at each, and
//! compares every new scan with the one [`TrackerParams::baseline`] seconds older, after
//! odometry compensation (both scans are put in one frame through the poses). At 10 Hz a
//! person or a robot walking at 0.3 m/s moves 3 cm from one scan to the next, which is laser
//! noise; over half a second it moves 15 cm, which is not.
//!
//! The evidence is free-space violation, which a wall cannot give however the robot moves:
//!
//! * a reading of the new scan lies clearly (by [`TrackerParams::margin`]) in front of what the
//!   old scan saw along the same line of sight from where the robot was then: the old beams
//!   went through that place, so something came into it;
//! * a reading of the old scan lies clearly in front of what the new scan sees along its line of
//!   sight: something left that place, and the new readings within
//!   [`TrackerParams::gate`] of it and no more than the gate behind what the old scan saw
//!   (where the thing went, not the wall it revealed) count as evidence.
//!
//! A reading with a reading of the other scan within [`TrackerParams::explained`] is a static
//! surface seen again and never evidence, nor is one on a surface seen nearly edge on (under 10
//! degrees of incidence, where a little pose error changes ranges a lot), so the nearest point sliding along a wall as the
//! robot drives, or a wall revealed behind a person, does not make the wall move. Evidence is
//! counted per **cluster** (the runs between discontinuities of [`crate::landmarks`]): a cluster
//! no wider than [`TrackerParams::max_extent`] (people and robots, not walls) with at least
//! [`TrackerParams::min_points`] readings of evidence making [`TrackerParams::min_share`] of
//! its readings is moving. Its moving landmark is at its nearest reading with evidence (a
//! person standing before a wall may share the wall's cluster) and replaces the obstacle
//! landmark there if there is one; `attr` is the cluster's extent.
//!
//! The tracker does no I/O and, once its buffers have grown, no allocation; the simulator's
//! perception and the abstraction of recorded logs both use it through [`Tracker::perceive`],
//! so a program sees the same landmarks in simulation and in a recorded trace.

use crate::landmarks::{extract_into, Cluster, LandmarkParams, ScanPoint, Scratch};
use crate::{Landmark, LandmarkKind, Pose, Scan};
use nalgebra::Vector2;
use std::collections::VecDeque;

/// Whether an obstacle is close behind the robot: nearer than `rear_distance` metres to its
/// centre, in the sector less than 45 degrees from straight back.
///
/// A sonar ring covers the back half of the robot, as the simulator's does: transducer `i` of
/// `n` faces `pi/2 + pi * i / (n - 1)` (from the left side round the back to the right side; a
/// single one faces straight back). Without sonar the laser is used where it covers that
/// sector (360-degree scans), else the answer is false. Shared by the abstraction of recorded
/// traces and the standalone controller (`trp build`), so both see the same `rear`.
pub fn rear_obstacle(scan: &Scan, sonar: Option<&[f64]>, rear_distance: f64) -> bool {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let wrap = |a: f64| {
        let w = a.rem_euclid(2.0 * PI);
        if w > PI {
            w - 2.0 * PI
        } else {
            w
        }
    };
    let behind = |bearing: f64| PI - wrap(bearing).abs() < FRAC_PI_4 - 1e-9;
    let near = |r: f64| r.is_finite() && r > 0.0 && r < rear_distance;
    match sonar {
        Some(ring) if !ring.is_empty() => {
            let n = ring.len();
            ring.iter().enumerate().any(|(i, &r)| {
                let bearing = if n > 1 {
                    FRAC_PI_2 + PI * i as f64 / (n - 1) as f64
                } else {
                    PI
                };
                behind(bearing) && near(r)
            })
        }
        _ => (0..scan.ranges.len()).any(|i| {
            scan.is_valid(i)
                && behind(scan.angle(i))
                && scan.ranges.get(i).is_some_and(|&r| near(r))
        }),
    }
}

/// Parameters of the moving-landmark test. [`Default`] gives the documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerParams {
    /// Age of the scan a new one is compared with, seconds. Default 0.5 (15 cm at a walking
    /// pace of 0.3 m/s, five times the simulated laser's noise).
    pub baseline: f64,
    /// How far in front of what the other scan saw along the same line of sight a reading must
    /// lie to be evidence of motion, metres. Default 0.08.
    pub margin: f64,
    /// A reading with a reading of the other scan this close is a static surface, metres.
    /// Default 0.05.
    pub explained: f64,
    /// New readings within this of a place an old reading left are where the thing went,
    /// metres. Default 0.3 (0.6 m/s over the baseline).
    pub gate: f64,
    /// Fewest readings of evidence a moving cluster has. Default 3.
    pub min_points: usize,
    /// Least share of a moving cluster's readings that are evidence. Default 0.4.
    pub min_share: f64,
    /// Widest cluster that may move, metres (people and robots; never a wall). Default 1.2.
    pub max_extent: f64,
    /// Most moving landmarks in one scan (the nearest win). Default 8.
    pub max_moving: usize,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            baseline: 0.5,
            margin: 0.08,
            explained: 0.05,
            gate: 0.3,
            min_points: 3,
            min_share: 0.4,
            max_extent: 1.2,
            max_moving: 8,
        }
    }
}

/// Most scans kept: a bound on memory when the clock stands still or the scan rate is high.
const MAX_FRAMES: usize = 64;

/// One remembered scan: when, where the robot was, and what it read.
#[derive(Debug, Clone, Default)]
struct Frame {
    t: f64,
    pose: Pose,
    scan: Scan,
    /// The valid readings as points in the robot frame of this scan.
    points: Vec<Vector2<f64>>,
}

/// Perception with memory: landmark extraction and the moving-landmark test, scan after scan.
/// Create one per robot (or per episode) and feed it every scan in time order.
#[derive(Debug, Default, Clone)]
pub struct Tracker {
    pub params: TrackerParams,
    scratch: Scratch,
    frames: VecDeque<Frame>,
    /// Frames dropped from `frames`, kept for reuse of their buffers.
    spare: Vec<Frame>,
    /// Per current reading: evidence of motion.
    evidence: Vec<bool>,
    /// Old readings that were vacated, in the current robot frame, by bearing.
    vacated: ByBearing,
    /// The reference frame's readings in the current robot frame, by bearing.
    reference: ByBearing,
    /// Moving clusters of the current scan as `(distance, reading)`: the nearest reading with
    /// evidence of each.
    moving: Vec<(f64, usize)>,
}

impl Tracker {
    pub fn new(params: TrackerParams) -> Self {
        Self {
            params,
            ..Self::default()
        }
    }

    /// Forget every scan seen (a new episode, or a jump in the trace).
    pub fn reset(&mut self) {
        while let Some(f) = self.frames.pop_front() {
            self.spare.push(f);
        }
    }

    /// The landmarks of `scan`, taken at time `t` (seconds) from `pose` (the robot's pose in any
    /// fixed frame: odometry or localisation), into `out`: those of
    /// [`crate::landmarks::extract_into`], with the clusters seen to move since the scan
    /// [`TrackerParams::baseline`] seconds earlier as [`LandmarkKind::Moving`]. A time that does
    /// not go forward, or a pose or time that is not finite, starts the memory afresh.
    pub fn perceive(
        &mut self,
        t: f64,
        pose: Pose,
        scan: &Scan,
        params: &LandmarkParams,
        out: &mut Vec<Landmark>,
    ) {
        extract_into(scan, params, &mut self.scratch, out);
        let usable = t.is_finite() && pose.x.is_finite() && pose.y.is_finite();
        let usable = usable && pose.theta.is_finite();
        if !usable || self.frames.back().is_some_and(|f| f.t >= t) {
            self.reset();
        }
        if !usable {
            return;
        }
        if let Some(r) = self.reference_index(t) {
            self.mark_moving(r, pose, scan, out);
        }
        self.remember(t, pose, scan);
    }

    /// The frame to compare a scan at `t` with: the newest at least a baseline older, else
    /// the oldest one.
    fn reference_index(&self, t: f64) -> Option<usize> {
        let old_enough = self
            .frames
            .iter()
            .rposition(|f| f.t <= t - self.params.baseline);
        old_enough.or(if self.frames.is_empty() {
            None
        } else {
            Some(0)
        })
    }

    fn remember(&mut self, t: f64, pose: Pose, scan: &Scan) {
        // Frames older than the newest one a baseline before `t` are never needed again.
        if let Some(keep) = self.reference_index(t) {
            for _ in 0..keep {
                if let Some(f) = self.frames.pop_front() {
                    self.spare.push(f);
                }
            }
        }
        while self.frames.len() >= MAX_FRAMES {
            if let Some(f) = self.frames.pop_front() {
                self.spare.push(f);
            }
        }
        let mut frame = self.spare.pop().unwrap_or_default();
        frame.t = t;
        frame.pose = pose;
        frame.scan.angle_min = scan.angle_min;
        frame.scan.angle_increment = scan.angle_increment;
        frame.scan.range_min = scan.range_min;
        frame.scan.range_max = scan.range_max;
        frame.scan.ranges.clear();
        frame.scan.ranges.extend_from_slice(&scan.ranges);
        frame.points.clear();
        // Room for every beam, so a recycled frame never grows on a scan with more returns.
        frame.points.reserve(scan.ranges.len());
        frame
            .points
            .extend(self.scratch.points.iter().map(|p: &ScanPoint| p.p));
        self.frames.push_back(frame);
        // Room for every frame in `spare`, so a reset (which moves them all there) never grows it.
        let frames = self.frames.len();
        if self.spare.capacity() < frames {
            self.spare.reserve(frames - self.spare.len());
        }
    }

    /// Set the evidence of the current readings against frame `r`, then mark the moving
    /// clusters' landmarks.
    fn mark_moving(&mut self, r: usize, pose: Pose, scan: &Scan, out: &mut Vec<Landmark>) {
        let Some(old) = self.frames.get(r) else {
            return;
        };
        let p = &self.params;
        let points = &self.scratch.points;
        // Current robot frame -> old robot frame, and back.
        let to_old = relative(old.pose, pose);
        let to_new = relative(pose, old.pose);
        self.reference
            .rebuild(old.points.iter().map(|q| to_new.apply(*q)));
        // Old readings the new scan sees through.
        let reference = &self.reference;
        self.vacated.rebuild(
            reference
                .points()
                .filter(|q| in_free_space(scan, *q, p.margin)),
        );
        self.evidence.clear();
        for (i, pt) in points.iter().enumerate() {
            // A surface seen nearly edge on changes range fast with bearing: a little pose
            // error there looks like motion, so it gives no evidence.
            if grazing(points, i) {
                self.evidence.push(false);
                continue;
            }
            let in_old = to_old.apply(pt.p);
            let entered = in_free_space(&old.scan, in_old, p.margin);
            // Where a thing that left went: near the place it left, and hidden in the old scan
            // by no more than the gate (a wall revealed behind a person lies farther back).
            let follows = || {
                behind(&old.scan, in_old).is_some_and(|b| b <= p.gate)
                    && self.vacated.any_within(pt.p, p.gate)
            };
            let candidate = entered || follows();
            let static_surface = || self.reference.any_within(pt.p, p.explained);
            self.evidence.push(candidate && !static_surface());
        }
        self.moving.clear();
        for cluster in &self.scratch.clusters {
            if cluster.extent > p.max_extent {
                continue;
            }
            let (n, e, nearest) = count(cluster, &self.evidence, points);
            if e >= p.min_points && e as f64 >= p.min_share * n as f64 {
                if let Some(near) = nearest.and_then(|k| points.get(k)) {
                    self.moving
                        .push((near.range, nearest.unwrap_or(cluster.nearest)));
                }
            }
        }
        if self.moving.len() > p.max_moving {
            self.moving
                .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            self.moving.truncate(p.max_moving);
            self.moving.sort_unstable_by_key(|&(_, c)| c);
        }
        for &(_, k) in &self.moving {
            let Some(near) = points.get(k) else {
                continue;
            };
            let Some(cluster) = self.scratch.clusters.iter().find(|c| contains(c, k)) else {
                continue;
            };
            let own = out.iter_mut().find(|l| {
                l.kind == LandmarkKind::Obstacle && l.dist == near.range && l.angle == near.angle
            });
            match own {
                Some(l) => l.kind = LandmarkKind::Moving,
                None => out.push(Landmark {
                    dist: near.range,
                    angle: near.angle,
                    attr: cluster.extent,
                    kind: LandmarkKind::Moving,
                }),
            }
        }
    }
}

/// Points of the plane sorted by bearing from the origin (the robot), for the question the
/// moving-landmark test asks of every candidate reading: is any of them within `d` of `p`?
/// Every point within `d` of a `p` at range `r > d` lies within `asin(d / r)` of `p`'s
/// bearing, so a binary search and a walk over that window answer it, where a scan over all
/// the points did before (a few hundred per candidate; most of the tracker's time on FR079).
#[derive(Debug, Default, Clone)]
struct ByBearing {
    /// `(bearing in [-π, π], point)`, by bearing.
    items: Vec<(f64, Vector2<f64>)>,
}

impl ByBearing {
    fn rebuild(&mut self, points: impl Iterator<Item = Vector2<f64>>) {
        self.items.clear();
        self.items.extend(points.map(|q| (q.y.atan2(q.x), q)));
        self.items.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    }

    fn points(&self) -> impl Iterator<Item = Vector2<f64>> + '_ {
        self.items.iter().map(|&(_, q)| q)
    }

    /// Whether a point lies within `d` of `p`: the same answer as a scan over all of them.
    fn any_within(&self, p: Vector2<f64>, d: f64) -> bool {
        let d2 = d * d;
        let near = |&(_, q): &(f64, Vector2<f64>)| (q - p).norm_squared() <= d2;
        let r = p.norm();
        if !(r > d && r.is_finite() && d >= 0.0) {
            // The disc round `p` holds the robot (or the numbers are odd): every bearing.
            return self.items.iter().any(near);
        }
        // Widened by a hair so that rounding never drops a point at the window's edge.
        let half = (d / r).asin() + 1e-9;
        let b = p.y.atan2(p.x);
        let window = |lo: f64, hi: f64| {
            let start = self.items.partition_point(|&(a, _)| a < lo);
            self.items
                .get(start..)
                .unwrap_or_default()
                .iter()
                .take_while(|&&(a, _)| a <= hi)
                .any(near)
        };
        let (pi, tau) = (std::f64::consts::PI, std::f64::consts::TAU);
        // The window may run over the seam at ±π.
        window(b - half, b + half)
            || (b - half < -pi && window(b - half + tau, pi))
            || (b + half > pi && window(-pi, b + half - tau))
    }
}

/// Whether reading `i` lies on a surface seen at less than 10 degrees of incidence, judged by
/// its neighbours (range change per radian of bearing over 5.67 times the range).
fn grazing(points: &[ScanPoint], i: usize) -> bool {
    let (Some(a), Some(b)) = (points.get(i.wrapping_sub(1)), points.get(i + 1)) else {
        return false;
    };
    let (Some(here), dphi) = (points.get(i), (b.angle - a.angle).abs()) else {
        return false;
    };
    let slope = (b.range - a.range).abs() / dphi.max(f64::MIN_POSITIVE);
    slope > here.range / 10f64.to_radians().tan()
}

/// Readings of `cluster`, how many of them have evidence, and the nearest of those (where the
/// moving landmark goes: a person standing before a wall may share its cluster).
fn count(
    cluster: &Cluster,
    evidence: &[bool],
    points: &[ScanPoint],
) -> (usize, usize, Option<usize>) {
    let (mut n, mut e, mut nearest) = (0, 0, None::<usize>);
    let end = evidence.len().saturating_sub(1);
    // A wrapping cluster runs to the end, then on from the start.
    let wraps = cluster.first > cluster.last;
    let head = cluster.first..=if wraps { end } else { cluster.last };
    let tail = wraps.then_some(0..=cluster.last);
    for k in head.chain(tail.into_iter().flatten()) {
        let (Some(&ev), Some(pt)) = (evidence.get(k), points.get(k)) else {
            continue;
        };
        n += 1;
        if ev {
            e += 1;
            if nearest
                .and_then(|j| points.get(j))
                .is_none_or(|q| pt.range < q.range)
            {
                nearest = Some(k);
            }
        }
    }
    (n, e, nearest)
}

/// Whether reading `k` belongs to `cluster`.
fn contains(cluster: &Cluster, k: usize) -> bool {
    if cluster.first <= cluster.last {
        (cluster.first..=cluster.last).contains(&k)
    } else {
        k >= cluster.first || k <= cluster.last
    }
}

/// A rigid transform of the plane: rotation by `cos, sin` then translation.
#[derive(Debug, Clone, Copy)]
struct Rigid {
    cos: f64,
    sin: f64,
    t: Vector2<f64>,
}

impl Rigid {
    fn apply(&self, p: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            self.cos * p.x - self.sin * p.y + self.t.x,
            self.sin * p.x + self.cos * p.y + self.t.y,
        )
    }
}

/// The transform taking points of the robot frame at `from` into the robot frame at `to`.
fn relative(to: Pose, from: Pose) -> Rigid {
    let dtheta = from.theta - to.theta;
    let (sin, cos) = dtheta.sin_cos();
    let (st, ct) = to.theta.sin_cos();
    let (dx, dy) = (from.x - to.x, from.y - to.y);
    Rigid {
        cos,
        sin,
        t: Vector2::new(ct * dx + st * dy, -st * dx + ct * dy),
    }
}

/// Whether `q` (in the robot frame of `scan`) lies more than `margin` in front of what `scan`
/// saw along its line of sight, by the beam nearest to its bearing and both neighbours (so a
/// place at the edge of a surface is not taken for free space): all three must have seen
/// farther. A beam with no return saw free space to the maximum range; an invalid reading
/// (below the minimum range, not a number) and a bearing outside the field of view say
/// nothing.
fn in_free_space(scan: &Scan, q: Vector2<f64>, margin: f64) -> bool {
    sight(scan, q).is_some_and(|(rho, nearest, _)| rho < nearest - margin)
}

/// How far behind what `scan` saw along its line of sight `q` lies: `q`'s range less the
/// farthest of the three readings round its bearing (negative in front of them); `None` where
/// the scan says nothing.
fn behind(scan: &Scan, q: Vector2<f64>) -> Option<f64> {
    sight(scan, q).map(|(rho, _, farthest)| rho - farthest)
}

/// `q`'s range, and the nearest and farthest of the readings of the beam nearest to its
/// bearing and both neighbours, as [`in_free_space`] reads them.
fn sight(scan: &Scan, q: Vector2<f64>) -> Option<(f64, f64, f64)> {
    let n = scan.ranges.len();
    let step = scan.angle_increment;
    if n == 0 || !(step.is_finite() && step != 0.0 && scan.angle_min.is_finite()) {
        return None;
    }
    let rho = q.norm();
    if !(rho.is_finite() && rho > 0.0) {
        return None;
    }
    let tau = std::f64::consts::TAU;
    let full = (n as f64 * step.abs() - tau).abs() < 0.5 * step.abs();
    // Beams sweep from `angle_min` in the direction of `step`'s sign.
    let bearing = q.y.atan2(q.x);
    let swept = if step > 0.0 {
        bearing - scan.angle_min
    } else {
        scan.angle_min - bearing
    };
    let k = (swept.rem_euclid(tau) / step.abs()).round();
    if !k.is_finite() || k < 0.0 {
        return None;
    }
    // Beam `k` may be one past the end in a full circle (the seam) or out of view.
    let k = k as usize;
    let seen = |i: isize| -> Option<f64> {
        let i = if full {
            i.rem_euclid(n as isize) as usize
        } else if i < 0 || i as usize >= n {
            // A neighbour out of view: judge by the beams that exist.
            return Some(f64::INFINITY);
        } else {
            i as usize
        };
        let r = *scan.ranges.get(i)?;
        if r.is_finite() && r >= scan.range_max {
            Some(scan.range_max)
        } else if r.is_finite() && r > 0.0 && r >= scan.range_min {
            Some(r)
        } else if r == f64::INFINITY {
            Some(scan.range_max)
        } else {
            None
        }
    };
    if !full && k >= n {
        return None;
    }
    let k = k as isize;
    let (mut nearest, mut farthest) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in [k - 1, k, k + 1] {
        let r = seen(i)?;
        nearest = nearest.min(r);
        if r.is_finite() {
            farthest = farthest.max(r);
        }
    }
    (nearest.is_finite() && farthest.is_finite()).then_some((rho, nearest, farthest))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A 181-beam half-circle scan from `pose` in a world of a wall along x = 5 (y in -5..5)
    /// and, when given, a disc of radius 0.25 at `disc`.
    fn scan_at(pose: Pose, disc: Option<(f64, f64)>) -> Scan {
        let ranges = (0..181)
            .map(|i| {
                let a = pose.theta - PI / 2.0 + (i as f64).to_radians();
                let (dx, dy) = (a.cos(), a.sin());
                let mut best = f64::INFINITY;
                if dx.abs() > 1e-12 {
                    let t = (5.0 - pose.x) / dx;
                    let y = pose.y + t * dy;
                    if t > 0.0 && (-5.0..=5.0).contains(&y) {
                        best = t;
                    }
                }
                if let Some((cx, cy)) = disc {
                    let (ox, oy) = (pose.x - cx, pose.y - cy);
                    let b = ox * dx + oy * dy;
                    let c = ox * ox + oy * oy - 0.0625;
                    let h = b * b - c;
                    if h >= 0.0 {
                        let t = -b - h.sqrt();
                        if t > 0.0 {
                            best = best.min(t);
                        }
                    }
                }
                best.min(8.0)
            })
            .collect();
        Scan {
            angle_min: -PI / 2.0,
            angle_increment: 1f64.to_radians(),
            range_min: 0.02,
            range_max: 8.0,
            ranges,
        }
    }

    fn kinds(lms: &[Landmark], kind: LandmarkKind) -> usize {
        lms.iter().filter(|l| l.kind == kind).count()
    }

    #[test]
    fn a_driving_robot_sees_no_moving_wall_and_a_walking_disc_moves() {
        let mut tracker = Tracker::default();
        let params = LandmarkParams::default();
        let mut out = Vec::new();
        for i in 0..30 {
            let t = i as f64 * 0.1;
            // The robot drives forward and turns a little; the disc crosses in front of it.
            let pose = Pose {
                x: 0.03 * i as f64,
                y: 0.0,
                theta: 0.01 * i as f64,
            };
            let disc = (3.0, -1.5 + 0.05 * i as f64);
            tracker.perceive(t, pose, &scan_at(pose, Some(disc)), &params, &mut out);
            if i >= 5 {
                assert_eq!(kinds(&out, LandmarkKind::Moving), 1, "tick {i}: {out:?}");
                let m = out.iter().find(|l| l.kind == LandmarkKind::Moving).unwrap();
                let world = (
                    pose.x + m.dist * (pose.theta + m.angle).cos(),
                    pose.y + m.dist * (pose.theta + m.angle).sin(),
                );
                let off = ((world.0 - disc.0).hypot(world.1 - disc.1) - 0.25).abs();
                assert!(off < 0.01, "tick {i}: the moving landmark is on the disc");
            }
        }
        // The same drive with the disc standing still: nothing moves.
        let mut tracker = Tracker::default();
        for i in 0..30 {
            let pose = Pose {
                x: 0.03 * i as f64,
                y: 0.02 * i as f64,
                theta: -0.02 * i as f64,
            };
            let scan = scan_at(pose, Some((3.0, 0.5)));
            tracker.perceive(i as f64 * 0.1, pose, &scan, &params, &mut out);
            assert_eq!(kinds(&out, LandmarkKind::Moving), 0, "tick {i}: {out:?}");
        }
    }

    #[test]
    fn a_disc_walking_away_is_moving() {
        let mut tracker = Tracker::default();
        let params = LandmarkParams::default();
        let mut out = Vec::new();
        for i in 0..20 {
            let pose = Pose::default();
            let scan = scan_at(pose, Some((1.0 + 0.03 * i as f64, 0.2)));
            tracker.perceive(i as f64 * 0.1, pose, &scan, &params, &mut out);
            if i >= 5 {
                assert_eq!(kinds(&out, LandmarkKind::Moving), 1, "tick {i}: {out:?}");
            }
        }
    }

    #[test]
    fn time_going_back_forgets_and_odd_input_does_not_panic() {
        let mut tracker = Tracker::default();
        let params = LandmarkParams::default();
        let mut out = Vec::new();
        let scan = scan_at(Pose::default(), Some((2.0, 0.0)));
        for t in [0.0, 1.0, 0.5, f64::NAN, 2.0, 2.0, f64::INFINITY, 3.0] {
            tracker.perceive(t, Pose::default(), &scan, &params, &mut out);
            assert_eq!(kinds(&out, LandmarkKind::Moving), 0);
            assert!(tracker.frames.len() <= 2);
        }
        let odd = Pose {
            x: f64::NAN,
            y: 0.0,
            theta: 0.0,
        };
        tracker.perceive(4.0, odd, &scan, &params, &mut out);
        assert!(tracker.frames.is_empty());
        for _ in 0..200 {
            tracker.perceive(5.0, Pose::default(), &Scan::default(), &params, &mut out);
        }
        assert!(tracker.frames.len() <= MAX_FRAMES);
    }

    proptest::proptest! {
        /// The bearing-sorted search answers as a scan over every point does, for points and
        /// queries anywhere (round the seam at ±π, at the robot, far off).
        #[test]
        fn the_bearing_search_is_the_linear_search(
            pts in proptest::collection::vec((-6.0f64..6.0, -6.0f64..6.0), 0..80),
            queries in proptest::collection::vec((-6.0f64..6.0, -6.0f64..6.0, 0.0f64..1.5), 1..40),
        ) {
            let points: Vec<Vector2<f64>> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
            let mut sorted = ByBearing::default();
            sorted.rebuild(points.iter().copied());
            for &(x, y, d) in &queries {
                let p = Vector2::new(x, y);
                let linear = points.iter().any(|q| (q - p).norm_squared() <= d * d);
                proptest::prop_assert_eq!(sorted.any_within(p, d), linear, "p {:?} d {}", p, d);
                // A query placed exactly at distance d of a point, and just past it.
                if let Some(q) = points.first() {
                    let dir = Vector2::new(x.cos(), x.sin());
                    for at in [*q + dir * d, *q + dir * (d * 1.000001 + 1e-9)] {
                        let linear = points.iter().any(|q| (q - at).norm_squared() <= d * d);
                        proptest::prop_assert_eq!(sorted.any_within(at, d), linear);
                    }
                }
            }
        }
    }

    #[test]
    fn the_relative_transform_round_trips() {
        let a = Pose {
            x: 1.0,
            y: -2.0,
            theta: 0.7,
        };
        let b = Pose {
            x: -0.5,
            y: 3.0,
            theta: -2.1,
        };
        let p = Vector2::new(0.3, 1.9);
        let back = relative(b, a).apply(relative(a, b).apply(p));
        assert!((back - p).norm() < 1e-12);
        // A point 1 m ahead of `b` seen from `a`: b's position plus its heading, in a's frame.
        let q = relative(a, b).apply(Vector2::new(1.0, 0.0));
        let world = (b.x + b.theta.cos(), b.y + b.theta.sin());
        let (s, c) = a.theta.sin_cos();
        let expect = Vector2::new(
            c * (world.0 - a.x) + s * (world.1 - a.y),
            -s * (world.0 - a.x) + c * (world.1 - a.y),
        );
        assert!((q - expect).norm() < 1e-12);
    }
}
