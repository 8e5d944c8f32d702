//! One running episode: the robot's pose, the moving obstacles and the leader, the sensors
//! (laser, sonar ring, odometry) with their noise, and the swept collision check.
//!
//! Order within a tick: the movers step first (a person never walks into the robot: a mover
//! whose next position would overlap the robot waits), then the robot moves in sub-steps no
//! longer than [`robot::MAX_SUBSTEP`], checked against walls, map cells and the movers' new
//! positions; on contact it stays at its last free sub-step and a collision is recorded.

use crate::bvh::Fan;
use crate::geometry::{dist, pt, Disc};
use crate::guide::Guide;
use crate::rng::{split, Normal};
use crate::robot::{self, RADIUS, TICK};
use crate::world::{Motion, MoverSpec, World};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use trp_runtime::trace::{Odom, RawRecord};
use trp_runtime::{Action, Point, Pose, Scan};

/// How close (metres, surface to surface) a mover comes to the robot before it waits.
pub const PERSONAL_SPACE: f64 = 0.2;

/// Ticks a mover on a path waits for the robot before turning back.
pub const PATIENCE: u32 = 30;

/// A moving obstacle (or the leader) during an episode.
#[derive(Debug, Clone)]
pub struct Mover {
    pub spec: MoverSpec,
    pub pos: Point,
    /// Where it is walking to.
    target: Point,
    /// Index of `target` in a path; the walking direction along a non-looping path.
    next: usize,
    forward: bool,
    /// Ticks it has waited for the robot in a row.
    blocked: u32,
    /// Metres walked so far.
    pub travelled: f64,
}

impl Mover {
    /// The waypoint of its path it walks towards (`None` for a random walker).
    pub fn next_waypoint(&self) -> Option<usize> {
        matches!(self.spec.motion, Motion::Path { .. }).then_some(self.next)
    }

    pub fn disc(&self) -> Disc {
        Disc {
            center: self.pos,
            radius: self.spec.radius,
        }
    }
}

/// The simulator state of one episode.
pub struct Sim {
    world: Arc<World>,
    pose: Pose,
    goal: Option<Point>,
    /// Route guidance to the goal, and this tick's waypoint ([`Sim::target`]).
    guide: Option<Guide>,
    waypoint: Option<Point>,
    movers: Vec<Mover>,
    leader: Option<Mover>,
    noise: Normal,
    world_rng: ChaCha8Rng,
    tick: u64,
    odom: Odom,
    in_contact: bool,
    collisions: Vec<Point>,
    distance: f64,
    path: Vec<Point>,
    /// cos and sin of each beam's bearing in the robot frame.
    beams: Vec<(f64, f64)>,
    /// This tick's world-frame beam directions, and the fan caster's scratch.
    dirs: Vec<Point>,
    fan_scratch: Vec<u32>,
    scan: Scan,
    sonar_angles: Vec<f64>,
    sonar: Vec<f64>,
}

