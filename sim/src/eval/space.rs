//! Where a robot can really be in a world: the [`Arena`] samples the world's static
//! clearance once on a grid, takes away everything outside the building and every pocket the
//! robot cannot reach, and keeps the planner and the cells that starts and goals are drawn
//! from.
//!
//! * **Outside**: free space connected (4-connected, through cells more than half a cell from
//!   any obstacle, so it cannot leak through a wall) to the edge of the world is outside the
//!   building, as on a floor plan drawn as outlines. A world whose free space is all open to
//!   its edge (no enclosed space at all: a plaza) is taken as open, and the world's `start`
//!   regions always count as inside: there the world says otherwise.
//! * **Eroded and connected**: the robot's centre can be where the clearance is at least
//!   [`PASS`] (the robot's radius and the goto teacher's most lenient margin); the cells of
//!   that space split into 8-connected components (no corner cutting, as the planner moves),
//!   and only the largest, the map's main free component, is kept. Laser-streak cones beyond
//!   walls, sealed closets and the insides of hollow walls fall away with the rest.
//! * **Starts and goals** lie in the main component with [`ROOM`] of clearance, so any two are
//!   reachable from each other by the planner the goto teacher uses.

use crate::geometry::{dist, pt, Aabb};
use crate::planner::Planner;
use crate::robot::RADIUS;
use crate::world::World;
use crate::world_file::RegionKind;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use trp_runtime::Point;

/// The grid's cell size, metres (the goto teacher plans on the same cells).
pub const CELL: f64 = 0.1;
/// Clearance a cell needs to be part of the space the robot moves through, metres from its
/// centre: the robot's radius and the goto teacher's most lenient margin.
pub const PASS: f64 = crate::route::LENIENT_INFLATE;
/// Clearance of a start or goal, metres from the robot's centre (its radius and 0.15 m).
pub const ROOM: f64 = RADIUS + 0.15;
/// Clearance of a start inside a trap (traps are narrow: 0.8 m leaves 0.4 m), metres.
pub const TRAP_ROOM: f64 = RADIUS + 0.08;

/// The sampled free space of one world; built once per world and shared by every run.
pub struct Arena {
    pub planner: Arc<Planner>,
    /// Per cell: part of the main free component.
    main: Vec<bool>,
    /// The main component's cells with [`ROOM`] of clearance.
    room: Vec<usize>,
    /// Cells judged outside the building.
    pub outside_cells: usize,
    /// Cells of the eroded space not in the main component (islands, closets, streaks).
    pub island_cells: usize,
}

impl Arena {
    pub fn new(world: &World) -> Arena {
        let b = world.bounds;
        let cell = CELL.max((b.width() * b.height() / crate::planner::MAX_CELLS as f64).sqrt());
        let width = ((b.width() / cell).ceil() as usize).max(1);
        let height = ((b.height() / cell).ceil() as usize).max(1);
        let n = width * height;
        let centre = |k: usize| {
            pt(
                b.min.x + ((k % width) as f64 + 0.5) * cell,
                b.min.y + ((k / width) as f64 + 0.5) * cell,
            )
        };
        // The clearance from static obstacles alone (the bounds are not an obstacle here, so
        // that free space running off the edge can be seen), zero inside a box or polygon.
        let raw: Vec<f64> = (0..n)
            .map(|k| {
                let p = centre(k);
                if world.solids.iter().any(|s| s.contains(p)) {
                    return 0.0;
                }
                let mut c = 2.0f64;
                if let Some(g) = &world.grid {
                    c = c.min(g.clearance(p));
                }
                world.walls.distance(p, c)
            })
            .collect();
        let open = |k: usize| raw[k] > 0.5 * cell;
        let outside = flood_outside(width, height, &open);
        let starts: Vec<Aabb> = world
            .regions_of(RegionKind::Start)
            .map(|r| r.area)
            .collect();
        let enclosed = (0..n).any(|k| open(k) && !outside[k]);
        let is_outside =
            |k: usize| enclosed && outside[k] && !starts.iter().any(|a| a.contains(centre(k)));
        let outside_cells = (0..n).filter(|&k| open(k) && is_outside(k)).count();
        // The planner's clearance: static obstacles and the bounds, and nothing outside.
        let clearance: Vec<f32> = (0..n)
            .map(|k| {
                if is_outside(k) {
                    return 0.0;
                }
                let p = centre(k);
                let to_bounds = (p.x - b.min.x)
                    .min(b.max.x - p.x)
                    .min(p.y - b.min.y)
                    .min(b.max.y - p.y)
                    .max(0.0);
                raw[k].min(to_bounds) as f32
            })
            .collect();
        let planner = Planner::from_clearance(b.min, cell, width, height, clearance);
        let (main, total) = main_component(&planner, n);
        let kept = main.iter().filter(|&&m| m).count();
        let room = (0..n)
            .filter(|&k| main[k] && planner.cell_clearance(k) >= ROOM)
            .collect();
        Arena {
            planner: Arc::new(planner),
            main,
            room,
            outside_cells,
            island_cells: total - kept,
        }
    }

