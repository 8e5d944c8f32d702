//! The wander teacher: a person who reacts to what they see now. While the zone ahead of the
//! robot is clear they drive forward; otherwise they turn on the spot towards the nearest
//! heading whose zone is clear ([`turn`]), and keep turning that way until the zone is clear.
//!
//! Whether to drive or turn is a function of the current scan alone: no turn is carried on
//! from memory once the zone is clear (a learner sees only the state, so a teacher that kept
//! turning after the obstacle had gone, or turned aside at random, would teach labels no state
//! explains). Only the way of a turn is remembered: chosen from the scan when the zone becomes
//! blocked, kept until it is clear, as a person turning away from something does not turn back
//! because it has left the corner of their eye. A person's imperfection stays ([`Human`]: a
//! reaction delay and a wobbling threshold).
//!
//! The front zone ([`FrontZone`]) is the corridor the robot sweeps driving forward (as wide
//! as the robot plus a side margin each side, and as deep as the style's distance ahead of its
//! front), and the clearance a person keeps from anything near: the zone is blocked when the
//! next tick forward would bring the robot nearer than that clearance to something, and nearer
//! to it than the robot now is to anything it sees. The clearance is a bound on where the person goes,
//! not on where they are: already close beside a wall (a warehouse aisle, a 1 m gap between a
//! wall and a shelf) they walk on along it or away from it, and only stop walking towards it.
//! A clearance that counted everything near wherever it lay blocked "forward" beside a
//! parallel wall, and in a narrow passage every heading, so the teacher turned on the spot
//! until the operator lifted it. The clearance is also what the landmarks can show of a wall
//! met at a slant: a wall's landmark is its nearest point, which lies off to the side of a
//! wall crossing the corridor obliquely, but its distance is the wall's nearness.
//! [`front_zone_truth`] asks the same question of the simulator's exact, noise-free ranges:
//! the ground truth `trp record --label front_zone` writes into labelled snapshots for
//! concept learning.

use super::{decision, Human, Teacher};
use crate::geometry::pt;
use crate::robot::{FORWARD_SPEED, RADIUS, TICK, TURN_RATE};
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use trp_runtime::{Action, Controller, Decision, Scan, State};

/// How much room a wandering person leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WanderStyle {
    /// Turns when something is within 0.8 m ahead of the robot's front, in the corridor it
    /// sweeps, or when driving on would bring it within 0.2 m of something.
    Cautious,
    /// Turns when something is within 0.35 m ahead, in the corridor it sweeps, or when
    /// driving on would bring it within 0.1 m of something.
    Daring,
}

/// What a wandering person keeps clear: the corridor ahead of the robot, every point less
/// than `ahead` metres in front of the robot's front (its disc pushed forward) and less than
/// `RADIUS + side` metres beside the line it drives along; and a clearance of `near` metres
/// from the robot's centre that driving forward may not cut into: the zone is blocked when
/// one tick forward would bring the centre nearer than `near` to a point the laser sees, and
/// nearer to it than the centre now is to any of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontZone {
    /// Depth ahead of the robot's front, metres.
    pub ahead: f64,
    /// Margin beside the robot's disc, each side, metres.
    pub side: f64,
    /// Clearance kept round the robot, from its centre (its radius plus a margin), metres.
    pub near: f64,
}

/// How far the robot drives in one tick, metres: the look-ahead of the clearance (the person
/// decides again every tick).
const STEP: f64 = FORWARD_SPEED * TICK;

/// The valid returns of `scan` as points in the robot's frame (x ahead, y to the left).
fn points(scan: &Scan) -> Vec<(f64, f64)> {
    (0..scan.ranges.len())
        .filter(|&i| scan.is_valid(i))
        .filter_map(|i| {
            let (s, c) = scan.angle(i).sin_cos();
            scan.ranges.get(i).map(|&r| (r * c, r * s))
        })
        .collect()
}

impl FrontZone {
    /// Whether `scan` shows something in the zone; `ahead` and `near` as the person judges
    /// them this tick.
    fn blocked(&self, scan: &Scan, ahead: f64, near: f64) -> bool {
        self.blocked_towards(&points(scan), 0.0, ahead, near)
    }

