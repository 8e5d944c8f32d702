//! Route guidance for goto: the navigation layer of a robot that has its building's map.
//!
//! A reactive TRP sees only what its laser sees and the goal's bearing. In a building whose
//! rooms open off corridors it cannot know which door leads on, and nor could a person
//! without the plan. The goto teacher has the plan. A deployed robot has it too, as its
//! gmapping map or the building's floor plan, and a route planner that feeds the reactive
//! layer one nearby place at a time. [`Guide`] is that planner: it gives the robot's program
//! a **waypoint**, the place [`crate::route::LOOKAHEAD`] metres along the route to the goal
//! (where the goto teacher steers), and the program steers there, avoids what the map did not show (people,
//! chairs) and stops at the goal. The State's `goal` is the waypoint;
//! the task is still judged on the real goal.
//!
//! The route is the teacher's own ([`crate::route::RouteFollower`]: A* on the map, the
//! comfortable route unless the narrow one is much shorter), planned again when the robot is
//! pushed off it by a person or lifted by the operator, so it is guided on from where it
//! stands. The guide never plans round people: avoiding them is the program's job.

use crate::geometry::dist;
use crate::planner::Planner;
use crate::route::{self, RouteFollower};
use crate::world::World;
use std::sync::Arc;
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

    /// The guidance named `name` (`none` or `route`).
    pub fn from_name(name: &str) -> Option<Guidance> {
        match name {
            "none" => Some(Guidance::None),
            "route" => Some(Guidance::Route),
            _ => None,
        }
    }
}

/// The least distance of a waypoint from the robot (unless it is the goal), metres: beyond
/// the goal's tolerance ([`trp_runtime::nav::GOAL_TOLERANCE`]), so a program never stops at a
/// waypoint.
pub const MIN_AHEAD: f64 = 0.8;

/// Waypoints towards one goal: the goto teacher's route following, over a shared planner.
pub struct Guide {
    goal: Point,
    route: RouteFollower,
}

impl Guide {
    /// Guidance to `goal`, planning on `planner`.
    pub fn new(planner: Arc<Planner>, goal: Point) -> Guide {
        Guide {
            goal,
            route: RouteFollower::new(Some(planner)),
        }
    }

    /// Where the robot at `p` should steer: the goto teacher's steering point
    /// ([`crate::route::LOOKAHEAD`] along its route), moved out along its bearing to at least
    /// [`MIN_AHEAD`] from the robot unless it is the goal itself. The goal when there is no
    /// route from `p`, so that an unguidable robot is no worse off than an unguided one.
    pub fn waypoint(&mut self, world: &World, p: Point) -> Point {
        let Some(point) = route::steer(&mut self.route, world, p, self.goal) else {
            return self.goal;
        };
        let d = dist(p, point);
        if point == self.goal || d >= MIN_AHEAD || d == 0.0 {
            return point;
        }
        // A waypoint within the goal's tolerance would be taken for the goal.
        let f = MIN_AHEAD / d;
        Point {
            x: p.x + (point.x - p.x) * f,
            y: p.y + (point.y - p.y) * f,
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
        let planner = Arc::new(Planner::new(&world, 0.1));
        let goal = Point { x: 8.0, y: 2.0 };
        let waypoint = |p: Point| Guide::new(Arc::clone(&planner), goal).waypoint(&world, p);
        // Straight at the goal is the wall; the route goes up to the door first.
        let here = Point { x: 2.0, y: 2.0 };
        let w = waypoint(here);
        let bearing = |q: Point| (q.y - here.y).atan2(q.x - here.x);
        let door = Point { x: 5.0, y: 4.5 };
        assert!(
            (bearing(w) - bearing(door)).abs() < (bearing(w) - bearing(goal)).abs(),
            "waypoint {w:?} does not lead towards the door"
        );
        let d = dist(w, here);
        assert!(
            (MIN_AHEAD - 1e-9..=MIN_AHEAD + 0.2).contains(&d),
            "waypoint {d} m away"
        );
        // In the doorway the route turns into the goal's room.
        let w = waypoint(Point { x: 5.0, y: 4.5 });
        assert!(
            w.x > 5.0,
            "waypoint {w:?} from the door is not in the goal's room"
        );
        // Near the goal: the goal itself.
        assert_eq!(waypoint(Point { x: 7.7, y: 2.3 }), goal);
    }

    #[test]
    fn off_the_map_the_waypoint_is_the_goal() {
        let world = two_rooms();
        let planner = Arc::new(Planner::new(&world, 0.1));
        let goal = Point { x: 8.0, y: 2.0 };
        let mut guide = Guide::new(planner, goal);
        assert_eq!(guide.waypoint(&world, Point { x: -50.0, y: 3.0 }), goal);
    }
}