    /// Whether `p` lies in the main free component.
    pub fn in_main(&self, p: Point) -> bool {
        self.planner.cell_at(p).is_some_and(|k| self.main[k])
    }

    /// The number of cells starts and goals are drawn from.
    pub fn room_cells(&self) -> usize {
        self.room.len()
    }

    /// A random point of the main component with [`ROOM`] of clearance (checked against the
    /// exact geometry, not only the grid) that `accept` takes; `None` after many tries.
    pub fn draw(
        &self,
        world: &World,
        rng: &mut ChaCha8Rng,
        mut accept: impl FnMut(Point) -> bool,
    ) -> Option<Point> {
        if self.room.is_empty() {
            return None;
        }
        let h = 0.5 * self.planner.cell();
        for _ in 0..4000 {
            let k = self.room[rng.gen_range(0..self.room.len())];
            let c = self.planner.cell_centre(k);
            let p = pt(c.x + rng.gen_range(-h..h), c.y + rng.gen_range(-h..h));
            if self.in_main(p) && world.place_is_free(p, ROOM) && accept(p) {
                return Some(p);
            }
        }
        None
    }

    /// A random point of `area` in the main component with `clearance`.
    pub fn draw_in(
        &self,
        world: &World,
        area: Aabb,
        clearance: f64,
        rng: &mut ChaCha8Rng,
    ) -> Option<Point> {
        for _ in 0..4000 {
            let p = pt(
                rng.gen_range(area.min.x..=area.max.x),
                rng.gen_range(area.min.y..=area.max.y),
            );
            if self.in_main(p) && world.place_is_free(p, clearance) {
                return Some(p);
            }
        }
        None
    }

    /// A random point the robot could drive to from `from` by a route of between `near` and
    /// `far` metres, with `clearance`, that `accept` takes (the operator's nearby free pose).
    /// The route, not the straight line, is measured ([`Arena::drivable_from`]): a point 1 m
    /// away on the other side of a wall is as far as the way round through the door.
    pub fn draw_near(
        &self,
        world: &World,
        from: Point,
        (near, far): (f64, f64),
        clearance: f64,
        rng: &mut ChaCha8Rng,
        mut accept: impl FnMut(Point) -> bool,
    ) -> Option<Point> {
        let reach = self.drivable_from(from, far);
        let cells: Vec<usize> = reach
            .iter()
            .filter(|&(_, &d)| d >= near)
            .map(|(&k, _)| k)
            .collect();
        if cells.is_empty() {
            return None;
        }
        let h = 0.5 * self.planner.cell();
        for _ in 0..600 {
            let c = self
                .planner
                .cell_centre(cells[rng.gen_range(0..cells.len())]);
            let p = pt(c.x + rng.gen_range(-h..h), c.y + rng.gen_range(-h..h));
            // The jittered point stays in a cell of the route search (it may have left it).
            let drivable = self
                .planner
                .cell_at(p)
                .and_then(|k| reach.get(&k))
                .is_some_and(|&d| d <= far);
            if drivable && world.place_is_free(p, clearance) && accept(p) {
                return Some(p);
            }
        }
        None
    }