    /// Whether the zone would be blocked were the robot turned `bearing` radians (left
    /// positive) on the spot, judged from `points` (the robot's frame, as [`points`] gives).
    fn blocked_towards(&self, points: &[(f64, f64)], bearing: f64, ahead: f64, near: f64) -> bool {
        let (s, c) = bearing.sin_cos();
        let half = RADIUS + self.side;
        // The clearance now and the least during the next tick's move (the segment of STEP
        // ahead): blocked when the move cuts into `near` and into the clearance the robot has.
        let (mut now, mut soon) = (f64::INFINITY, f64::INFINITY);
        for &(px, py) in points {
            let (x, y) = (px * c + py * s, py * c - px * s);
            let side = y.abs();
            if x > 0.0 && side < half {
                // How far the robot's front can advance before its disc meets this point.
                let reach = x - (RADIUS * RADIUS - side.min(RADIUS).powi(2)).sqrt();
                if reach < ahead {
                    return true;
                }
            }
            let d = x.hypot(y);
            now = now.min(d);
            soon = soon.min(if x <= 0.0 {
                d
            } else if x >= STEP {
                (x - STEP).hypot(y)
            } else {
                side
            });
        }
        soon < near && soon < now
    }
}

impl WanderStyle {
    pub fn name(self) -> &'static str {
        match self {
            WanderStyle::Cautious => "cautious",
            WanderStyle::Daring => "daring",
        }
    }

    pub fn from_name(name: &str) -> Option<WanderStyle> {
        [WanderStyle::Cautious, WanderStyle::Daring]
            .into_iter()
            .find(|s| s.name() == name)
    }

    /// The style's front zone.
    pub fn zone(self) -> FrontZone {
        match self {
            WanderStyle::Cautious => FrontZone {
                ahead: 0.8,
                side: 0.0,
                near: RADIUS + 0.2,
            },
            WanderStyle::Daring => FrontZone {
                ahead: 0.35,
                side: 0.0,
                near: RADIUS + 0.1,
            },
        }
    }
}

/// The concept's values as `trp record --label front_zone` writes them (the `Zone` enum of
/// the wander programs).
pub const OBSTACLE: &str = "obstacle";
pub const OBSTACLE_FREE: &str = "obstacle_free";

pub struct Wander {
    human: Human,
    style: WanderStyle,
    decided: Action,
    /// The way the person is turning, from the tick the zone became blocked until it is clear.
    turning: Option<Action>,
}

impl Wander {
    pub fn new(style: WanderStyle, rng: ChaCha8Rng) -> Wander {
        Wander {
            human: Human::new(rng),
            style,
            decided: Action::Stop,
            turning: None,
        }
    }

    /// The wander decision for the current scan: forward while the front zone is clear (the
    /// person judges its depth and clearance with a few percent of wobble), else a turn, the
    /// way [`turn`] chose when the zone became blocked.
    pub fn decide(&mut self, sim: &Sim) -> Action {
        let zone = self.style.zone();
        let (ahead, near) = (self.human.about(zone.ahead), self.human.about(zone.near));
        self.choose(sim.scan(), ahead, near)
    }

    /// The decision for `scan` with the zone's depth and clearance judged as `ahead` and `near`.
    fn choose(&mut self, scan: &Scan, ahead: f64, near: f64) -> Action {
        let zone = self.style.zone();
        if zone.blocked(scan, ahead, near) {
            let way = match self.turning {
                Some(way) => way,
                None => turn(scan, &zone, ahead, near),
            };
            self.turning = Some(way);
            way
        } else {
            self.turning = None;
            Action::GoFwd
        }
    }
}

