//! The goto teacher: a person who knows the building. It plans a route on the ground-truth
//! map (A* on a grid inflated by the robot's radius and a margin), then steers along it with
//! the primitive actions: turn on the spot towards a point a little way along the route when
//! it is off by more than a tolerance, otherwise drive forward. It waits when someone stands
//! in the way, and plans around them if they stay and the way round is not much longer.
//!
//! Like a person who knows the building, it takes a narrow door (the route with the least
//! clearance, [`crate::route::LENIENT_INFLATE`]) when the comfortable route is much longer ([`DETOUR`]),
//! and when it finds itself pressed against something the map did not show (a chair, a
//! speckle of a real map) it commits to one way out, backing off first when it is touching,
//! instead of turning back and forth towards the route.
//!
//! The route itself (planning, progress, the steering point) is [`crate::route`]'s, shared
//! with route guidance ([`crate::guide`]): a guided robot is told where this teacher steers.

use super::{decision, front_gap, openness, Human, Teacher};
use crate::geometry::{dist, pt, Disc};
use crate::robot::RADIUS;
use crate::route::{length, RouteFollower};
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use trp_runtime::nav::normalize_angle;
use trp_runtime::{Action, Controller, Decision, State};

use crate::route::{DETOUR, DETOUR_SLACK};

/// Heading error that starts a turn, radians; a turn goes on until within a third of it.
pub const TURN_AT: f64 = 0.3;
/// A free run ahead shorter than this (metres; 3 ticks of reaction at full speed plus a
/// margin) makes it turn away at once.
pub const EMERGENCY: f64 = 0.15;
/// Ticks to wait for a person in the way before planning around them.
pub const PATIENCE: u32 = 15;
/// Ticks it waits for a person at most before walking round them however long the way.
pub const MAX_WAIT: u32 = 150;
/// A free run ahead shorter than this (metres) while escaping means touching: back off.
pub const TOUCHING: f64 = 0.04;
/// Ticks it edges forward after an escape before steering along the route again.
pub const EDGE_TICKS: u32 = 5;

pub struct Goto {
    human: Human,
    route: RouteFollower,
    turning: bool,
    waited: u32,
    /// Ticks left of a detour around people, during which only a blocked front stops it.
    detour: u32,
    /// The turn it committed to when the front got too close, until the front is clear.
    escape: Option<Action>,
    /// Ticks left of edging forward after an escape.
    edging: u32,
    decided: Action,
}

impl Goto {
    pub fn new(rng: ChaCha8Rng) -> Goto {
        Goto {
            human: Human::new(rng),
            route: RouteFollower::new(None),
            turning: false,
            waited: 0,
            detour: 0,
            escape: None,
            edging: 0,
            decided: Action::Stop,
        }
    }

    /// Plan from the robot's pose round the `avoid` discs ([`RouteFollower::replan`]).
    fn replan(&mut self, sim: &Sim, avoid: &[Disc]) -> bool {
        let p = sim.pose();
        let Some(goal) = sim.goal() else { return false };
        self.route.replan(sim.world(), pt(p.x, p.y), goal, avoid)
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
        self.route.keep_planned(sim.world(), here, goal);
        if dist(here, goal) <= trp_runtime::nav::GOAL_TOLERANCE * 0.6 {
            self.decided = Action::Stop;
            return;
        }
        let Some(route_point) = self.route.steer_point(here) else {
            self.decided = Action::Stop;
            return;
        };
        // Guided, it steers for the waypoint the robot is told (the same route's point,
        // unless it is walking round a person), as the program it teaches must.
        let target = match sim.waypoint() {
            Some(w) if self.detour == 0 => w,
            _ => route_point,
        };
        self.route.rejoin(sim.world(), here, goal);
        let err = normalize_angle((target.y - p.y).atan2(target.x - p.x) - p.theta);
        // Escaping from something too close ahead: keep the committed turn (backing off
        // while touching) until the front is clear, then edge forward before steering again.
        if let Some(turn) = self.escape {
            let scan = sim.scan();
            let gap = front_gap(scan, 0.0);
            if gap < 2.0 * EMERGENCY {
                // The laser sees only ahead: whether there is room behind is the map's
                // (a person knows what they just drove past).
                let back = pt(p.x - 0.15 * p.theta.cos(), p.y - 0.15 * p.theta.sin());
                let room_behind = sim.world().place_is_free(back, RADIUS + 0.03);
                self.decided = if gap < TOUCHING && room_behind {
                    Action::GoBackward
                } else {
                    turn
                };
                return;
            }
            self.escape = None;
            self.edging = EDGE_TICKS;
            self.replan(sim, &[]);
        }
        if self.edging > 0 {
            self.edging -= 1;
            // Wider and farther than the emergency test: the move is off the route.
            if front_gap(sim.scan(), 0.05) >= 3.0 * EMERGENCY {
                self.decided = Action::GoFwd;
                return;
            }
        }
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
            if self.waited > PATIENCE && self.waited % PATIENCE == 1 {
                // Walk round them if that is not much longer than the way through (or if
                // they have stood there too long); otherwise wait on, as a person would.
                let through = self.route.remaining(here);
                let kept = (std::mem::take(&mut self.route.route), self.route.progress);
                let avoid: Vec<Disc> = sim.movers().iter().map(|m| m.disc()).collect();
                let round = self.replan(sim, &avoid);
                let longer = length(here, &self.route.route) > DETOUR * through + DETOUR_SLACK;
                if round && (!longer || self.waited > MAX_WAIT) {
                    self.waited = 0;
                    self.detour = 40;
                } else {
                    (self.route.route, self.route.progress) = kept;
                }
            }
            self.decided = Action::Stop;
            return;
        }
        // About to touch something the route did not expect (closer than the robot travels
        // in its reaction time): edge away towards the target side and plan again from here.
        if front_gap(sim.scan(), 0.0) < EMERGENCY {
            // One way out, kept until the front is clear (turning to and fro towards the
            // route is how it got stuck): the target's side unless the other is much more
            // open.
            let scan = sim.scan();
            let (left, right) = (
                openness(scan, 0.0, PI / 2.0),
                openness(scan, -PI / 2.0, 0.0),
            );
            let towards_left = if (left - right).abs() > 0.5 {
                left > right
            } else {
                err >= 0.0
            };
            let turn = if towards_left {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            self.escape = Some(turn);
            self.decided = turn;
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
        self.route.reset();
        self.turning = false;
        self.waited = 0;
        self.detour = 0;
        self.escape = None;
        self.edging = 0;
    }
}
