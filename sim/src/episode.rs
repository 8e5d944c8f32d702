//! Episodes: where a task starts and ends (random start poses and goals, per skill), the loop
//! that drives a controller through the simulator and writes the raw trace, and the summary
//! an episode leaves (outcome, ticks, collisions, distance).

use crate::demo::{Demonstrator, Skill};
use crate::error::{Result, SimError};
use crate::geometry::{dist, pt, show};
use crate::observe::Perception;
use crate::planner::Planner;
use crate::robot::RADIUS;
use crate::sim::Sim;
use crate::world::World;
use crate::world_file::RegionKind;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use trp_runtime::nav::{normalize_angle, GOAL_TOLERANCE};
use trp_runtime::trace::RawRecord;
use trp_runtime::{Action, Controller, Decision, Point, Pose, State};

/// How an episode ended. Only [`Outcome::Goal`] (and, for wander, [`Outcome::Completed`])
/// is a success, and only without a collision: any collision fails any task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The task was achieved (goto: within the goal tolerance and stopped; orient: facing the goal within
    /// [`FACING_TOLERANCE`] and stopped (or answering `nil`); leave_trap: the robot's disc
    /// wholly out of the trap region; follow: the leader walked [`FOLLOW_DISTANCE`] with the
    /// follower in the band all the way).
    Goal,
    /// The robot hit something: a failure of every task.
    Collision,
    /// The ticks ran out before the task was achieved.
    Timeout,
    /// The controller found no applicable rule.
    NoRule,
    /// The controller answered `nil` (its own goal holds) but the task is not achieved.
    Nil,
    /// follow: the leader got more than [`LOST_AT`] away.
    Lost,
    /// follow: the follower came nearer the leader than [`FOLLOW_NEAR`].
    TooClose,
    /// wander: the full time was driven, covering [`WANDER_SPEED`] on average.
    Completed,
    /// wander: the full time passed without a collision but the robot covered less than
    /// [`WANDER_SPEED`] on average (turning on the spot is not wandering).
    Idle,
    /// The operator had to step in more than [`MAX_INTERVENTIONS`] times.
    Stuck,
    /// The controller faulted (the interpreter abandoned a tick); set by the caller.
    Fault,
}

/// follow: the leader must walk this far for success, metres.
pub const FOLLOW_DISTANCE: f64 = 10.0;
/// follow: farther than this from the leader (centre to centre) is lost, metres.
pub const LOST_AT: f64 = 3.0;
/// follow: nearer than this to the leader (centre to centre: 0.1 m between the two
/// surfaces) is too close, metres.
pub const FOLLOW_NEAR: f64 = 0.6;
/// orient: the heading error counted as facing the goal, radians (about 11 deg).
pub const FACING_TOLERANCE: f64 = 0.2;
/// wander: the least average speed over the episode, metres per second (a quarter of full
/// speed; 6 m in a minute).
pub const WANDER_SPEED: f64 = 0.1;
/// Interventions an episode may need and still succeed.
pub const MAX_INTERVENTIONS: u32 = 2;

/// Someone who watches an episode and steps in when the robot is stuck: called after every
/// tick, it returns whether it moved the robot (see [`crate::eval::Operator`]).
pub trait Watcher {
    fn watch(&mut self, sim: &mut Sim) -> bool;
}

impl Skill {
    /// A default episode length, ticks.
    pub fn default_ticks(self) -> u64 {
        match self {
            Skill::Wander => 600,
            Skill::Orient => 600,
            Skill::LeaveTrap => 400,
            Skill::Follow => 700,
            Skill::Goto => 3000,
        }
    }
}

/// The one-line summary of an episode.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub episode: u64,
    pub world: String,
    pub skill: &'static str,
    pub outcome: Outcome,
    pub success: bool,
    pub ticks: u64,
    pub collisions: usize,
    /// Times the operator moved the robot (only under `trp eval`).
    pub interventions: u32,
    /// Metres driven.
    pub distance: f64,
    /// Poses and the goal are rounded to the millimetre (and 0.1 mrad).
    pub start: Pose,
    pub goal: Option<Point>,
    /// Where the robot ended.
    pub end: Pose,
}