    /// The cells the robot could drive to from `from` by a route of at most `limit` metres,
    /// each with its route's length (Dijkstra over the grid, 8-connected without corner
    /// cutting, as the planner moves): through the main free component, and within
    /// [`NEAR_START`] of `from` through any cell half the robot's radius from an obstacle, so
    /// that a robot stuck nearer a wall than a route would pass can leave it. Never through a
    /// wall: a cell a wall crosses has less clearance than that.
    pub fn drivable_from(&self, from: Point, limit: f64) -> std::collections::BTreeMap<usize, f64> {
        let mut best = std::collections::BTreeMap::new();
        let Some(start) = self.planner.cell_at(from) else {
            return best;
        };
        let squeeze = (0.5 * RADIUS).max(self.planner.cell());
        let passable = |k: usize| {
            self.main[k]
                || (self.planner.cell_clearance(k) >= squeeze
                    && dist(self.planner.cell_centre(k), from) < NEAR_START)
        };
        let mut heap = std::collections::BinaryHeap::new();
        best.insert(start, 0.0);
        heap.push(Step(0.0, start));
        while let Some(Step(d, k)) = heap.pop() {
            if best.get(&k).is_some_and(|&b| d > b) {
                continue;
            }
            for (nk, diagonal) in self.planner.neighbours(k, &passable) {
                let step = if diagonal {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                } * self.planner.cell();
                let nd = d + step;
                if nd <= limit && best.get(&nk).is_none_or(|&b| nd < b) {
                    best.insert(nk, nd);
                    heap.push(Step(nd, nk));
                }
            }
        }
        best
    }

