//! The goto teacher: a person who knows the building. It plans a route on the ground-truth
//! map (A* on a grid inflated by the robot's radius and a margin), then steers along it with
//! the primitive actions: turn on the spot towards a point a little way along the route when
//! it is off by more than a tolerance, otherwise drive forward. It waits when someone stands
//! in the way, and plans around them if they stay and the way round is not much longer.
//!
//! Like a person who knows the building, it takes a narrow door (the route with the least
//! clearance, [`LENIENT_INFLATE`]) when the comfortable route is much longer ([`DETOUR`]),
//! and when it finds itself pressed against something the map did not show (a chair, a
//! speckle of a real map) it commits to one way out, backing off first when it is touching,
//! instead of turning back and forth towards the route.

use super::{decision, front_gap, openness, Human, Teacher};
use crate::geometry::{dist, pt, Disc};
use crate::planner::Planner;
use crate::robot::RADIUS;
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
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
/// A route is "much longer" than another when longer than this factor times it plus
/// [`DETOUR_SLACK`] metres: then the narrow route is taken, or a person is waited for rather
/// than walked round.
pub const DETOUR: f64 = 1.3;
/// See [`DETOUR`], metres.
pub const DETOUR_SLACK: f64 = 3.0;
/// Ticks it waits for a person at most before walking round them however long the way.
pub const MAX_WAIT: u32 = 150;
/// A free run ahead shorter than this (metres) while escaping means touching: back off.
pub const TOUCHING: f64 = 0.04;
/// Ticks it edges forward after an escape before steering along the route again.
pub const EDGE_TICKS: u32 = 5;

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
    /// The turn it committed to when the front got too close, until the front is clear.
    escape: Option<Action>,
    /// Ticks left of edging forward after an escape.
    edging: u32,
    decided: Action,
}

/// The length of a route from `here`, metres.
fn length(here: Point, route: &[Point]) -> f64 {
    let mut last = here;
    let mut total = 0.0;
    for &q in route {
        total += dist(last, q);
        last = q;
    }
    total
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
            escape: None,
            edging: 0,
            decided: Action::Stop,
        }
    }

    /// Plan from the robot's pose, round the `avoid` discs: the comfortable route unless the
    /// narrow one is much shorter. Returns whether a route round `avoid` was found.
    fn replan(&mut self, sim: &Sim, avoid: &[Disc]) -> bool {
        let planner = self
            .planner
            .get_or_insert_with(|| Planner::new(sim.world(), 0.1));
        let p = sim.pose();
        let here = pt(p.x, p.y);
        let Some(goal) = sim.goal() else { return false };
        // Near the robot the planner lets a route squeeze by with as little clearance as
        // the robot has where it stands (so it can leave a tight spot), but no less: a
        // squeeze it does not need is where it gets stuck against what the map shows.
        let fit = (planner.clearance_at(here) - 0.02).clamp(RADIUS + 0.01, LENIENT_INFLATE);
        let wide = planner.plan(here, goal, INFLATE, fit, avoid);
        let narrow = planner.plan(here, goal, LENIENT_INFLATE, fit, avoid);
        let chosen = match (wide, narrow) {
            (Some(w), Some(n)) => {
                if length(here, &w) > DETOUR * length(here, &n) + DETOUR_SLACK {
                    Some(n)
                } else {
                    Some(w)
                }
            }
            (w, n) => w.or(n),
        };
        let found = chosen.is_some();
        // People blocking every way: keep the route through them and wait for them to go.
        self.route = chosen
            .or_else(|| planner.plan(here, goal, LENIENT_INFLATE, fit, &[]))
            .unwrap_or_default();
        self.progress = 0;
        self.planned_for = Some(goal);
        found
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
                let through = length(here, &self.route[self.progress.min(self.route.len())..]);
                let kept = (std::mem::take(&mut self.route), self.progress);
                let avoid: Vec<Disc> = sim.movers().iter().map(|m| m.disc()).collect();
                let round = self.replan(sim, &avoid);
                let longer = length(here, &self.route) > DETOUR * through + DETOUR_SLACK;
                if round && (!longer || self.waited > MAX_WAIT) {
                    self.waited = 0;
                    self.detour = 40;
                } else {
                    (self.route, self.progress) = kept;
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
        self.route.clear();
        self.planned_for = None;
        self.turning = false;
        self.waited = 0;
        self.detour = 0;
        self.retry = 0;
        self.escape = None;
        self.edging = 0;
    }
}