/// Anything that drives the simulated robot: a plain controller (a TRP) sees only the State;
/// a demonstrator is also taught the ground truth first.
pub enum Driver<'a> {
    Program(&'a mut dyn Controller),
    Teacher(&'a mut dyn Demonstrator),
}

impl Driver<'_> {
    /// Decide into `out` (one `Decision` reused for the whole episode, so a TRP's ticks do
    /// not allocate).
    fn decide(&mut self, sim: &Sim, state: &State, out: &mut Decision) {
        match self {
            Driver::Program(c) => c.tick_into(state, out),
            Driver::Teacher(d) => {
                d.observe(sim);
                d.tick_into(state, out)
            }
        }
    }

    fn new_decision(&self) -> Decision {
        match self {
            Driver::Program(c) => c.new_decision(),
            Driver::Teacher(d) => d.new_decision(),
        }
    }
}

/// Options of [`run`].
pub struct RunOptions {
    pub skill: Skill,
    pub max_ticks: u64,
    /// End the episode at the first collision (demonstrations), or drive on and count them.
    pub stop_on_collision: bool,
}

/// Drive `driver` through `sim` until the task ends; `sink` receives the raw record of each
/// tick (the state sensed and the action taken in it).
pub fn run(
    sim: &mut Sim,
    driver: &mut Driver<'_>,
    perception: &mut Perception,
    options: &RunOptions,
    episode: u64,
    sink: impl FnMut(&RawRecord) -> std::io::Result<()>,
) -> std::io::Result<Summary> {
    run_watched(sim, driver, perception, options, None, episode, sink)
}

/// [`run`] with an operator watching, who may move the robot when it is stuck; more than
/// [`MAX_INTERVENTIONS`] end the episode as [`Outcome::Stuck`].
pub fn run_watched(
    sim: &mut Sim,
    driver: &mut Driver<'_>,
    perception: &mut Perception,
    options: &RunOptions,
    watcher: Option<&mut dyn Watcher>,
    episode: u64,
    mut sink: impl FnMut(&RawRecord) -> std::io::Result<()>,
) -> std::io::Result<Summary> {
    run_inner(
        sim,
        driver,
        perception,
        options,
        watcher,
        episode,
        &mut |r, _| sink(r),
    )
}

/// [`run`], the sink also receiving each tick's decision (the rule chain that chose the
/// action), for outputs that record why (MCAP).
pub fn run_decided(
    sim: &mut Sim,
    driver: &mut Driver<'_>,
    perception: &mut Perception,
    options: &RunOptions,
    episode: u64,
    mut sink: impl FnMut(&RawRecord, &Decision) -> std::io::Result<()>,
) -> std::io::Result<Summary> {
    run_inner(sim, driver, perception, options, None, episode, &mut sink)
}

fn run_inner(
    sim: &mut Sim,
    driver: &mut Driver<'_>,
    perception: &mut Perception,
    options: &RunOptions,
    mut watcher: Option<&mut dyn Watcher>,
    episode: u64,
    sink: &mut dyn FnMut(&RawRecord, &Decision) -> std::io::Result<()>,
) -> std::io::Result<Summary> {
    let start = sim.pose();
    let trap = trap_of(sim.world(), start);
    let mut interventions = 0u32;
    let mut d = driver.new_decision();
    let outcome = loop {
        let state = perception.state(sim);
        driver.decide(sim, &state, &mut d);
        sink(&sim.record(Some(d.action)), &d)?;
        if d.no_rule {
            break Outcome::NoRule;
        }
        if achieved(options.skill, sim, d.action, trap) {
            break Outcome::Goal;
        }
        if d.action == Action::Nil {
            break Outcome::Nil;
        }
        if options.skill == Skill::Follow {
            if let Some(l) = sim.leader() {
                let gap = dist(l.pos, pt(sim.pose().x, sim.pose().y));
                if gap > LOST_AT {
                    break Outcome::Lost;
                }
                if gap < FOLLOW_NEAR {
                    break Outcome::TooClose;
                }
            }
        }
        if sim.tick() >= options.max_ticks {
            break match options.skill {
                Skill::Wander if sim.distance() >= WANDER_SPEED * sim.time() => Outcome::Completed,
                Skill::Wander => Outcome::Idle,
                _ => Outcome::Timeout,
            };
        }
        if sim.step(d.action) && options.stop_on_collision {
            break Outcome::Collision;
        }
        if let Some(w) = watcher.as_deref_mut() {
            if w.watch(sim) {
                interventions += 1;
                if interventions > MAX_INTERVENTIONS {
                    break Outcome::Stuck;
                }
            }
        }
    };
    // Any collision fails any task, whatever happened after it.
    let outcome = if sim.collisions().is_empty() {
        outcome
    } else {
        Outcome::Collision
    };
    let success = matches!(outcome, Outcome::Goal | Outcome::Completed);
    Ok(Summary {
        episode,
        world: sim.world().name.clone(),
        skill: options.skill.name(),
        outcome,
        success,
        ticks: sim.tick(),
        collisions: sim.collisions().len(),
        interventions,
        distance: mm(sim.distance()),
        start: rounded(start),
        goal: sim.goal().map(|g| pt(mm(g.x), mm(g.y))),
        end: rounded(sim.pose()),
    })
}

