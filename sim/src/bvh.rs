//! A flat bounding-volume hierarchy over wall segments: ray casts and nearest-distance queries
//! in O(log n) per query for vector worlds.
//!
//! Built top-down by splitting at the median centroid along the longer axis; nodes live in one
//! `Vec` (children of node `i` are stored contiguously) so traversal is cache-friendly and needs
//! no pointers.

use crate::geometry::{pt, Aabb, Segment};
use trp_runtime::Point;

const LEAF_SIZE: usize = 4;

#[derive(Debug, Clone)]
struct Node {
    bounds: Aabb,
    /// Leaf: index of the first segment; inner: index of the left child (right is `+ 1`).
    first: u32,
    /// Number of segments of a leaf; 0 for inner nodes.
    count: u32,
}

/// Rays from one origin at evenly spaced angles: `dirs[k]` is the unit direction at world
/// angle `first + k * step`; ranges are wanted up to `max`.
#[derive(Debug, Clone, Copy)]
pub struct Fan<'a> {
    pub origin: Point,
    pub dirs: &'a [Point],
    pub first: f64,
    pub step: f64,
    pub max: f64,
}

/// The hierarchy; segments are reordered so each leaf owns a contiguous run.
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    segments: Vec<Segment>,
}

impl Bvh {
    pub fn new(mut segments: Vec<Segment>) -> Self {
        let mut nodes = Vec::with_capacity(2 * segments.len() / LEAF_SIZE + 1);
        if !segments.is_empty() {
            nodes.push(Node {
                bounds: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            let len = segments.len();
            build(&mut nodes, &mut segments, 0, 0, len);
        }
        Bvh { nodes, segments }
    }

    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The distance along the ray from `origin` in unit direction `dir` to the first segment,
    /// if one is closer than `max`.
    pub fn cast(&self, origin: Point, dir: Point, max: f64) -> Option<f64> {
        let root = self.nodes.first()?;
        let inv = pt(1.0 / dir.x, 1.0 / dir.y);
        let mut best = max;
        let mut hit = false;
        // Each entry carries the distance at which the ray enters the node's box, computed
        // once when it was pushed; a node entered beyond the best hit so far is skipped.
        let mut stack = [(0u32, 0.0f64); 64];
        let entry = root.bounds.ray_entry(origin, inv, best)?;
        stack[0] = (0, entry);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, entry) = stack[top];
            if entry > best {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                let run = node.first as usize..(node.first + node.count) as usize;
                for seg in &self.segments[run] {
                    if let Some(t) = seg.ray_hit(origin, dir) {
                        if t < best {
                            best = t;
                            hit = true;
                        }
                    }
                }
                continue;
            }
            let left = node.first;
            let dl = self.nodes[left as usize]
                .bounds
                .ray_entry(origin, inv, best);
            let dr = self.nodes[left as usize + 1]
                .bounds
                .ray_entry(origin, inv, best);
            // Push the farther child first so the nearer one is visited first and `best`
            // shrinks early. The depth is log2(n), far below the stack's 64.
            let mut push = |i: u32, d: Option<f64>| {
                if let Some(d) = d {
                    if top < stack.len() {
                        stack[top] = (i, d);
                        top += 1;
                    }
                }
            };
            if dl.unwrap_or(f64::INFINITY) <= dr.unwrap_or(f64::INFINITY) {
                push(left + 1, dr);
                push(left, dl);
            } else {
                push(left, dl);
                push(left + 1, dr);
            }
        }
        hit.then_some(best)
    }

    /// Cast a fan of rays from one origin (a laser scan) at once: `dirs[k]` is the unit
    /// direction of ray `k`, at world angle `first + k * step`. Each `out[k]` is lowered to
    /// the nearest hit. The hierarchy culls segments beyond `max`; each remaining segment is
    /// tested only against the rays inside the angle it subtends, so a scan costs about
    /// (rays x segments in view) intersection tests instead of a traversal per ray. Exact: the
    /// same intersection test as [`Bvh::cast`], over a one-ray margin each side.
    pub fn cast_fan(&self, fan: &Fan<'_>, out: &mut [f64], scratch: &mut Vec<u32>) {
        use std::f64::consts::{PI, TAU};
        let Fan {
            origin,
            dirs,
            first,
            step,
            max,
        } = *fan;
        scratch.clear();
        self.near(origin, max, scratch);
        let n = dirs.len().min(out.len());
        if n == 0 || step <= 0.0 {
            return;
        }
        let span = step * (n - 1) as f64;
        for &si in scratch.iter() {
            let seg = &self.segments[si as usize];
            let a0 = ((seg.a.y - origin.y).atan2(seg.a.x - origin.x) - first).rem_euclid(TAU);
            let a1 = ((seg.b.y - origin.y).atan2(seg.b.x - origin.x) - first).rem_euclid(TAU);
            // A segment not through the origin subtends less than half a turn: the short arc.
            let d = (a1 - a0).rem_euclid(TAU);
            let (lo, width) = if d <= PI { (a0, d) } else { (a1, TAU - d) };
            // The arc may also be reached going round once (it starts "behind" the fan).
            for lo in [lo, lo - TAU] {
                let hi = lo + width;
                if hi < -step || lo > span + step {
                    continue;
                }
                let k0 = ((lo / step).floor() - 1.0).max(0.0) as usize;
                let k1 = (((hi / step).ceil() + 1.0).max(0.0) as usize).min(n - 1);
                for k in k0..=k1 {
                    if let Some(t) = seg.ray_hit(origin, dirs[k]) {
                        if t < out[k] {
                            out[k] = t;
                        }
                    }
                }
            }
        }
    }

