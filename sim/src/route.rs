//! Following a planned route: the route knowledge of a person who knows the building, shared
//! by the goto teacher ([`crate::demo::goto`]) and by route guidance ([`crate::guide`]), so
//! that a guided program is told exactly where the teacher it imitates would steer.
//!
//! A [`RouteFollower`] plans on the ground-truth map (A* over [`Planner`]'s inflated grid: the
//! comfortable route unless the narrow one is much shorter), keeps track of how far along the
//! route the robot is, plans again when the robot is pushed off it, and gives the steering
//! point: the route point [`LOOKAHEAD`] metres ahead.

use crate::geometry::{dist, Disc};
use crate::planner::Planner;
use crate::robot::RADIUS;
use crate::world::World;
use std::sync::Arc;
use trp_runtime::Point;

/// Route clearance from static obstacles, metres from the robot's centre.
pub const INFLATE: f64 = RADIUS + 0.15;
/// The least route clearance accepted when [`INFLATE`] finds no way (a narrow door);
/// [`crate::episode::setup`] checks a given goal is reachable with it.
pub const LENIENT_INFLATE: f64 = RADIUS + 0.05;
/// How far along the route the steering point lies, metres.
pub const LOOKAHEAD: f64 = 0.6;
/// Ticks between attempts to plan when no route is found.
pub const RETRY: u32 = 20;
/// A route is "much longer" than another when longer than this factor times it plus
/// [`DETOUR_SLACK`] metres: then the narrow route is taken, or a person is waited for rather
/// than walked round.
pub const DETOUR: f64 = 1.3;
/// See [`DETOUR`], metres.
pub const DETOUR_SLACK: f64 = 3.0;
/// How far from the route point it should be at, metres, before the robot counts as pushed
/// off the route and a new route is planned.
pub const OFF_ROUTE: f64 = 0.8;

/// The length of a route from `here`, metres.
pub fn length(here: Point, route: &[Point]) -> f64 {
    let mut last = here;
    let mut total = 0.0;
    for &q in route {
        total += dist(last, q);
        last = q;
    }
    total
}

/// A route to a goal and the robot's progress along it.
#[derive(Default)]
pub struct RouteFollower {
    planner: Option<Arc<Planner>>,
    /// The route's points, from where it was planned to the goal.
    pub route: Vec<Point>,
    /// Index of the route point the robot is nearest to (it only moves forward).
    pub progress: usize,
    planned_for: Option<Point>,
    retry: u32,
}

impl RouteFollower {
    /// A follower that plans on `planner`, or (`None`) on a planner of its own built from the
    /// world at the first plan.
    pub fn new(planner: Option<Arc<Planner>>) -> RouteFollower {
        RouteFollower {
            planner,
            ..RouteFollower::default()
        }
    }

    /// Forget the route (a new episode); the planner is kept.
    pub fn reset(&mut self) {
        self.route.clear();
        self.planned_for = None;
        self.retry = 0;
    }

    /// Plan from `here` to `goal`, round the `avoid` discs: the comfortable route unless the
    /// narrow one is much shorter. Returns whether a route round `avoid` was found; with
    /// people blocking every way the route goes through them (to wait for them to go).
    pub fn replan(&mut self, world: &World, here: Point, goal: Point, avoid: &[Disc]) -> bool {
        let planner = self
            .planner
            .get_or_insert_with(|| Arc::new(Planner::new(world, 0.1)));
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
        self.route = chosen
            .or_else(|| planner.plan(here, goal, LENIENT_INFLATE, fit, &[]))
            .unwrap_or_default();
        self.progress = 0;
        self.planned_for = Some(goal);
        found
    }

    /// Plan when there is no route to `goal` yet (or it is time to try again after none was
    /// found); call once a tick.
    pub fn keep_planned(&mut self, world: &World, here: Point, goal: Point) {
        if self.planned_for != Some(goal) || (self.route.is_empty() && self.retry == 0) {
            self.replan(world, here, goal, &[]);
            if self.route.is_empty() {
                // No way from here: try again a little later, not at every tick.
                self.retry = RETRY;
            }
        }
        self.retry = self.retry.saturating_sub(1);
    }

    /// The steering point for a robot at `here`: the route point [`LOOKAHEAD`] ahead of the
    /// nearest one (searched a little way on from the last), or the route's end.
    pub fn steer_point(&mut self, here: Point) -> Option<Point> {
        let end = (self.progress + 10).min(self.route.len());
        if let Some((k, _)) = self.route[self.progress.min(end)..end]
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

    /// Plan again from `here` when the robot is off the route (pushed aside, or a replan
    /// went stale).
    pub fn rejoin(&mut self, world: &World, here: Point, goal: Point) {
        if self
            .route
            .get(self.progress)
            .is_some_and(|&q| dist(q, here) > OFF_ROUTE)
        {
            self.replan(world, here, goal, &[]);
        }
    }

    /// The length of the rest of the route from `here`, metres.
    pub fn remaining(&self, here: Point) -> f64 {
        length(here, &self.route[self.progress.min(self.route.len())..])
    }
}

/// Where a robot at `here` steers to reach `goal` along `follower`'s route, updating the
/// route as the teacher does each tick: plan if needed, the steering point, and a new plan
/// when the robot is off the route. `None` when there is no route.
pub fn steer(
    follower: &mut RouteFollower,
    world: &World,
    here: Point,
    goal: Point,
) -> Option<Point> {
    follower.keep_planned(world, here, goal);
    let point = follower.steer_point(here)?;
    follower.rejoin(world, here, goal);
    Some(point)
}