/// Rounded to the millimetre, for summaries.
pub(crate) fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// A pose for the summary: millimetres and tenths of a milliradian.
pub(crate) fn rounded(p: Pose) -> Pose {
    Pose {
        x: mm(p.x),
        y: mm(p.y),
        theta: (p.theta * 10_000.0).round() / 10_000.0,
    }
}

fn trap_of(world: &World, p: Pose) -> Option<(crate::geometry::Aabb, f64)> {
    world
        .regions_of(RegionKind::Trap)
        .find(|r| r.area.contains(pt(p.x, p.y)))
        .map(|r| (r.area, r.heading.unwrap_or(0.0)))
}

fn achieved(
    skill: Skill,
    sim: &Sim,
    action: Action,
    trap: Option<(crate::geometry::Aabb, f64)>,
) -> bool {
    let p = sim.pose();
    let here = pt(p.x, p.y);
    match skill {
        Skill::Wander => false,
        // Reached and stopped there (a robot that drives past the goal has not reached it).
        Skill::Goto => {
            sim.goal().is_some_and(|g| dist(g, here) <= GOAL_TOLERANCE)
                && matches!(action, Action::Stop | Action::Nil)
        }
        Skill::Orient => sim.goal().is_some_and(|g| {
            let err = normalize_angle((g.y - p.y).atan2(g.x - p.x) - p.theta);
            err.abs() <= FACING_TOLERANCE && matches!(action, Action::Stop | Action::Nil)
        }),
        // Wholly out: no part of the robot's disc over the trap region.
        Skill::LeaveTrap => trap.is_some_and(|(area, _)| area.distance_to(here) > RADIUS),
        Skill::Follow => sim.leader().is_some_and(|l| l.travelled >= FOLLOW_DISTANCE),
    }
}

