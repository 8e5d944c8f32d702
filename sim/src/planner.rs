//! A* on an inflated occupancy grid of a world: the route knowledge of a person who knows the
//! building, used by the goto demonstrator and to check that a random goal is reachable.
//!
//! The grid is the world's free space sampled every `cell` metres; a cell is passable when its
//! clearance is at least the inflation radius. Steps near walls cost more, so routes keep to
//! the middle of corridors and doorways like a person's.

use crate::geometry::{dist, pt, Disc};
use crate::world::World;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use trp_runtime::Point;

/// The most cells a planner grid has (16 MB of clearances).
pub const MAX_CELLS: usize = 4_000_000;

/// Clearance beyond which a cell costs nothing extra, metres.
const COMFORT: f64 = 0.9;

pub struct Planner {
    width: usize,
    height: usize,
    cell: f64,
    origin: Point,
    clearance: Vec<f32>,
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    k: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(other.k.cmp(&self.k))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Planner {
    /// Sample `world` every `cell` metres, coarser if that would take more than
    /// [`MAX_CELLS`] cells (a huge world must not exhaust memory).
    pub fn new(world: &World, cell: f64) -> Planner {
        let b = world.bounds;
        let cell = cell.max((b.width() * b.height() / MAX_CELLS as f64).sqrt());
        let width = ((b.width() / cell).ceil() as usize).max(1);
        let height = ((b.height() / cell).ceil() as usize).max(1);
        let mut clearance = Vec::with_capacity(width * height);
        for j in 0..height {
            for i in 0..width {
                let c = pt(
                    b.min.x + (i as f64 + 0.5) * cell,
                    b.min.y + (j as f64 + 0.5) * cell,
                );
                clearance.push(world.clearance(c, 2.0) as f32);
            }
        }
        Planner {
            width,
            height,
            cell,
            origin: b.min,
            clearance,
        }
    }

    /// A planner over clearances already sampled at the centres of a `width` x `height` grid of
    /// `cell`-metre cells whose corner is `origin` (row by row from the bottom), so that a
    /// caller that samples the world once (the eval arena) need not sample it twice.
    pub fn from_clearance(
        origin: Point,
        cell: f64,
        width: usize,
        height: usize,
        clearance: Vec<f32>,
    ) -> Planner {
        debug_assert_eq!(clearance.len(), width * height);
        Planner {
            width,
            height,
            cell,
            origin,
            clearance,
        }
    }

    /// The cell size actually used, metres (coarser than asked for in a huge world).
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Cells across and up.
    pub fn dims(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The cell `p` lies in, if inside the grid.
    pub fn cell_at(&self, p: Point) -> Option<usize> {
        self.cell_of(p)
    }

    /// The centre of cell `k`.
    pub fn cell_centre(&self, k: usize) -> Point {
        self.centre(k)
    }

    /// The clearance of cell `k` as sampled, metres.
    pub fn cell_clearance(&self, k: usize) -> f64 {
        f64::from(self.clearance[k])
    }

    /// The length of the shortest route from every cell to `to` through cells of at least
    /// `inflate` clearance (Dijkstra over the 8-connected grid), metres; `INFINITY` where
    /// none. The route distances the eval operator measures goto's progress with.
    pub fn distance_field(&self, to: Point, inflate: f64) -> Vec<f32> {
        let n = self.width * self.height;
        let mut d = vec![f64::INFINITY; n];
        let Some(goal) = self.cell_of(to) else {
            return vec![f32::INFINITY; n];
        };
        let mut heap = BinaryHeap::new();
        d[goal] = 0.0;
        heap.push(Open { f: 0.0, k: goal });
        let passable = |c: usize| f64::from(self.clearance[c]) >= inflate;
        while let Some(Open { f, k }) = heap.pop() {
            if f > d[k] {
                continue;
            }
            for (nk, diagonal) in self.neighbours(k, &passable) {
                let step = if diagonal {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                } * self.cell;
                let nd = f + step;
                if nd < d[nk] {
                    d[nk] = nd;
                    heap.push(Open { f: nd, k: nk });
                }
            }
        }
        d.into_iter().map(|v| v as f32).collect()
    }

    /// The cost of a step into cell `k`: its length, more near walls.
    fn step_cost(&self, k: usize, diagonal: bool) -> f64 {
        let step = if diagonal {
            std::f64::consts::SQRT_2
        } else {
            1.0
        } * self.cell;
        let c = f64::from(self.clearance[k]);
        step * (1.0 + 4.0 * (COMFORT - c).max(0.0))
    }

    /// `Some(why)` when the world was too large for cells of `asked` metres within
    /// [`MAX_CELLS`] and the grid had to be coarsened beyond the robot's radius, so that it
    /// would miss walls and doors: no plan on it can be trusted.
    pub fn too_coarse(&self, asked: f64) -> Option<String> {
        (self.cell > asked.max(crate::robot::RADIUS)).then(|| {
            format!(
                "the world is too large to plan in: {} x {} m in the planner's {MAX_CELLS} cells makes them {} m wide, too coarse to find walls and doors (it needs {asked} m)",
                crate::geometry::metres(self.width as f64 * self.cell),
                crate::geometry::metres(self.height as f64 * self.cell),
                crate::geometry::metres(self.cell),
            )
        })
    }

    fn cell_of(&self, p: Point) -> Option<usize> {
        let i = ((p.x - self.origin.x) / self.cell).floor();
        let j = ((p.y - self.origin.y) / self.cell).floor();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.width && (j as usize) < self.height)
            .then(|| j as usize * self.width + i as usize)
    }

    fn centre(&self, k: usize) -> Point {
        pt(
            self.origin.x + ((k % self.width) as f64 + 0.5) * self.cell,
            self.origin.y + ((k / self.width) as f64 + 0.5) * self.cell,
        )
    }

    /// The clearance at `p` as the planner sampled it (0 outside).
    pub fn clearance_at(&self, p: Point) -> f64 {
        self.cell_of(p)
            .map_or(0.0, |k| f64::from(self.clearance[k]))
    }

    /// The passable 8-connected neighbours of cell `k`, each with whether the step is
    /// diagonal; a diagonal step needs both cells it passes between to be passable too (no
    /// corner cutting).
    pub(crate) fn neighbours<'a>(
        &'a self,
        k: usize,
        passable: &'a impl Fn(usize) -> bool,
    ) -> impl Iterator<Item = (usize, bool)> + 'a {
        const STEPS: [(i64, i64); 8] = [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ];
        let (w, h) = (self.width as i64, self.height as i64);
        let (i, j) = ((k % self.width) as i64, (k / self.width) as i64);
        let index = move |ci: i64, cj: i64| cj as usize * self.width + ci as usize;
        STEPS.into_iter().filter_map(move |(di, dj)| {
            let (ni, nj) = (i + di, j + dj);
            if ni < 0 || nj < 0 || ni >= w || nj >= h || !passable(index(ni, nj)) {
                return None;
            }
            let diagonal = di != 0 && dj != 0;
            if diagonal && (!passable(index(ni, j)) || !passable(index(i, nj))) {
                return None;
            }
            Some((index(ni, nj), diagonal))
        })
    }

    /// The centres of every cell reachable from `from` through cells at least `inflate` from
    /// obstacles (within 0.6 m of `from`, `fit` suffices), 8-connected, without corner cutting.
    pub fn reachable(&self, from: Point, inflate: f64, fit: f64) -> Vec<Point> {
        let Some(start) = self.cell_of(from) else {
            return Vec::new();
        };
        let passable = |k: usize| {
            let c = f64::from(self.clearance[k]);
            c >= inflate || (c >= fit && dist(self.centre(k), from) < 0.6)
        };
        let mut seen = vec![false; self.width * self.height];
        let mut queue = std::collections::VecDeque::from([start]);
        seen[start] = true;
        let mut out = Vec::new();
        while let Some(k) = queue.pop_front() {
            out.push(self.centre(k));
            for (nk, _) in self.neighbours(k, &passable) {
                if !seen[nk] {
                    seen[nk] = true;
                    queue.push_back(nk);
                }
            }
        }
        out
    }

    /// A route from `from` to `to` through cells at least `inflate` from static obstacles and
    /// from the `avoid` discs, as waypoints from `from` to `to`; `None` when there is none.
    /// Cells within 0.6 m of `from` only need to fit the robot, so a start beside a wall works.
    pub fn plan(
        &self,
        from: Point,
        to: Point,
        inflate: f64,
        fit: f64,
        avoid: &[Disc],
    ) -> Option<Vec<Point>> {
        let start = self.cell_of(from)?;
        let goal = self.cell_of(to)?;
        let passable = |k: usize| {
            let c = f64::from(self.clearance[k]);
            let p = self.centre(k);
            let near_start = dist(p, from) < 0.6;
            (c >= inflate || (near_start && c >= fit))
                && avoid
                    .iter()
                    .all(|d| dist(d.center, p) >= d.radius + inflate)
        };
        if !passable(goal) {
            return None;
        }
        let n = self.width * self.height;
        let mut g = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        g[start] = 0.0;
        heap.push(Open {
            f: dist(from, to),
            k: start,
        });
        let target = self.centre(goal);
        while let Some(Open { k, .. }) = heap.pop() {
            if k == goal {
                let mut route = vec![to];
                let mut c = parent[k];
                while c != usize::MAX && c != start {
                    route.push(self.centre(c));
                    c = parent[c];
                }
                route.push(from);
                route.reverse();
                return Some(route);
            }
            for (nk, diagonal) in self.neighbours(k, &passable) {
                let ng = g[k] + self.step_cost(nk, diagonal);
                if ng < g[nk] {
                    g[nk] = ng;
                    parent[nk] = k;
                    heap.push(Open {
                        f: ng + dist(self.centre(nk), target),
                        k: nk,
                    });
                }
            }
        }
        None
    }
}