impl Sim {
    /// Start an episode at `start`; `rng` is the episode's generator (see [`crate::rng`]).
    /// The start heading is normalised to (-pi, pi] (a huge one would overflow to NaN poses).
    pub fn new(world: Arc<World>, start: Pose, goal: Option<Point>, rng: &mut ChaCha8Rng) -> Sim {
        let start = Pose {
            theta: trp_runtime::nav::normalize_angle(start.theta),
            ..start
        };
        let noise = Normal::new(split(rng));
        let mut world_rng = split(rng);
        let movers = world
            .movers
            .iter()
            .map(|m| start_mover(&world, m, start, &mut world_rng))
            .collect();
        let leader = world
            .leader
            .as_ref()
            .map(|m| start_mover(&world, m, start, &mut world_rng));
        let laser = &world.laser;
        let fov = laser.fov_deg.to_radians();
        let increment = fov / (laser.beams - 1) as f64;
        let angle_min = -fov / 2.0;
        let beams = (0..laser.beams).map(|i| {
            let a = angle_min + i as f64 * increment;
            (a.cos(), a.sin())
        });
        let n = world.sonar.count;
        // Spread over the back half, from +90 deg round the back to -90 deg.
        let sonar_angles = (0..n)
            .map(|i| {
                let f = if n > 1 {
                    i as f64 / (n - 1) as f64
                } else {
                    0.5
                };
                std::f64::consts::FRAC_PI_2 + f * std::f64::consts::PI
            })
            .collect();
        let scan = Scan {
            angle_min,
            angle_increment: increment,
            range_min: laser.range_min,
            range_max: laser.max_range,
            ranges: vec![laser.max_range; laser.beams],
        };
        let mut sim = Sim {
            beams: beams.collect(),
            dirs: Vec::new(),
            fan_scratch: Vec::new(),
            world,
            pose: start,
            goal,
            guide: None,
            waypoint: None,
            movers,
            leader,
            noise,
            world_rng,
            tick: 0,
            odom: Odom::default(),
            in_contact: false,
            collisions: Vec::new(),
            distance: 0.0,
            path: vec![pt(start.x, start.y)],
            scan,
            sonar_angles,
            sonar: vec![0.0; n],
        };
        sim.sense();
        sim
    }

    pub fn world(&self) -> &Arc<World> {
        &self.world
    }
    pub fn pose(&self) -> Pose {
        self.pose
    }
    /// The task's goal, on which the episode is judged.
    pub fn goal(&self) -> Option<Point> {
        self.goal
    }

    /// Guide the robot to its goal along the map's route ([`crate::guide`]): from now on the
    /// robot is told [`Sim::target`], the waypoint, instead of the goal.
    pub fn set_guide(&mut self, guide: Option<Guide>) {
        self.guide = guide;
        self.update_waypoint();
    }

    /// Where the robot is told to go: the guide's waypoint when guided, else the goal. The
    /// State's `goal` and the raw trace's.
    pub fn target(&self) -> Option<Point> {
        self.waypoint.or(self.goal)
    }

    /// The guide's waypoint, when the robot is guided ([`Sim::set_guide`]).
    pub fn waypoint(&self) -> Option<Point> {
        self.waypoint
    }

