//! Route guidance for goto: the navigation layer of a robot that has its building's map.
//!
//! A reactive TRP sees only what its laser sees and the goal's bearing. In a building whose
//! rooms open off corridors it cannot know which door leads on, and nor could a person
//! without the plan. The goto teacher has the plan. A deployed robot has it too, as its
//! gmapping map or the building's floor plan, and a route planner that feeds the reactive
//! layer one nearby place at a time. [`Guide`] is that planner: it gives the robot's program
//! a **waypoint**, a place at most [`LOOKAHEAD`] metres along the route to the goal that the
//! robot can drive to in a straight line, and the program steers there, avoids what the map
//! did not show (people, chairs) and stops at the goal. The State's `goal` is the waypoint;
//! the task is still judged on the real goal.
//!
//! The route is the steepest descent of a cost field towards the goal ([`Planner::cost_field`],
//! the teacher's costs, which keep to the middle of corridors and doors), recomputed from
//! wherever the robot is at each tick, so a robot pushed off the route by a person or lifted by
//! the operator is guided on from where it stands.

use crate::geometry::dist;
use crate::planner::Planner;
use crate::robot::RADIUS;
use trp_runtime::Point;

/// Whether a goto (or orient) episode's robot is guided along the map's route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Guidance {
    /// The robot is told the goal itself (the paper's setting: an unknown building).
    #[default]
    None,
    /// The robot is told a waypoint along the route to the goal ([`Guide`]).
    Route,
}

impl Guidance {
    pub fn is_none(&self) -> bool {
        *self == Guidance::None
    }

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Guidance::None => "none",
            Guidance::Route => "route",
        }
    }

    /// The guidance named `name` (`none` or `route`).
    pub fn from_name(name: &str) -> Option<Guidance> {
        match name {
            "none" => Some(Guidance::None),
            "route" => Some(Guidance::Route),
            _ => None,
        }
    }
}

/// How far along the route the waypoint lies at most, metres.
pub const LOOKAHEAD: f64 = 2.0;
/// The least distance of a waypoint from the robot (unless it is the goal), metres: beyond
/// the goal's tolerance ([`trp_runtime::nav::GOAL_TOLERANCE`]), so a program never stops at a
/// waypoint.
pub const MIN_AHEAD: f64 = 1.0;
/// The least clearance of a cell the route passes (the goto teacher's narrowest door).
pub const INFLATE: f64 = crate::demo::goto::LENIENT_INFLATE;

/// Waypoints towards one goal over one world's planner grid.
#[derive(Debug, Clone)]
pub struct Guide {
    goal: Point,
    /// Route cost from each cell to the goal; `INFINITY` where the goal cannot be reached.
    field: Vec<f32>,
    width: usize,
    height: usize,
    cell: f64,
    origin: Point,
}

impl Guide {
    /// Guidance to `goal` over `planner`'s grid (one Dijkstra over the grid).
    pub fn new(planner: &Planner, goal: Point) -> Guide {
        let (width, height) = planner.dims();
        let origin = planner.cell_centre(0);
        let cell = planner.cell();
        Guide {
            goal,
            field: planner.cost_field(goal, INFLATE),
            width,
            height,
            cell,
            origin: Point {
                x: origin.x - cell / 2.0,
                y: origin.y - cell / 2.0,
            },
        }
    }

    /// The goal guided to.
    pub fn goal(&self) -> Point {
        self.goal
    }

