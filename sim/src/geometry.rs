//! Planar geometry the simulator is built on: segments, axis-aligned boxes, and the exact ray and
//! distance queries against them (ray–segment, ray–disc, point–segment).

use trp_runtime::Point;

/// A line segment from `a` to `b`, metres in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub a: Point,
    pub b: Point,
}

/// An axis-aligned box, `min <= max` componentwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Point,
    pub max: Point,
}

/// A disc: a person, the leader robot, the robot itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    pub center: Point,
    pub radius: f64,
}

pub fn pt(x: f64, y: f64) -> Point {
    Point { x, y }
}

/// A length or coordinate for messages: rounded to the millimetre and written short (`8`,
/// `1.5`, `-0.125`); very large values in exponent form, never hundreds of digits.
pub fn metres(v: f64) -> String {
    if !v.is_finite() || v.abs() >= 1e7 {
        return format!("{v:e}");
    }
    let r = (v * 1000.0).round() / 1000.0;
    // No "-0".
    format!("{}", if r == 0.0 { 0.0 } else { r })
}

/// A point for messages: `(8, 1.5)`.
pub fn show(p: Point) -> String {
    format!("({}, {})", metres(p.x), metres(p.y))
}

pub fn dist(a: Point, b: Point) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: Point {
            x: f64::INFINITY,
            y: f64::INFINITY,
        },
        max: Point {
            x: f64::NEG_INFINITY,
            y: f64::NEG_INFINITY,
        },
    };

    pub fn grow(&mut self, p: Point) {
        self.min.x = self.min.x.min(p.x);
        self.min.y = self.min.y.min(p.y);
        self.max.x = self.max.x.max(p.x);
        self.max.y = self.max.y.max(p.y);
    }

    pub fn union(mut self, other: &Aabb) -> Aabb {
        self.grow(other.min);
        self.grow(other.max);
        self
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y
    }

    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }

    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }

    /// Distance from `p` to the box (0 inside).
    pub fn distance_to(&self, p: Point) -> f64 {
        let dx = (self.min.x - p.x).max(0.0).max(p.x - self.max.x);
        let dy = (self.min.y - p.y).max(0.0).max(p.y - self.max.y);
        dx.hypot(dy)
    }

    pub fn contains(&self, p: Point) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// The entry distance of the ray `origin + t * dir` (with `inv_dir = 1 / dir`) into the box,
    /// if it enters before `t_max`; slab method.
    pub fn ray_entry(&self, origin: Point, inv_dir: Point, t_max: f64) -> Option<f64> {
        let tx1 = (self.min.x - origin.x) * inv_dir.x;
        let tx2 = (self.max.x - origin.x) * inv_dir.x;
        let ty1 = (self.min.y - origin.y) * inv_dir.y;
        let ty2 = (self.max.y - origin.y) * inv_dir.y;
        // NaN (0 * inf on a slab boundary) must not reject the box: min/max skip NaN.
        let t_enter = tx1.min(tx2).max(ty1.min(ty2)).max(0.0);
        let t_exit = tx1.max(tx2).min(ty1.max(ty2)).min(t_max);
        (t_enter <= t_exit).then_some(t_enter)
    }
}

impl Segment {
    pub fn new(a: Point, b: Point) -> Self {
        Segment { a, b }
    }

    pub fn bounds(&self) -> Aabb {
        let mut bb = Aabb::EMPTY;
        bb.grow(self.a);
        bb.grow(self.b);
        bb
    }

    pub fn length(&self) -> f64 {
        dist(self.a, self.b)
    }

    /// The parameter `t >= 0` at which the ray `origin + t * dir` (unit `dir`) meets the segment.
    pub fn ray_hit(&self, origin: Point, dir: Point) -> Option<f64> {
        let ex = self.b.x - self.a.x;
        let ey = self.b.y - self.a.y;
        let denom = dir.x * ey - dir.y * ex;
        if denom.abs() < 1e-12 {
            // Parallel (or degenerate): a grazing ray sees the segment edge-on, which a real
            // laser does not return either.
            return None;
        }
        let wx = self.a.x - origin.x;
        let wy = self.a.y - origin.y;
        let t = (wx * ey - wy * ex) / denom;
        let s = (wx * dir.y - wy * dir.x) / denom;
        (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
    }

    /// Distance from `p` to the closest point of the segment.
    pub fn distance_to(&self, p: Point) -> f64 {
        let ex = self.b.x - self.a.x;
        let ey = self.b.y - self.a.y;
        let len2 = ex * ex + ey * ey;
        let s = if len2 > 0.0 {
            (((p.x - self.a.x) * ex + (p.y - self.a.y) * ey) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        dist(p, pt(self.a.x + s * ex, self.a.y + s * ey))
    }
}

impl Disc {
    /// The smallest `t >= 0` at which the ray `origin + t * dir` (unit `dir`) meets the disc's
    /// boundary; a ray starting inside the disc hits at 0.
    pub fn ray_hit(&self, origin: Point, dir: Point) -> Option<f64> {
        let ox = origin.x - self.center.x;
        let oy = origin.y - self.center.y;
        let b = ox * dir.x + oy * dir.y;
        let c = ox * ox + oy * oy - self.radius * self.radius;
        if c <= 0.0 {
            return Some(0.0);
        }
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        let t = -b - disc.sqrt();
        (t >= 0.0).then_some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_meets_a_perpendicular_segment_at_its_distance() {
        let wall = Segment::new(pt(2.0, -1.0), pt(2.0, 1.0));
        assert_eq!(wall.ray_hit(pt(0.0, 0.0), pt(1.0, 0.0)), Some(2.0));
        assert_eq!(wall.ray_hit(pt(0.0, 0.0), pt(-1.0, 0.0)), None);
        assert_eq!(wall.ray_hit(pt(0.0, 5.0), pt(1.0, 0.0)), None);
    }

    #[test]
    fn ray_meets_a_disc_at_its_near_side() {
        let disc = Disc {
            center: pt(3.0, 0.0),
            radius: 0.5,
        };
        let t = disc.ray_hit(pt(0.0, 0.0), pt(1.0, 0.0)).unwrap();
        assert!((t - 2.5).abs() < 1e-12);
        assert_eq!(disc.ray_hit(pt(0.0, 0.0), pt(0.0, 1.0)), None);
        assert_eq!(disc.ray_hit(pt(3.0, 0.1), pt(0.0, 1.0)), Some(0.0));
    }

    #[test]
    fn point_segment_distance_clamps_to_the_ends() {
        let s = Segment::new(pt(0.0, 0.0), pt(1.0, 0.0));
        assert!((s.distance_to(pt(0.5, 2.0)) - 2.0).abs() < 1e-12);
        assert!((s.distance_to(pt(4.0, 4.0)) - 5.0).abs() < 1e-12);
    }
}