    /// Indices of the segments whose leaf box is nearer than `max` to `p`.
    fn near(&self, p: Point, max: f64, found: &mut Vec<u32>) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if node.bounds.distance_to(p) >= max {
                continue;
            }
            if node.count > 0 {
                found.extend(node.first..node.first + node.count);
            } else if top + 2 <= stack.len() {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
    }

    /// The distance from `p` to the nearest segment, or `limit` when none is nearer.
    pub fn distance(&self, p: Point, limit: f64) -> f64 {
        let mut best = limit;
        if self.nodes.is_empty() {
            return best;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if node.bounds.distance_to(p) >= best {
                continue;
            }
            if node.count > 0 {
                let run = node.first as usize..(node.first + node.count) as usize;
                for seg in &self.segments[run] {
                    best = best.min(seg.distance_to(p));
                }
            } else if top + 2 <= stack.len() {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
        best
    }
}

fn build(nodes: &mut Vec<Node>, segs: &mut [Segment], index: usize, start: usize, end: usize) {
    let run = &mut segs[start..end];
    let bounds = run
        .iter()
        .fold(Aabb::EMPTY, |acc, s| acc.union(&s.bounds()));
    // Depth is bounded by the median split (log2 n), far below the traversal stack of 64.
    if run.len() <= LEAF_SIZE {
        nodes[index] = Node {
            bounds,
            first: start as u32,
            count: run.len() as u32,
        };
        return;
    }
    let centroid = |s: &Segment| pt((s.a.x + s.b.x) * 0.5, (s.a.y + s.b.y) * 0.5);
    let mut cb = Aabb::EMPTY;
    for s in run.iter() {
        cb.grow(centroid(s));
    }
    let along_x = cb.width() >= cb.height();
    let key = |s: &Segment| {
        let c = centroid(s);
        if along_x {
            c.x
        } else {
            c.y
        }
    };
    let mid = run.len() / 2;
    run.select_nth_unstable_by(mid, |a, b| key(a).total_cmp(&key(b)));
    let left = nodes.len();
    nodes.push(Node {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    });
    nodes.push(Node {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    });
    nodes[index] = Node {
        bounds,
        first: left as u32,
        count: 0,
    };
    build(nodes, segs, left, start, start + mid);
    build(nodes, segs, left + 1, start + mid, end);
}

/// The reference the hierarchy is checked and benchmarked against: every segment, every query.
pub fn cast_brute_force(segments: &[Segment], origin: Point, dir: Point, max: f64) -> Option<f64> {
    segments
        .iter()
        .filter_map(|s| s.ray_hit(origin, dir))
        .filter(|&t| t < max)
        .min_by(f64::total_cmp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn random_segments(coords: &[(f64, f64, f64, f64)]) -> Vec<Segment> {
        coords
            .iter()
            .map(|&(a, b, c, d)| Segment::new(pt(a, b), pt(c, d)))
            .collect()
    }

    proptest! {
        #[test]
        fn bvh_agrees_with_brute_force(
            coords in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64), 0..60),
            ox in -5.0..5.0f64, oy in -5.0..5.0f64, angle in -4.0..4.0f64,
        ) {
            let segs = random_segments(&coords);
            let bvh = Bvh::new(segs.clone());
            let dir = pt(angle.cos(), angle.sin());
            let o = pt(ox, oy);
            prop_assert_eq!(bvh.cast(o, dir, 30.0), cast_brute_force(&segs, o, dir, 30.0));
            let brute = segs.iter().map(|s| s.distance_to(o)).fold(30.0f64, f64::min);
            prop_assert_eq!(bvh.distance(o, 30.0), brute);
            // A 181-ray fan over half a turn agrees ray by ray with single casts.
            let first = angle - std::f64::consts::FRAC_PI_2;
            let step = std::f64::consts::PI / 180.0;
            let dirs: Vec<Point> = (0..181).map(|k| { let a = first + k as f64 * step; pt(a.cos(), a.sin()) }).collect();
            let mut out = vec![8.0; 181];
            bvh.cast_fan(&Fan { origin: o, dirs: &dirs, first, step, max: 8.0 }, &mut out, &mut Vec::new());
            for (k, d) in dirs.iter().enumerate() {
                prop_assert_eq!(out[k], bvh.cast(o, *d, 8.0).unwrap_or(8.0), "ray {}", k);
            }
        }
    }
}