    fn update_waypoint(&mut self) {
        let here = pt(self.pose.x, self.pose.y);
        self.waypoint = self.guide.as_mut().map(|g| g.waypoint(&self.world, here));
    }
    pub fn tick(&self) -> u64 {
        self.tick
    }
    /// Seconds since the start (`tick / 10`, exact in decimal).
    pub fn time(&self) -> f64 {
        self.tick as f64 / 10.0
    }
    pub fn scan(&self) -> &Scan {
        &self.scan
    }
    pub fn sonar(&self) -> &[f64] {
        &self.sonar
    }
    pub fn odom(&self) -> Odom {
        self.odom
    }
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }
    pub fn leader(&self) -> Option<&Mover> {
        self.leader.as_ref()
    }
    /// Where each collision began.
    pub fn collisions(&self) -> &[Point] {
        &self.collisions
    }
    /// Whether the robot was pushing against something in the last tick.
    pub fn in_contact(&self) -> bool {
        self.in_contact
    }
    /// Metres driven.
    pub fn distance(&self) -> f64 {
        self.distance
    }
    /// The robot's positions, one per tick.
    pub fn path(&self) -> &[Point] {
        &self.path
    }

    /// An obstacle close behind: a sonar less than 45 deg from straight back reads less than
    /// the world's `rear_threshold` from the robot's surface. (The diagonal sonars are left out:
    /// in a narrow corridor they see the side walls, which are not behind.)
    pub fn rear(&self) -> bool {
        let threshold = RADIUS + self.world.sonar.rear_threshold;
        self.sonar_angles.iter().zip(&self.sonar).any(|(&a, &r)| {
            (a - std::f64::consts::PI).abs() < std::f64::consts::FRAC_PI_4 - 1e-9 && r < threshold
        })
    }

    /// The discs the sensors see and the robot can hit: movers and the leader.
    pub fn discs(&self) -> impl Iterator<Item = Disc> + '_ {
        self.movers
            .iter()
            .chain(self.leader.as_ref())
            .map(Mover::disc)
    }

    /// The exact range along a world-frame direction from `origin` (no noise).
    #[inline]
    pub fn cast(&self, origin: Point, dir: Point, max: f64) -> f64 {
        let mut best = self.world.cast_static(origin, dir, max).unwrap_or(max);
        for d in self.discs() {
            if let Some(t) = d.ray_hit(origin, dir) {
                best = best.min(t);
            }
        }
        best
    }

    /// Read the laser and the sonar ring at the current pose.
    pub fn sense(&mut self) {
        self.update_waypoint();
        let (s, c) = self.pose.theta.sin_cos();
        let origin = pt(self.pose.x, self.pose.y);
        let max = self.world.laser.max_range;
        let sigma = self.world.laser.noise_sigma;
        // Static geometry first: the grid ray by ray, the walls as one fan; then the movers.
        self.dirs.clear();
        self.dirs.extend(
            self.beams
                .iter()
                .map(|&(bc, bs)| pt(c * bc - s * bs, s * bc + c * bs)),
        );
        let mut ranges = std::mem::take(&mut self.scan.ranges);
        match &self.world.grid {
            Some(g) => {
                for (r, d) in ranges.iter_mut().zip(&self.dirs) {
                    *r = g.cast(origin, *d, max).unwrap_or(max);
                }
            }
            None => ranges.fill(max),
        }
        let first = self.pose.theta + self.scan.angle_min;
        let fan = Fan {
            origin,
            dirs: &self.dirs,
            first,
            step: self.scan.angle_increment,
            max,
        };
        self.world
            .walls
            .cast_fan(&fan, &mut ranges, &mut self.fan_scratch);
        let discs: Vec<Disc> = self.discs().collect();
        for (r, d) in ranges.iter_mut().zip(&self.dirs) {
            for disc in &discs {
                if let Some(t) = disc.ray_hit(origin, *d) {
                    *r = r.min(t);
                }
            }
            if *r < max && sigma > 0.0 {
                *r = (*r + sigma * self.noise.sample()).clamp(0.0, max - 1e-3);
            }
            // Millimetre resolution, like the LMS200's; keeps traces short and exact.
            *r = (*r * 1000.0).round() / 1000.0;
        }
        self.scan.ranges = ranges;
        let sonar_max = self.world.sonar.max_range;
        let sonar_sigma = self.world.sonar.noise_sigma;
        for k in 0..self.sonar_angles.len() {
            // A sonar sees a cone: the nearest of three rays over +-7.5 deg.
            let mut r = sonar_max;
            for spread in [-7.5f64, 0.0, 7.5] {
                let a = self.pose.theta + self.sonar_angles[k] + spread.to_radians();
                r = r.min(self.cast(origin, pt(a.cos(), a.sin()), sonar_max));
            }
            if r < sonar_max && sonar_sigma > 0.0 {
                r = (r + sonar_sigma * self.noise.sample()).clamp(0.0, sonar_max);
            }
            self.sonar[k] = (r * 1000.0).round() / 1000.0;
        }
    }

    /// The raw-trace record of the current tick.
    pub fn record(&self, action: Option<Action>) -> RawRecord {
        RawRecord {
            t: self.time(),
            pose: self.pose,
            odom: self.odom,
            scan: self.scan.clone(),
            sonar: Some(self.sonar.clone()),
            goal: self.target(),
            action,
        }
    }

    /// Put the robot down at `pose` (an operator's intervention): no motion is counted, the
    /// contact ends, and the path's last point becomes the new place.
    pub fn place_robot(&mut self, pose: Pose) {
        self.pose = Pose {
            theta: trp_runtime::nav::normalize_angle(pose.theta),
            ..pose
        };
        self.in_contact = false;
        self.odom = Odom::default();
        if let Some(last) = self.path.last_mut() {
            *last = pt(pose.x, pose.y);
        }
        self.sense();
    }

    /// Start the leader at `pos` on its path, walking towards waypoint `next` (an episode that
    /// joins the leader part way along its route).
    pub fn place_leader(&mut self, pos: Point, next: usize) {
        if let Some(l) = self.leader.as_mut() {
            if let Motion::Path { points, .. } = &l.spec.motion {
                if let Some(&target) = points.get(next) {
                    l.pos = pos;
                    l.next = next;
                    l.target = target;
                    l.forward = true;
                }
            }
        }
        self.sense();
    }

    /// Whether the robot's disc at `p` touches nothing.
    pub fn robot_fits(&self, p: Point) -> bool {
        self.world.disc_is_free(p, RADIUS)
            && self.discs().all(|d| dist(d.center, p) >= d.radius + RADIUS)
    }

    /// Advance one tick with `action`, then read the sensors. Returns whether the robot hit
    /// something during the tick.
    pub fn step(&mut self, action: Action) -> bool {
        self.step_movers();
        let (v, w) = robot::velocity(action);
        let travel = v * TICK;
        let n = ((travel.abs() / robot::MAX_SUBSTEP).ceil() as usize).max(1);
        let before = self.pose;
        let mut pose = self.pose;
        let mut hit = false;
        for _ in 0..n {
            let theta = pose.theta + w * TICK / n as f64;
            let mid = 0.5 * (pose.theta + theta);
            let next = Pose {
                x: pose.x + travel / n as f64 * mid.cos(),
                y: pose.y + travel / n as f64 * mid.sin(),
                theta: trp_runtime::nav::normalize_angle(theta),
            };
            if travel != 0.0 && !self.robot_fits(pt(next.x, next.y)) {
                hit = true;
                break;
            }
            pose = next;
        }
        let moved = dist(pt(before.x, before.y), pt(pose.x, pose.y));
        let turned = trp_runtime::nav::normalize_angle(pose.theta - before.theta);
        let noise = self.world.odometry.noise;
        let (mut ov, mut ow) = (moved.copysign(v) / TICK, turned / TICK);
        if noise > 0.0 {
            ov *= 1.0 + noise * self.noise.sample();
            ow *= 1.0 + noise * self.noise.sample();
        }
        self.odom = Odom { v: ov, w: ow };
        self.distance += moved;
        self.pose = pose;
        if hit && !self.in_contact {
            self.collisions.push(pt(pose.x, pose.y));
        }
        self.in_contact = hit;
        self.tick += 1;
        self.path.push(pt(pose.x, pose.y));
        self.sense();
        hit
    }

    fn step_movers(&mut self) {
        let robot = pt(self.pose.x, self.pose.y);
        let world = Arc::clone(&self.world);
        for m in self.movers.iter_mut().chain(self.leader.as_mut()) {
            step_mover(&world, m, robot, &mut self.world_rng);
        }
    }
}

