//! The follow teacher: walk where the leader walked. It keeps the leader's trail (where the
//! leader has been, a crumb every few centimetres) and steers for a point a little way along
//! it, so it goes through the doors and round the corners the leader went through, not
//! across them; it drives on while the leader is farther than a comfortable distance along the
//! trail and waits when it is close, or when something stands in its way.

use super::{decision, front_gap, Human, Teacher};
use crate::geometry::{dist, pt};
use crate::sim::Sim;
use crate::world::Motion;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use trp_runtime::nav::normalize_angle;
use trp_runtime::{Action, Controller, Decision, Point, State};

/// The follower drives on while the leader is farther than this along its trail, metres.
pub const KEEP: f64 = 0.9;
/// ... and waits while it is nearer than this in a straight line, metres (centre to centre).
pub const NEAR: f64 = 0.75;
/// Bearing error that makes the follower turn, radians.
pub const AIM: f64 = 0.3;
/// How far along the trail the steering point lies, metres.
pub const LOOKAHEAD: f64 = 0.8;
/// A crumb is dropped when the leader is this far from the last one, metres.
pub const CRUMB: f64 = 0.05;

pub struct Follow {
    human: Human,
    decided: Action,
    turning: bool,
    trail: VecDeque<Point>,
    started: bool,
}

impl Follow {
    pub fn new(rng: ChaCha8Rng) -> Follow {
        Follow {
            human: Human::new(rng),
            decided: Action::Stop,
            turning: false,
            trail: VecDeque::new(),
            started: false,
        }
    }

    /// The trail so far: on the first tick, the leader's last waypoint when the follower is
    /// still short of it (it starts round a corner from the leader), then the leader.
    fn remember(&mut self, sim: &Sim, here: Point) {
        let Some(leader) = sim.leader() else { return };
        if !self.started {
            self.started = true;
            if let (Motion::Path { points, .. }, Some(next)) =
                (&leader.spec.motion, leader.next_waypoint())
            {
                let n = points.len();
                let before = points[(next + n - 1) % n];
                // Only a corner still ahead: nearer the leader than the follower is.
                if dist(before, leader.pos) + 0.1 < dist(here, leader.pos)
                    && dist(here, before) < dist(here, leader.pos)
                {
                    self.trail.push_back(before);
                }
            }
        }
        if self
            .trail
            .back()
            .is_none_or(|&last| dist(last, leader.pos) >= CRUMB)
        {
            self.trail.push_back(leader.pos);
        }
        // Crumbs the follower has reached (or passed: a nearer one further along) are gone.
        let nearest = self
            .trail
            .iter()
            .take(40)
            .enumerate()
            .min_by(|a, b| dist(*a.1, here).total_cmp(&dist(*b.1, here)))
            .map(|(i, _)| i)
            .unwrap_or(0);
        for _ in 0..nearest {
            self.trail.pop_front();
        }
        while self.trail.len() > 1 && self.trail.front().is_some_and(|&c| dist(c, here) < 0.15) {
            self.trail.pop_front();
        }
        // A crumb the follower is already past (beyond it, towards the next) is behind it.
        while let (Some(&c0), Some(&c1)) = (self.trail.front(), self.trail.get(1)) {
            if (here.x - c0.x) * (c1.x - c0.x) + (here.y - c0.y) * (c1.y - c0.y) > 0.0 {
                self.trail.pop_front();
            } else {
                break;
            }
        }
    }

    /// The steering point and the distance to the leader along the trail.
    fn target(&self, here: Point, leader: Point) -> (Point, f64) {
        let mut along = 0.0;
        let mut prev = here;
        let mut aim = None;
        for &c in &self.trail {
            along += dist(prev, c);
            prev = c;
            if aim.is_none() && along >= LOOKAHEAD {
                aim = Some(c);
            }
        }
        along += dist(prev, leader);
        (aim.unwrap_or(leader), along)
    }
}

impl Teacher for Follow {
    fn observe(&mut self, sim: &Sim) {
        let Some(leader) = sim.leader() else {
            self.decided = Action::Stop;
            return;
        };
        let p = sim.pose();
        let here = pt(p.x, p.y);
        self.remember(sim, here);
        let (target, along) = self.target(here, leader.pos);
        let straight = dist(here, leader.pos);
        let err = normalize_angle((target.y - p.y).atan2(target.x - p.x) - p.theta);
        // Turn when clearly off, and keep turning until nearly straight on.
        let aim = if self.turning {
            0.1
        } else {
            self.human.about(AIM)
        };
        let far = along > self.human.about(KEEP) && straight > NEAR;
        self.turning = err.abs() > aim && (far || err.abs() > 1.0);
        self.decided = if self.turning {
            if err > 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            }
        } else if far && front_gap(sim.scan(), 0.0) > 0.3 {
            Action::GoFwd
        } else {
            Action::Stop
        };
    }
}

impl Controller for Follow {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.decided {
            Action::GoFwd => 0,
            Action::Stop => 2,
            _ => 1,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "follow"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.turning = false;
        self.trail.clear();
        self.started = false;
    }
}