/// Where an episode of `skill` starts and what its goal is: the given ones, or drawn at random
/// from the world's start, goal and trap regions (or all free space), with goals reachable.
pub fn setup(
    world: &World,
    skill: Skill,
    start: Option<Pose>,
    goal: Option<Point>,
    rng: &mut ChaCha8Rng,
) -> Result<(Pose, Option<Point>)> {
    let needs_goal = matches!(skill, Skill::Goto | Skill::Orient);
    let goal = goal.or(if needs_goal { world.goal } else { None });
    let given = start.or(world.robot_start);
    let mut start = match given {
        Some(s) => s,
        None => match skill {
            Skill::LeaveTrap => trap_start(world, rng)?,
            Skill::Follow => follow_start(world)?,
            _ => random_start(world, rng)?,
        },
    };
    check_start(world, start)?;
    if !needs_goal {
        return Ok((start, goal));
    }
    if let Some(g) = goal {
        if !(crate::world::sane(g.x) && crate::world::sane(g.y)) {
            return Err(SimError::NoRoom(format!(
                "{}: the goal ({:e}, {:e}) is not a finite point within ±1e6 m",
                world.source.display(),
                g.x,
                g.y
            )));
        }
        if skill != Skill::Goto {
            // orient only faces the goal: it need not be reachable.
            return Ok((start, goal));
        }
    }
    // Goals are drawn among the places reachable from the start (a map may have islands of
    // free space); a random start with none far enough away is drawn again.
    let planner = Planner::new(world, PLANNER_CELL);
    if let Some(why) = planner.too_coarse(PLANNER_CELL) {
        return Err(SimError::NoRoom(format!(
            "{}: {why}; {} needs a smaller world",
            world.source.display(),
            skill.name()
        )));
    }
    if let Some(g) = goal {
        // A given goal must be reachable, or the episode would idle for all its ticks.
        for _ in 0..20 {
            match check_goal(world, &planner, start, g) {
                Ok(()) => return Ok((start, goal)),
                Err((_, true)) if given.is_none() => start = random_start(world, rng)?,
                Err((e, _)) => return Err(e),
            }
        }
        return Err(SimError::NoRoom(format!(
            "{}: the goal {} is not reachable from any random start tried",
            world.source.display(),
            show(g)
        )));
    }
    let goals: Vec<_> = world.regions_of(RegionKind::Goal).map(|r| r.area).collect();
    let min_dist = if skill == Skill::Goto { 3.0 } else { 2.0 };
    for _ in 0..20 {
        let from = pt(start.x, start.y);
        let candidates: Vec<Point> = planner
            .reachable(from, RADIUS + 0.1, RADIUS + 0.01)
            .into_iter()
            .filter(|&p| {
                dist(p, from) >= min_dist
                    && (goals.is_empty() || goals.iter().any(|g| g.contains(p)))
                    && world.place_is_free(p, RADIUS + 0.15)
            })
            .collect();
        if !candidates.is_empty() {
            let g = candidates[rng.gen_range(0..candidates.len())];
            return Ok((start, Some(g)));
        }
        if given.is_some() {
            break;
        }
        start = random_start(world, rng)?;
    }
    Err(SimError::NoRoom(format!(
        "{}: no reachable goal at least {min_dist} m from the start",
        world.source.display()
    )))
}

/// The cell size the goal checks and the goto teacher plan with, metres.
const PLANNER_CELL: f64 = 0.1;

/// Whether the goto teacher can plan from `start` to the given goal `g` (with its most
/// lenient clearance); the error says why not, and whether another start might do (`true`:
/// the goal is fine, only unreachable from this start).
fn check_goal(
    world: &World,
    planner: &Planner,
    start: Pose,
    g: Point,
) -> std::result::Result<(), (SimError, bool)> {
    let from = pt(start.x, start.y);
    let fail = |why: String, other_start: bool| {
        Err((
            SimError::NoRoom(format!(
                "{}: the goal {} {why}",
                world.source.display(),
                show(g)
            )),
            other_start,
        ))
    };
    if !world.bounds.contains(g) {
        return fail(
            format!(
                "is outside the world (bounds {} to {})",
                show(world.bounds.min),
                show(world.bounds.max)
            ),
            false,
        );
    }
    if let Some(what) = world.obstacle_at(g) {
        return fail(format!("is inside an obstacle ({what})"), false);
    }
    let inflate = crate::route::LENIENT_INFLATE;
    let clearance = planner.clearance_at(g);
    if clearance < inflate {
        return fail(
            format!(
                "is too close to an obstacle: routes keep {} m from walls, the goal has only {} m",
                crate::geometry::metres(inflate),
                crate::geometry::metres(clearance)
            ),
            false,
        );
    }
    if planner.plan(from, g, inflate, RADIUS + 0.01, &[]).is_none() {
        return fail(
            format!("is not reachable from the start {}", show(from)),
            true,
        );
    }
    Ok(())
}