/// The way to turn when the zone ahead becomes blocked: towards the nearest heading, either
/// side, whose zone is clear as the scan shows it (the headings a whole number of ticks of
/// turning away, within the laser's field of view; right first when two are as near), or
/// right, the person's habit, when the laser shows none. [`Wander`] keeps turning that way
/// until the zone is clear.
///
/// Why the nearest clear heading: it is the least turning that lets the robot drive on, and
/// never a turn towards what blocked it. The rule it replaces (left only when the nearest
/// return on the right was less than 0.4 times as far as the nearest on the left, else right)
/// turned towards the obstacle as often as away from it, sweeping up to a full turn in a tight
/// place, and flipped from tick to tick where the two distances stood near that ratio (a robot
/// 0.42 m from one shelf of a 1.5 m aisle). Why kept: the laser sees a half circle, so turning
/// away from something soon hides it, and a choice remade every tick then turns back towards
/// it; in a tight place the robot swung to and fro until the operator had to lift it.
pub fn turn(scan: &Scan, zone: &FrontZone, ahead: f64, near: f64) -> Action {
    let points = points(scan);
    let step = TURN_RATE * TICK;
    let (lo, hi) = (
        scan.angle_min,
        scan.angle(scan.ranges.len().saturating_sub(1)),
    );
    let mut k = 1.0;
    while -k * step >= lo || k * step <= hi {
        let b = k * step;
        if -b >= lo && !zone.blocked_towards(&points, -b, ahead, near) {
            return Action::TurnRight;
        }
        if b <= hi && !zone.blocked_towards(&points, b, ahead, near) {
            return Action::TurnLeft;
        }
        k += 1.0;
    }
    Action::TurnRight
}

/// Ground truth for labelling snapshots: whether anything (walls, boxes, people) lies in
/// `zone` by the simulator's exact ranges along the laser's beams (no noise, no wobble).
pub fn front_zone_truth(sim: &Sim, zone: FrontZone) -> bool {
    let scan = sim.scan();
    let p = sim.pose();
    let origin = pt(p.x, p.y);
    let mut exact = Scan {
        angle_min: scan.angle_min,
        angle_increment: scan.angle_increment,
        range_min: scan.range_min,
        range_max: scan.range_max,
        ranges: Vec::with_capacity(scan.ranges.len()),
    };
    for i in 0..scan.ranges.len() {
        let a = p.theta + scan.angle(i);
        let (s, c) = a.sin_cos();
        exact
            .ranges
            .push(sim.cast(origin, pt(c, s), scan.range_max));
    }
    zone.blocked(&exact, zone.ahead, zone.near)
}

impl Teacher for Wander {
    fn observe(&mut self, sim: &Sim) {
        self.decided = self.decide(sim);
    }
}

impl Controller for Wander {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.decided {
            Action::GoFwd => 0,
            Action::TurnLeft => 1,
            _ => 2,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "wander"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.turning = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// A wall from one end to the other, in the robot's frame (x ahead, y to the left).
    type Wall = ((f64, f64), (f64, f64));