fn start_mover(world: &World, spec: &MoverSpec, robot: Pose, rng: &mut ChaCha8Rng) -> Mover {
    let mut m = Mover {
        spec: spec.clone(),
        pos: spec.start,
        target: spec.start,
        next: 0,
        forward: true,
        blocked: 0,
        travelled: 0.0,
    };
    match &spec.motion {
        Motion::Path { points, .. } => {
            m.next = 1.min(points.len() - 1);
            m.target = points[m.next];
        }
        Motion::RandomWalk { area } => {
            // Somewhere free, and not on top of the robot.
            let room = spec.radius + RADIUS + PERSONAL_SPACE;
            let robot = pt(robot.x, robot.y);
            if let Some(p) = (0..10).find_map(|_| {
                random_free_point(world, area, spec.radius, rng).filter(|&p| dist(p, robot) >= room)
            }) {
                m.pos = p;
            }
            m.target = m.pos;
        }
    }
    m
}

fn random_free_point(
    world: &World,
    area: &crate::geometry::Aabb,
    radius: f64,
    rng: &mut ChaCha8Rng,
) -> Option<Point> {
    (0..30).find_map(|_| {
        let p = pt(
            rng.gen_range(area.min.x..=area.max.x),
            rng.gen_range(area.min.y..=area.max.y),
        );
        world.place_is_free(p, radius + 0.05).then_some(p)
    })
}

