//! The wander teacher: a person who reacts to what they see now. While the zone ahead of the
//! robot is clear they drive forward; otherwise they turn on the spot until it is clear again:
//! to the left when the left is clearly the more open side, else to the right ([`turn`]).
//!
//! The decision is a function of the current scan alone: no turn is carried on from memory
//! (a learner sees only the state, so a teacher that kept turning after the obstacle had gone,
//! or turned aside at random, would teach labels no state explains). A person's imperfection
//! stays ([`Human`]: a reaction delay and a wobbling threshold).
//!
//! The front zone is the corridor the robot sweeps driving forward (as wide as the robot plus
//! a side margin each side, and as deep as the style's distance ahead of its front) together
//! with a ring of clearance round the robot, the nearness a person keeps from anything beside
//! it ([`FrontZone`]). The ring is what the landmarks can show of a wall met at a slant: a
//! wall's landmark is its nearest point, which lies off to the side of a wall crossing the
//! corridor obliquely, but its distance is the wall's nearness. [`front_zone_truth`] asks the same question of the simulator's exact,
//! noise-free ranges: the ground truth `trp record --label front_zone` writes into labelled
//! snapshots for concept learning.

use super::{decision, front_gap, nearest, Human, Teacher};
use crate::geometry::pt;
use crate::robot::RADIUS;
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use trp_runtime::{Action, Controller, Decision, Scan, State};

/// How much room a wandering person leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WanderStyle {
    /// Turns when something is within 0.8 m ahead of the robot's front, in the corridor it
    /// sweeps, or within 0.2 m of its body anywhere the laser sees.
    Cautious,
    /// Turns when something is within 0.35 m ahead, in the corridor it sweeps, or within
    /// 0.1 m of its body.
    Daring,
}

/// What a wandering person keeps clear: the corridor ahead of the robot, every point less
/// than `ahead` metres in front of the robot's front (its disc pushed forward) and less than
/// `RADIUS + side` metres beside the line it drives along; and every point the laser sees
/// less than `near` metres from the robot's centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontZone {
    /// Depth ahead of the robot's front, metres.
    pub ahead: f64,
    /// Margin beside the robot's disc, each side, metres.
    pub side: f64,
    /// Clearance kept round the robot, from its centre (its radius plus a margin), metres.
    pub near: f64,
}

impl FrontZone {
    /// Whether `scan` shows something in the zone; `ahead` and `near` as the person judges
    /// them this tick.
    fn blocked(&self, scan: &Scan, ahead: f64, near: f64) -> bool {
        front_gap(scan, self.side) < ahead
            || nearest(scan, -std::f64::consts::PI, std::f64::consts::PI) < near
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
}

impl Wander {
    pub fn new(style: WanderStyle, rng: ChaCha8Rng) -> Wander {
        Wander {
            human: Human::new(rng),
            style,
            decided: Action::Stop,
        }
    }

    /// The wander decision for the current scan: forward while the front zone is clear (the person judges its depth
    /// and clearance with a few percent of wobble), else [`turn`].
    pub fn decide(&mut self, sim: &Sim) -> Action {
        let scan = sim.scan();
        let zone = self.style.zone();
        let (ahead, near) = (self.human.about(zone.ahead), self.human.about(zone.near));
        if zone.blocked(scan, ahead, near) {
            turn(scan)
        } else {
            Action::GoFwd
        }
    }
}

/// How much nearer the nearest return on the right must be than the nearest on the left for
/// the person to turn left (towards the clearly more open side); otherwise they turn right.
pub const CLEARLY_NEARER: f64 = 0.4;

/// The turn when the zone ahead is blocked: left when the nearest return on the right is less
/// than [`CLEARLY_NEARER`] times as far as the nearest on the left (the left is clearly more
/// open), otherwise right, the person's habit when neither side is clearly better.
///
/// Why not simply "away from the nearer side": turning moves what was beside the robot out of
/// the laser's half circle, so the side turned away from soon looks the more open one, and a
/// choice remade every tick flips back and forth on the spot in a narrow place (measured: the
/// cautious teacher then succeeded in 90% of wander runs on willow_people, against 99% with
/// this rule; one habit with an exception for clear cases is how a person without memory of
/// their last turn stays decided).
pub fn turn(scan: &Scan) -> Action {
    let (mut right, mut left) = (f64::INFINITY, f64::INFINITY);
    for (i, &r) in scan.ranges.iter().enumerate() {
        if !scan.is_valid(i) {
            continue;
        }
        if scan.angle(i) < 0.0 {
            right = right.min(r);
        } else {
            left = left.min(r);
        }
    }
    if right < CLEARLY_NEARER * left {
        Action::TurnLeft
    } else {
        Action::TurnRight
    }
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
    }
}
