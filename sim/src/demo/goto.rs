//! The goto teacher: a person who knows the building. It plans a route on the ground-truth
//! map (A* on a grid inflated by the robot's radius and a margin), then steers along it with
//! the primitive actions: turn on the spot towards a point a little way along the route when
//! it is off by more than a tolerance, otherwise drive forward. It waits when someone stands
//! in the way, and plans around them if they stay.

use super::{decision, front_gap, Human, Teacher};
use crate::geometry::{dist, pt, Disc};
use crate::planner::Planner;
use crate::robot::RADIUS;
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use trp_runtime::nav::normalize_angle;
use trp_runtime::{Action, Controller, Decision, Point, State};

/// Route clearance from static obstacles, metres from the robot's centre.
pub const INFLATE: f64 = RADIUS + 0.15;
/// The least route clearance it accepts when [`INFLATE`] finds no way (a narrow door);
/// [`crate::episode::setup`] checks a given goal is reachable with it.
pub const LENIENT_INFLATE: f64 = RADIUS + 0.05;
/// How far along the route the steering point lies, metres.
pub const LOOKAHEAD: f64 = 0.6;
/// Heading error that starts a turn, radians; a turn goes on until within a third of it.
pub const TURN_AT: f64 = 0.3;
/// A free run ahead shorter than this (metres; 3 ticks of reaction at full speed plus a
/// margin) makes it turn away at once.
pub const EMERGENCY: f64 = 0.15;
/// Ticks between attempts to plan when no route is found.
pub const RETRY: u32 = 20;
/// Ticks to wait for a person in the way before planning around them.
pub const PATIENCE: u32 = 15;

pub struct Goto {
    human: Human,
    planner: Option<Planner>,
    route: Vec<Point>,
    /// Index of the route point the robot is nearest to (it only moves forward).
    progress: usize,
    planned_for: Option<Point>,
    turning: bool,
    waited: u32,
    /// Ticks left of a detour around people, during which only a blocked front stops it.
    detour: u32,
    /// Ticks until a failed plan is tried again.
    retry: u32,
    decided: Action,
}

impl Goto {
    pub fn new(rng: ChaCha8Rng) -> Goto {
        Goto {
            human: Human::new(rng),
            planner: None,
            route: Vec::new(),
            progress: 0,
            planned_for: None,
            turning: false,
            waited: 0,
            detour: 0,
            retry: 0,
            decided: Action::Stop,
        }
    }

    fn replan(&mut self, sim: &Sim, avoid: &[Disc]) {
        let planner = self
            .planner
            .get_or_insert_with(|| Planner::new(sim.world(), 0.1));
        let p = sim.pose();
        let here = pt(p.x, p.y);
        let Some(goal) = sim.goal() else { return };
        self.route = planner
            .plan(here, goal, INFLATE, RADIUS + 0.01, avoid)
            .or_else(|| planner.plan(here, goal, LENIENT_INFLATE, RADIUS + 0.01, avoid))
            // People blocking every way: keep the route through them and wait for them to go.
            .or_else(|| planner.plan(here, goal, INFLATE, RADIUS + 0.01, &[]))
            .unwrap_or_default();
        self.progress = 0;
        self.planned_for = Some(goal);
    }

    fn steer_point(&mut self, here: Point) -> Option<Point> {
        let end = (self.progress + 10).min(self.route.len());
        if let Some((k, _)) = self.route[self.progress..end]
            .iter()
            .enumerate()
            .min_by(|a, b| dist(*a.1, here).total_cmp(&dist(*b.1, here)))
        {
            self.progress += k;
        }
        let mut along = 0.0;
        for w in self.progress..self.route.len() {
            let next = self.route[w];
            along += dist(
                if w == self.progress {
                    here
                } else {
                    self.route[w - 1]
                },
                next,
            );
            if along >= LOOKAHEAD {
                return Some(next);
            }
        }
        self.route.last().copied()
    }
}

impl Teacher for Goto {
    fn observe(&mut self, sim: &Sim) {
        let Some(goal) = sim.goal() else {
            self.decided = Action::Stop;
            return;
        };
        let p = sim.pose();
        let here = pt(p.x, p.y);
        if self.planned_for != Some(goal) || (self.route.is_empty() && self.retry == 0) {
            self.replan(sim, &[]);
            if self.route.is_empty() {
                // No way from here: try again a little later, not at every tick.
                self.retry = RETRY;
            }
        }
        self.retry = self.retry.saturating_sub(1);
        if dist(here, goal) <= trp_runtime::nav::GOAL_TOLERANCE * 0.6 {
            self.decided = Action::Stop;
            return;
        }
        let Some(target) = self.steer_point(here) else {
            self.decided = Action::Stop;
            return;
        };
        // Off the route (pushed aside, or a replan went stale): plan again from here.
        if self
            .route
            .get(self.progress)
            .is_some_and(|&q| dist(q, here) > 0.8)
        {
            self.replan(sim, &[]);
        }
        let err = normalize_angle((target.y - p.y).atan2(target.x - p.x) - p.theta);
        let limit = if self.turning {
            TURN_AT / 3.0
        } else {
            self.human.about(TURN_AT)
        };
        self.turning = err.abs() > limit;
        if self.turning {
            self.decided = if err > 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            return;
        }
        self.detour = self.detour.saturating_sub(1);
        // Someone in the way: a little ahead (ignored while detouring round them) or close by
        // (while detouring, only straight ahead, so it can move off when they stand still).
        let close_cone = if self.detour > 0 { 0.6 } else { 1.4 };
        let person_ahead = sim.movers().iter().any(|m| {
            let d = dist(m.pos, here) - m.spec.radius - RADIUS;
            let bearing = normalize_angle((m.pos.y - p.y).atan2(m.pos.x - p.x) - p.theta).abs();
            (self.detour == 0 && d < 0.9 && bearing < 0.9) || (d < 0.4 && bearing < close_cone)
        });
        if person_ahead {
            self.waited += 1;
            if self.waited > PATIENCE {
                let avoid: Vec<Disc> = sim.movers().iter().map(|m| m.disc()).collect();
                self.replan(sim, &avoid);
                self.waited = 0;
                self.detour = 40;
            }
            self.decided = Action::Stop;
            return;
        }
        // About to touch something the route did not expect (closer than the robot travels
        // in its reaction time): edge away towards the target side and plan again from here.
        if front_gap(sim.scan(), 0.0) < EMERGENCY {
            self.replan(sim, &[]);
            self.decided = if err >= 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            return;
        }
        self.waited = 0;
        self.decided = Action::GoFwd;
    }
}

impl Controller for Goto {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.decided {
            Action::GoFwd => 0,
            Action::Stop => 2,
            _ => 1,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "goto"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.route.clear();
        self.planned_for = None;
        self.turning = false;
        self.waited = 0;
        self.detour = 0;
        self.retry = 0;
    }
}