/// Whether a disc can walk straight from `a` to `b` (checked every 0.1 m).
fn walkable(world: &World, a: Point, b: Point, radius: f64) -> bool {
    let n = (dist(a, b) / 0.1).ceil().max(1.0) as usize;
    (0..=n).all(|i| {
        let f = i as f64 / n as f64;
        world.disc_is_free(pt(a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f), radius)
    })
}

fn step_mover(world: &World, m: &mut Mover, robot: Point, rng: &mut ChaCha8Rng) {
    let step = m.spec.speed * TICK;
    if dist(m.pos, m.target) < 1e-9 {
        match &m.spec.motion {
            Motion::Path { points, looped } => {
                if points.len() < 2 {
                    return;
                }
                let last = points.len() - 1;
                m.next = match (*looped, m.forward) {
                    (true, true) => (m.next + 1) % points.len(),
                    (true, false) => (m.next + last) % points.len(),
                    (false, true) if m.next == last => {
                        m.forward = false;
                        last - 1
                    }
                    (false, true) => m.next + 1,
                    (false, false) if m.next == 0 => {
                        m.forward = true;
                        1
                    }
                    (false, false) => m.next - 1,
                };
                m.target = points[m.next];
            }
            Motion::RandomWalk { area } => {
                let pos = m.pos;
                let radius = m.spec.radius;
                if let Some(p) = (0..10).find_map(|_| {
                    random_free_point(world, area, radius, rng)
                        .filter(|&p| walkable(world, pos, p, radius))
                }) {
                    m.target = p;
                }
                return;
            }
        }
    }
    let d = dist(m.pos, m.target);
    let f = (step / d).min(1.0);
    let next = pt(
        m.pos.x + (m.target.x - m.pos.x) * f,
        m.pos.y + (m.target.y - m.pos.y) * f,
    );
    // People and the leader wait rather than come within arm's length of the robot
    // ([`PERSONAL_SPACE`]), so only the robot can cause a collision with them.
    // A step that takes it farther from the robot is always allowed: one already within arm's
    // length (the robot drove up to it) walks away rather than freezing for ever.
    let keep = m.spec.radius + RADIUS + PERSONAL_SPACE;
    if dist(next, robot) < keep && dist(next, robot) <= dist(m.pos, robot) {
        // A person walking at random turns elsewhere; one on a path waits, and after
        // [`PATIENCE`] ticks turns back the way it came.
        m.blocked += 1;
        match &m.spec.motion {
            Motion::RandomWalk { .. } => m.target = m.pos,
            Motion::Path { points, looped } if m.blocked > PATIENCE && points.len() >= 2 => {
                m.blocked = 0;
                m.forward = !m.forward;
                let len = points.len();
                m.next = match (*looped, m.forward) {
                    (true, true) => (m.next + 1) % len,
                    (true, false) => (m.next + len - 1) % len,
                    // Walking back towards the waypoint it last passed.
                    (false, true) => (m.next + 1).min(len - 1),
                    (false, false) => m.next.saturating_sub(1),
                };
                m.target = points[m.next];
            }
            Motion::Path { .. } => {}
        }
        return;
    }
    m.blocked = 0;
    m.travelled += dist(m.pos, next);
    m.pos = if f >= 1.0 { m.target } else { next };
}