/// A start is a finite pose with room for the robot, outside every obstacle (a box's inside
/// is not free space even though its walls are far).
fn check_start(world: &World, start: Pose) -> Result<()> {
    let here = pt(start.x, start.y);
    let fail = |why: String| {
        Err(SimError::NoRoom(format!(
            "{}: the start {} {why}",
            world.source.display(),
            show(here)
        )))
    };
    if ![start.x, start.y, start.theta]
        .iter()
        .all(|v| v.is_finite())
    {
        return fail("is not a finite pose".into());
    }
    if let Some(what) = world.obstacle_at(here) {
        return match what.strip_prefix("outside") {
            Some(_) => fail(format!(
                "is outside the world (bounds {} to {})",
                show(world.bounds.min),
                show(world.bounds.max)
            )),
            None => fail(format!("is inside an obstacle ({what})")),
        };
    }
    if !world.disc_is_free(here, RADIUS) {
        return fail(format!(
            "is touching an obstacle (the robot needs {RADIUS} m all round)"
        ));
    }
    Ok(())
}

fn random_start(world: &World, rng: &mut ChaCha8Rng) -> Result<Pose> {
    let starts: Vec<_> = world
        .regions_of(RegionKind::Start)
        .map(|r| r.area)
        .collect();
    let p = free_point(world, &starts, rng).ok_or_else(|| {
        SimError::NoRoom(format!(
            "{}: no free place for the robot (it needs {RADIUS} m all round)",
            world.source.display()
        ))
    })?;
    Ok(Pose {
        x: p.x,
        y: p.y,
        theta: rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
    })
}

/// A random point with room for the robot (and a margin), inside one of `areas` or, without
/// areas, anywhere in the bounds.
pub fn free_point(
    world: &World,
    areas: &[crate::geometry::Aabb],
    rng: &mut ChaCha8Rng,
) -> Option<Point> {
    let b = world.bounds;
    for _ in 0..5000 {
        let area = if areas.is_empty() {
            b
        } else {
            areas[rng.gen_range(0..areas.len())]
        };
        let p = pt(
            rng.gen_range(area.min.x..=area.max.x),
            rng.gen_range(area.min.y..=area.max.y),
        );
        let clear_of_movers = world
            .movers
            .iter()
            .all(|m| dist(m.start, p) > m.radius + RADIUS + 0.5);
        if clear_of_movers && world.place_is_free(p, RADIUS + 0.15) {
            return Some(p);
        }
    }
    None
}

fn trap_start(world: &World, rng: &mut ChaCha8Rng) -> Result<Pose> {
    let traps: Vec<_> = world.regions_of(RegionKind::Trap).collect();
    if traps.is_empty() {
        return Err(SimError::NoRoom(format!(
            "{}: leave_trap needs a region of kind `trap`",
            world.source.display()
        )));
    }
    let trap = traps[rng.gen_range(0..traps.len())];
    for _ in 0..2000 {
        let a = trap.area;
        let p = pt(
            rng.gen_range(a.min.x..=a.max.x),
            rng.gen_range(a.min.y..=a.max.y),
        );
        if world.place_is_free(p, RADIUS + 0.08) {
            let theta = trap.heading.unwrap_or(0.0) + rng.gen_range(-0.2..0.2);
            return Ok(Pose {
                x: p.x,
                y: p.y,
                theta,
            });
        }
    }
    Err(SimError::NoRoom(format!(
        "{}: trap `{}` has no room for the robot",
        world.source.display(),
        trap.name
    )))
}

fn follow_start(world: &World) -> Result<Pose> {
    let leader = world.leader.as_ref().ok_or_else(|| {
        SimError::NoRoom(format!(
            "{}: follow needs a `leader`",
            world.source.display()
        ))
    })?;
    let (a, b) = match &leader.motion {
        crate::world::Motion::Path { points, .. } if points.len() >= 2 => (points[0], points[1]),
        _ => {
            return Err(SimError::NoRoom(format!(
                "{}: the leader's path needs two points",
                world.source.display()
            )))
        }
    };
    // 1.2 m behind the leader's first point, facing along its first leg.
    let heading = (b.y - a.y).atan2(b.x - a.x);
    let back = 1.2;
    Ok(Pose {
        x: a.x - back * heading.cos(),
        y: a.y - back * heading.sin(),
        theta: heading,
    })
}