    fn cell_of(&self, p: Point) -> Option<usize> {
        let i = ((p.x - self.origin.x) / self.cell).floor();
        let j = ((p.y - self.origin.y) / self.cell).floor();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.width && (j as usize) < self.height)
            .then(|| j as usize * self.width + i as usize)
    }

    fn centre(&self, k: usize) -> Point {
        Point {
            x: self.origin.x + ((k % self.width) as f64 + 0.5) * self.cell,
            y: self.origin.y + ((k / self.width) as f64 + 0.5) * self.cell,
        }
    }

    fn cost(&self, k: usize) -> f32 {
        self.field.get(k).copied().unwrap_or(f32::INFINITY)
    }

    /// The cell of least cost among `k`'s eight neighbours, if it costs less than `k`.
    fn downhill(&self, k: usize) -> Option<usize> {
        let (i, j) = ((k % self.width) as i64, (k / self.width) as i64);
        let mut best = (self.cost(k), None);
        for (di, dj) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let (ni, nj) = (i + di, j + dj);
            if ni < 0 || nj < 0 || ni >= self.width as i64 || nj >= self.height as i64 {
                continue;
            }
            let nk = nj as usize * self.width + ni as usize;
            let c = self.cost(nk);
            if c < best.0 {
                best = (c, Some(nk));
            }
        }
        best.1
    }

    /// The cell the route starts from: the robot's own, or (beside a wall, where the robot's
    /// cell is narrower than the route's clearance) the cheapest routable cell within its
    /// radius.
    fn start_cell(&self, p: Point) -> Option<usize> {
        let own = self.cell_of(p)?;
        if self.cost(own).is_finite() {
            return Some(own);
        }
        let reach = (RADIUS / self.cell).ceil() as i64;
        let (i, j) = ((own % self.width) as i64, (own / self.width) as i64);
        let mut best: Option<(f32, usize)> = None;
        for dj in -reach..=reach {
            for di in -reach..=reach {
                let (ni, nj) = (i + di, j + dj);
                if ni < 0 || nj < 0 || ni >= self.width as i64 || nj >= self.height as i64 {
                    continue;
                }
                let nk = nj as usize * self.width + ni as usize;
                let c = self.cost(nk);
                if c.is_finite() && best.is_none_or(|(b, _)| c < b) {
                    best = Some((c, nk));
                }
            }
        }
        best.map(|(_, k)| k)
    }

    /// Whether the straight line from `a` to `b` keeps to routable cells (clear by
    /// [`INFLATE`]), sampled every half cell.
    fn line_of_sight(&self, a: Point, b: Point) -> bool {
        let d = dist(a, b);
        let steps = (d / (self.cell / 2.0)).ceil().max(1.0) as usize;
        (1..=steps).all(|s| {
            let f = s as f64 / steps as f64;
            let q = Point {
                x: a.x + (b.x - a.x) * f,
                y: a.y + (b.y - a.y) * f,
            };
            // The robot's own cell may be narrower than the route's clearance.
            dist(q, a) < RADIUS || self.cell_of(q).is_some_and(|k| self.cost(k).is_finite())
        })
    }

    /// Where the robot at `p` should steer: the goal itself when it is in sight within
    /// [`LOOKAHEAD`] along the route, else the farthest point of the route's first
    /// [`LOOKAHEAD`] metres in a straight line from `p`. The goal when there is no route from
    /// `p` (off the map, or walled in), so that an unguidable robot is no worse off than an
    /// unguided one.
    pub fn waypoint(&self, p: Point) -> Point {
        let Some(mut k) = self.start_cell(p) else {
            return self.goal;
        };
        let mut along = 0.0;
        let mut best = None;
        let mut last = self.centre(k);
        loop {
            let Some(next) = self.downhill(k) else {
                // The goal's cell: the goal itself is the route's end.
                if self.line_of_sight(p, self.goal) {
                    best = Some(self.goal);
                }
                break;
            };
            let c = self.centre(next);
            along += dist(last, c);
            if along > LOOKAHEAD {
                break;
            }
            if self.line_of_sight(p, c) {
                best = Some(c);
            }
            last = c;
            k = next;
        }
        match best {
            Some(w) if w == self.goal => w,
            // A waypoint is never within the goal's tolerance of the robot, or the program
            // would take it for the goal: a near one (the route turns close by) is moved out
            // along its own bearing.
            Some(w) => {
                let d = dist(p, w);
                if d >= MIN_AHEAD || d == 0.0 {
                    w
                } else {
                    let f = MIN_AHEAD / d;
                    Point {
                        x: p.x + (w.x - p.x) * f,
                        y: p.y + (w.y - p.y) * f,
                    }
                }
            }
            None => self.goal,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;
    use std::path::Path;

    /// Two rooms joined by a door in the wall at x = 5, the door at y in [4, 5].
    fn two_rooms() -> World {
        let text = "\
name: two_rooms
walls:
  - {from: [0, 0], to: [10, 0]}
  - {from: [10, 0], to: [10, 8]}
  - {from: [10, 8], to: [0, 8]}
  - {from: [0, 8], to: [0, 0]}
  - {from: [5, 0], to: [5, 4]}
  - {from: [5, 5], to: [5, 8]}
";
        World::from_text(Path::new("two_rooms.yaml"), text).expect("the test world loads")
    }

    #[test]
    fn the_waypoint_leads_through_the_door_not_at_the_wall() {
        let world = two_rooms();
        let planner = Planner::new(&world, 0.1);
        let goal = Point { x: 8.0, y: 2.0 };
        let guide = Guide::new(&planner, goal);
        // Straight at the goal is the wall; the route goes up to the door first.
        let w = guide.waypoint(Point { x: 2.0, y: 2.0 });
        assert!(w.y > 2.5, "waypoint {w:?} does not lead towards the door");
        assert!(w.x < 5.0, "waypoint {w:?} is through the wall");
        assert!(dist(w, Point { x: 2.0, y: 2.0 }) <= LOOKAHEAD + 0.2);
        // In the doorway the goal's room is in sight.
        let w = guide.waypoint(Point { x: 5.0, y: 4.5 });
        assert!(
            w.x > 5.0,
            "waypoint {w:?} from the door is not in the goal's room"
        );
        // Near the goal, in sight: the goal itself.
        assert_eq!(guide.waypoint(Point { x: 7.5, y: 2.5 }), goal);
    }

    #[test]
    fn off_the_map_the_waypoint_is_the_goal() {
        let world = two_rooms();
        let planner = Planner::new(&world, 0.1);
        let goal = Point { x: 8.0, y: 2.0 };
        let guide = Guide::new(&planner, goal);
        assert_eq!(guide.waypoint(Point { x: -50.0, y: 3.0 }), goal);
    }
}