    /// The straight-line distance from `p` to the nearest main-component cell centre, for
    /// tests and messages.
    pub fn distance_to_main(&self, p: Point) -> f64 {
        let (w, h) = self.planner.dims();
        (0..w * h)
            .filter(|&k| self.main[k])
            .map(|k| dist(self.planner.cell_centre(k), p))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Within this distance of a stuck robot, metres, [`Arena::drivable_from`] lets it through
/// cells tighter than a route would take (as the planner does near a start).
pub const NEAR_START: f64 = 0.6;

/// A route search's entry: the shortest first (a min-heap on the length), ties by cell.
#[derive(PartialEq)]
struct Step(f64, usize);

impl Eq for Step {}

impl Ord for Step {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Step {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The cells reached from the grid's edge through `open` cells, 4-connected.
fn flood_outside(width: usize, height: usize, open: &impl Fn(usize) -> bool) -> Vec<bool> {
    let mut seen = vec![false; width * height];
    let mut stack = Vec::new();
    let push = |k: usize, seen: &mut Vec<bool>, stack: &mut Vec<usize>| {
        if !seen[k] && open(k) {
            seen[k] = true;
            stack.push(k);
        }
    };
    for i in 0..width {
        push(i, &mut seen, &mut stack);
        push((height - 1) * width + i, &mut seen, &mut stack);
    }
    for j in 0..height {
        push(j * width, &mut seen, &mut stack);
        push(j * width + width - 1, &mut seen, &mut stack);
    }
    while let Some(k) = stack.pop() {
        let (i, j) = (k % width, k / width);
        if i > 0 {
            push(k - 1, &mut seen, &mut stack);
        }
        if i + 1 < width {
            push(k + 1, &mut seen, &mut stack);
        }
        if j > 0 {
            push(k - width, &mut seen, &mut stack);
        }
        if j + 1 < height {
            push(k + width, &mut seen, &mut stack);
        }
    }
    seen
}

/// The largest 8-connected component of cells with [`PASS`] of clearance (moving as the
/// planner moves), and how many such cells there are in all.
fn main_component(planner: &Planner, n: usize) -> (Vec<bool>, usize) {
    let passable = |k: usize| planner.cell_clearance(k) >= PASS;
    let mut label = vec![u32::MAX; n];
    let mut sizes: Vec<usize> = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    let mut total = 0;
    for s in 0..n {
        if label[s] != u32::MAX || !passable(s) {
            continue;
        }
        let id = sizes.len() as u32;
        label[s] = id;
        queue.push_back(s);
        let mut size = 0;
        while let Some(k) = queue.pop_front() {
            size += 1;
            for (nk, _) in planner.neighbours(k, &passable) {
                if label[nk] == u32::MAX {
                    label[nk] = id;
                    queue.push_back(nk);
                }
            }
        }
        total += size;
        sizes.push(size);
    }
    // The largest; ties go to the first found, so the choice is deterministic.
    let best = sizes
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))
        .map(|(i, _)| i as u32);
    let main = label.iter().map(|&l| Some(l) == best).collect();
    (main, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn world(text: &str) -> World {
        World::from_text(Path::new("test.yaml"), text).unwrap()
    }

    /// A building drawn as outlines on a larger sheet: a 10 x 8 m outer wall with a door-less
    /// hollow wall (two lines 0.3 m apart) across it, a sealed 1 m closet, and a box.
    const PLAN: &str = r#"
name: plan
bounds: {min: [0, 0], max: [20, 16]}
walls:
  - {from: [5, 4], to: [15, 4]}
  - {from: [15, 4], to: [15, 12]}
  - {from: [15, 12], to: [5, 12]}
  - {from: [5, 12], to: [5, 4]}
  # a hollow wall: a thin closed strip across the building, with a 1.2 m gap to pass
  - {from: [10, 4], to: [10, 9]}
  - {from: [10.3, 4], to: [10.3, 9]}
  - {from: [10, 9], to: [10.3, 9]}
  # a sealed closet
  - {from: [6, 10], to: [7, 10]}
  - {from: [7, 10], to: [7, 11]}
  - {from: [7, 11], to: [6, 11]}
  - {from: [6, 11], to: [6, 10]}
boxes:
  - {center: [12.5, 6], size: [1.2, 1.2]}
"#;

    #[test]
    fn the_outside_hollow_walls_closets_and_boxes_are_no_place_to_start() {
        let w = world(PLAN);
        let a = Arena::new(&w);
        assert!(a.outside_cells > 1000, "{}", a.outside_cells);
        assert!(a.in_main(pt(7.5, 6.0)), "the building's inside");
        assert!(
            a.in_main(pt(12.0, 10.0)),
            "beyond the hollow wall, through the gap"
        );
        for (p, what) in [
            (pt(2.0, 2.0), "outside the building"),
            (pt(18.0, 14.0), "outside the building"),
            (pt(10.15, 6.0), "inside the hollow wall"),
            (pt(6.5, 10.5), "inside the sealed closet"),
            (pt(12.5, 6.0), "inside the box"),
        ] {
            assert!(!a.in_main(p), "{what} {p:?}");
        }
        let mut rng = crate::rng::episode_rng(1, 0);
        for _ in 0..300 {
            let p = a.draw(&w, &mut rng, |_| true).unwrap();
            assert!(
                p.x > 5.25 && p.x < 14.75 && p.y > 4.25 && p.y < 11.75,
                "{p:?}"
            );
            assert!(w.place_is_free(p, ROOM) && !(p.x > 9.9 && p.x < 10.4 && p.y < 9.1));
        }
    }

    #[test]
    fn an_open_world_is_all_inside_and_start_regions_say_otherwise() {
        // Nothing enclosed: free space open to the edge is the world (a plaza).
        let open = world("name: open\nbounds: {min: [0, 0], max: [10, 10]}\nboxes:\n  - {center: [5, 5], size: [1, 1]}\n");
        let a = Arena::new(&open);
        assert_eq!(a.outside_cells, 0);
        assert!(a.in_main(pt(2.0, 2.0)));
        // A start region outside the building keeps that part.
        let with_start = format!(
            "{PLAN}regions:\n  - {{name: yard, kind: start, min: [0.5, 0.5], max: [19.5, 3.5]}}\n"
        );
        let plain = Arena::new(&world(PLAN)).outside_cells;
        let yard = Arena::new(&world(&with_start)).outside_cells;
        // The yard (19 x 3 m, some 5,700 cells) is no longer outside.
        assert!(yard + 5000 < plain, "{yard} vs {plain}");
    }

    #[test]
    fn every_start_and_goal_of_a_world_is_reachable_from_every_other() {
        let w = world(PLAN);
        let a = Arena::new(&w);
        let mut rng = crate::rng::episode_rng(2, 0);
        let pts: Vec<Point> = (0..8)
            .map(|_| a.draw(&w, &mut rng, |_| true).unwrap())
            .collect();
        for &p in &pts {
            for &q in &pts {
                assert!(
                    a.planner.plan(p, q, PASS, RADIUS + 0.01, &[]).is_some(),
                    "{p:?} to {q:?}"
                );
            }
        }
    }
}