    /// A noise-free 361-beam, 180 deg scan of straight walls.
    fn scan_of(walls: &[Wall]) -> Scan {
        let n = 361;
        let inc = std::f64::consts::PI / (n - 1) as f64;
        let ranges = (0..n)
            .map(|i| {
                let (s, c) = (-FRAC_PI_2 + i as f64 * inc).sin_cos();
                walls
                    .iter()
                    .filter_map(|&((ax, ay), (bx, by))| {
                        // Solve t (c, s) = a + u (b - a) for t > 0, u in [0, 1].
                        let (ex, ey) = (bx - ax, by - ay);
                        let det = ex * s - ey * c;
                        if det.abs() < 1e-12 {
                            return None;
                        }
                        let t = (ex * ay - ey * ax) / det;
                        let u = (c * ay - s * ax) / det;
                        (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
                    })
                    .fold(8.0, f64::min)
            })
            .collect();
        Scan {
            angle_min: -FRAC_PI_2,
            angle_increment: inc,
            range_min: 0.02,
            range_max: 8.0,
            ranges,
        }
    }

    /// A wall on the right, `d` metres from the centre, its line turned `slant` radians towards
    /// the robot's path (negative: away from it).
    fn wall_on_the_right(d: f64, slant: f64) -> Scan {
        let (s, c) = slant.sin_cos();
        let foot = (0.0, -d);
        scan_of(&[(
            (foot.0 - 5.0 * c, foot.1 - 5.0 * s),
            (foot.0 + 5.0 * c, foot.1 + 5.0 * s),
        )])
    }

    fn cautious_blocked(scan: &Scan) -> bool {
        let z = WanderStyle::Cautious.zone();
        z.blocked(scan, z.ahead, z.near)
    }

    #[test]
    fn a_wall_beside_the_robot_blocks_only_when_the_robot_drives_towards_it() {
        let near = WanderStyle::Cautious.zone().near;
        let d = near - 0.03;
        assert!(
            !cautious_blocked(&wall_on_the_right(d, -0.05)),
            "driving away"
        );
        assert!(
            cautious_blocked(&wall_on_the_right(d, 0.05)),
            "driving towards"
        );
        // Farther than the clearance, a slant towards the wall is no reason to turn yet.
        assert!(!cautious_blocked(&wall_on_the_right(near + 0.05, 0.05)));
    }

    #[test]
    fn a_one_metre_passage_off_its_centre_line_is_driven_along() {
        // 0.42 m from the right wall, 0.58 m from the left, heading slightly away from the right.
        let (s, c) = (-0.03f64).sin_cos();
        let scan = scan_of(&[
            ((-5.0 * c, -0.42 - 5.0 * s), (5.0 * c, -0.42 + 5.0 * s)),
            ((-5.0 * c, 0.58 - 5.0 * s), (5.0 * c, 0.58 + 5.0 * s)),
        ]);
        assert!(!cautious_blocked(&scan));
    }

    #[test]
    fn something_in_the_corridor_ahead_blocks() {
        let wall_ahead = scan_of(&[((1.0, -3.0), (1.0, 3.0))]);
        assert!(cautious_blocked(&wall_ahead));
        let far_ahead = scan_of(&[((1.2, -3.0), (1.2, 3.0))]);
        assert!(!cautious_blocked(&far_ahead));
    }

    #[test]
    fn the_turn_is_away_from_what_blocks_and_as_short_as_it_can_be() {
        let z = WanderStyle::Cautious.zone();
        let (ahead, near) = (z.ahead, z.near);
        // Approaching a wall on the right: turn left, away from it.
        let right = wall_on_the_right(near - 0.05, 0.3);
        assert!(z.blocked(&right, ahead, near));
        assert_eq!(turn(&right, &z, ahead, near), Action::TurnLeft);
        // The same on the left: turn right.
        let mut left = right.clone();
        left.ranges.reverse();
        assert!(z.blocked(&left, ahead, near));
        assert_eq!(turn(&left, &z, ahead, near), Action::TurnRight);
        // A wall across the way, open to the left only: left, though right is the habit.
        let corner = scan_of(&[((0.9, -3.0), (0.9, 0.6)), ((0.9, -0.6), (-1.0, -0.6))]);
        assert!(z.blocked(&corner, ahead, near));
        assert_eq!(turn(&corner, &z, ahead, near), Action::TurnLeft);
        // Boxed in on every side the laser sees: the habit, right.
        let boxed = scan_of(&[
            ((0.5, -3.0), (0.5, 3.0)),
            ((-1.0, 0.4), (1.0, 0.4)),
            ((-1.0, -0.4), (1.0, -0.4)),
        ]);
        assert_eq!(turn(&boxed, &z, ahead, near), Action::TurnRight);
    }

    /// The teacher's decision for `scan`, judged with the style's thresholds exactly.
    fn way(w: &mut Wander, scan: &Scan) -> Action {
        let z = w.style.zone();
        w.choose(scan, z.ahead, z.near)
    }

    #[test]
    fn a_turn_keeps_its_way_until_the_zone_is_clear() {
        use rand::SeedableRng;
        let mut w = Wander::new(WanderStyle::Cautious, ChaCha8Rng::seed_from_u64(1));
        let near = WanderStyle::Cautious.zone().near;
        assert_eq!(
            way(&mut w, &wall_on_the_right(near - 0.05, 0.3)),
            Action::TurnLeft
        );
        // The scan alone would now say right (the wall is on the left), but the turn goes on.
        let mut mirrored = wall_on_the_right(near - 0.05, 0.3);
        mirrored.ranges.reverse();
        assert_eq!(way(&mut w, &mirrored), Action::TurnLeft);
        assert_eq!(way(&mut w, &scan_of(&[])), Action::GoFwd);
        // Clear once, the way is chosen afresh.
        assert_eq!(way(&mut w, &mirrored), Action::TurnRight);
        w.reset();
        assert_eq!(w.turning, None);
    }
}
