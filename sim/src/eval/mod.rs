//! The evaluation protocol behind `trp eval`: how each run of an experiment starts (starts and
//! goals drawn from the run's seed where a robot can really be, see [`space`]), the operator
//! who steps in when the robot is stuck ([`Operator`]), and one run from seed to record
//! ([`run_one`]). The criteria themselves are the episode's ([`crate::episode`]), so `trp sim`
//! and `trp eval` judge alike; [`report`] turns records into the table, the JSON and merges.
//!
//! Each run's generator comes from the experiment's seed and the run's index alone
//! ([`run_seed`]), so a run replays byte for byte whichever thread runs it and whatever shard
//! it is in.

pub mod report;
pub mod space;

use crate::demo::{Demonstrator, Skill};
use crate::episode::{self, Driver, Outcome, RunOptions, Summary, Watcher};
use crate::error::{Result, SimError};
use crate::geometry::{dist, pt, Aabb};
use crate::guide::{Guidance, Guide};
use crate::observe::Perception;
use crate::robot::RADIUS;
use crate::sim::Sim;
use crate::world::{Motion, World};
use crate::world_file::RegionKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use space::{Arena, ROOM, TRAP_ROOM};
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::sync::Arc;
use trp_runtime::{Controller, Point, Pose};

pub use report::{wilson, Experiment, Report, RunRecord};

/// goto: the least straight-line distance between start and goal, metres.
pub const GOTO_MIN_DISTANCE: f64 = 3.0;
/// orient: the least distance to the goal, metres (nearer, the bearing swings too fast).
pub const ORIENT_MIN_DISTANCE: f64 = 2.0;
/// orient: the least heading error at the start, radians.
pub const ORIENT_MIN_ERROR: f64 = 0.5;
/// follow: how far behind the leader (along its route) the follower starts, metres.
pub const FOLLOW_BEHIND: (f64, f64) = (1.0, 1.6);
/// follow: the largest heading error towards the leader at the start, radians.
pub const FOLLOW_AIM: f64 = 0.3;
/// The operator steps in when the robot has stayed within [`STUCK_RADIUS`] of one place for
/// this many ticks (15 s): trapped, or looping on the spot.
pub const STUCK_TICKS: usize = 150;
/// See [`STUCK_TICKS`], metres.
pub const STUCK_RADIUS: f64 = 0.5;
/// The operator also steps in when the robot has stayed within [`LOOP_RADIUS`] of one place for
/// this many ticks (60 s): going round in a small circle, or to and fro in one spot.
pub const LOOP_TICKS: usize = 600;
/// See [`LOOP_TICKS`], metres.
pub const LOOP_RADIUS: f64 = 1.5;
/// How far the operator moves the robot, metres (first tried near, then farther).
pub const MOVE_RANGE: [(f64, f64); 2] = [(0.3, 1.0), (0.3, 2.0)];

/// The seed of run `index` of an experiment seeded `seed`.
pub fn run_seed(seed: u64, index: u64) -> u64 {
    crate::rng::episode_rng(seed, index).gen()
}

/// Where one run starts.
#[derive(Debug, Clone, Copy)]
pub struct Setup {
    pub start: Pose,
    pub goal: Option<Point>,
    /// follow: where the leader starts and the waypoint it walks to.
    pub leader: Option<(Point, usize)>,
}

fn no_room(world: &World, what: String) -> SimError {
    SimError::NoRoom(format!("{}: {what}", world.source.display()))
}

/// Whether `p` keeps clear of the movers' starting places (a person is not put down on the
/// robot, nor the robot on a person).
fn clear_of_movers(world: &World, p: Point) -> bool {
    world
        .movers
        .iter()
        .all(|m| dist(m.start, p) > m.radius + RADIUS + 0.5)
}

/// Draw the start (and goal, and leader) of a run of `skill`.
pub fn draw_setup(
    world: &World,
    arena: &Arena,
    skill: Skill,
    rng: &mut ChaCha8Rng,
) -> Result<Setup> {
    let heading = |rng: &mut ChaCha8Rng| rng.gen_range(-PI..PI);
    let anywhere = |rng: &mut ChaCha8Rng| {
        arena
            .draw(world, rng, |p| clear_of_movers(world, p))
            .ok_or_else(|| {
                no_room(
                    world,
                    format!(
                        "no free place for the robot in the main free space ({} cells with {} m of clearance)",
                        arena.room_cells(),
                        ROOM
                    ),
                )
            })
    };
    match skill {
        Skill::Wander => {
            let p = anywhere(rng)?;
            Ok(Setup {
                start: Pose {
                    x: p.x,
                    y: p.y,
                    theta: heading(rng),
                },
                goal: None,
                leader: None,
            })
        }
        Skill::Goto | Skill::Orient => {
            let min = if skill == Skill::Goto {
                GOTO_MIN_DISTANCE
            } else {
                ORIENT_MIN_DISTANCE
            };
            let goals: Vec<Aabb> = world.regions_of(RegionKind::Goal).map(|r| r.area).collect();
            for _ in 0..50 {
                let p = anywhere(rng)?;
                let goal = arena.draw(world, rng, |g| {
                    dist(g, p) >= min && (goals.is_empty() || goals.iter().any(|a| a.contains(g)))
                });
                let Some(g) = goal else { continue };
                let theta = if skill == Skill::Orient {
                    orient_heading(p, g, rng)
                } else {
                    heading(rng)
                };
                return Ok(Setup {
                    start: Pose {
                        x: p.x,
                        y: p.y,
                        theta,
                    },
                    goal: Some(g),
                    leader: None,
                });
            }
            Err(no_room(
                world,
                format!("no start with a goal at least {min} m away in the main free space"),
            ))
        }
        Skill::LeaveTrap => {
            let traps: Vec<_> = world.regions_of(RegionKind::Trap).collect();
            if traps.is_empty() {
                return Err(no_room(
                    world,
                    "leave_trap needs a region of kind `trap`".into(),
                ));
            }
            for _ in 0..20 {
                let trap = traps[rng.gen_range(0..traps.len())];
                if let Some(p) = arena.draw_in(world, trap.area, TRAP_ROOM, rng) {
                    // Facing into the dead end, as a robot that has just driven in.
                    let theta = trap.heading.unwrap_or(0.0) + rng.gen_range(-0.2..0.2);
                    return Ok(Setup {
                        start: Pose {
                            x: p.x,
                            y: p.y,
                            theta,
                        },
                        goal: None,
                        leader: None,
                    });
                }
            }
            Err(no_room(
                world,
                "no trap has room for the robot in the main free space".into(),
            ))
        }
        Skill::Follow => follow_setup(world, rng),
    }
}

/// follow: the leader joins its route at a random place from which it walks on at least
/// [`episode::FOLLOW_DISTANCE`] (and more) without turning back; the follower stands
/// [`FOLLOW_BEHIND`] behind it along the route (round a corner, if the route turns there),
/// facing it within [`FOLLOW_AIM`].
fn follow_setup(world: &World, rng: &mut ChaCha8Rng) -> Result<Setup> {
    let leader = world
        .leader
        .as_ref()
        .ok_or_else(|| no_room(world, "follow needs a `leader`".into()))?;
    let Motion::Path { points, looped } = &leader.motion else {
        return Err(no_room(
            world,
            "follow needs a leader walking a `path`".into(),
        ));
    };
    if points.len() < 2 {
        return Err(no_room(world, "the leader's path needs two points".into()));
    }
    // The route as legs; a looped path closes, and is walked twice round so that any start
    // has far enough to go.
    let mut route: Vec<Point> = points.clone();
    if *looped {
        route.extend(points.iter().copied());
        route.push(points[0]);
    }
    let lengths: Vec<f64> = route.windows(2).map(|w| dist(w[0], w[1])).collect();
    let total: f64 = lengths.iter().sum();
    let (back_min, back_max) = FOLLOW_BEHIND;
    let need = episode::FOLLOW_DISTANCE + 1.0;
    let latest = if *looped { total / 2.0 } else { total - need };
    if latest < back_max {
        return Err(no_room(
            world,
            format!(
                "the leader's path is {} m long: follow needs {} m ahead of a start {} m along it",
                crate::geometry::metres(total),
                need,
                back_max
            ),
        ));
    }
    let at = |s: f64| -> (Point, usize) {
        let mut s = s.max(0.0);
        for (i, &l) in lengths.iter().enumerate() {
            if s <= l || i + 1 == lengths.len() {
                let f = if l > 0.0 { (s / l).min(1.0) } else { 0.0 };
                let (a, b) = (route[i], route[i + 1]);
                return (pt(a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f), i + 1);
            }
            s -= l;
        }
        (route[0], 1)
    };
    for _ in 0..200 {
        let s = rng.gen_range(back_max..latest);
        let back = rng.gen_range(back_min..back_max);
        let (lp, next) = at(s);
        let (rp, _) = at(s - back);
        let aim = (lp.y - rp.y).atan2(lp.x - rp.x) + rng.gen_range(-FOLLOW_AIM..FOLLOW_AIM);
        let gap = dist(lp, rp);
        if gap < episode::FOLLOW_NEAR + 0.2
            || !world.place_is_free(rp, RADIUS + 0.1)
            || !clear_of_movers(world, rp)
        {
            continue;
        }
        return Ok(Setup {
            start: Pose {
                x: rp.x,
                y: rp.y,
                theta: aim,
            },
            goal: None,
            leader: Some((lp, next % points.len())),
        });
    }
    Err(no_room(
        world,
        "no free start behind the leader along its route".into(),
    ))
}

/// The simulator at the start of a run drawn as `setup` (the leader put on its route).
fn begin(world: &Arc<World>, setup: Setup, rng: &mut ChaCha8Rng) -> Sim {
    let mut sim = Sim::new(Arc::clone(world), setup.start, setup.goal, rng);
    if let Some((pos, next)) = setup.leader {
        sim.place_leader(pos, next);
    }
    sim
}

/// Which episode [`start_episode`] or [`record_start`] starts: episode `index` of a session
/// seeded `seed`, for `skill`, with the start and goal the user gave (`None`: drawn).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeRequest {
    pub skill: Skill,
    pub seed: u64,
    pub index: u64,
    pub start: Option<Pose>,
    pub goal: Option<Point>,
}

impl EpisodeRequest {
    /// Episode `index` of a session seeded `seed`, its start and goal drawn.
    pub fn drawn(skill: Skill, seed: u64, index: u64) -> Self {
        EpisodeRequest {
            skill,
            seed,
            index,
            start: None,
            goal: None,
        }
    }
}

/// How `trp sim` and `trp record` start episode `index` of a session seeded `seed`, and the
/// generator the episode goes on with (its teacher is split from it).
///
/// Without a start (neither `start` nor the world's own), the start is drawn exactly as
/// `trp eval`'s run `index` of an experiment seeded `seed` draws it ([`draw_setup`] on the
/// world's [`Arena`], seeded by [`run_seed`]): inside the building, in the main free
/// component, never in a laser-streak cone or a sealed closet. A given `goal` (or the
/// world's, for goto and orient) replaces the drawn one and must be reachable; an orient
/// start then faces at least [`ORIENT_MIN_ERROR`] off it. `arena` is built on first need and
/// kept for the next episode. With a start, the episode begins as it always has
/// ([`episode::setup`], seeded by [`crate::rng::episode_rng`]), so given starts replay as
/// before.
pub fn start_episode(
    world: &Arc<World>,
    arena: &mut Option<Arena>,
    request: EpisodeRequest,
) -> Result<(Sim, ChaCha8Rng)> {
    if request.start.or(world.robot_start).is_some() {
        let mut rng = crate::rng::episode_rng(request.seed, request.index);
        let (start, goal) =
            episode::setup(world, request.skill, request.start, request.goal, &mut rng)?;
        let sim = Sim::new(Arc::clone(world), start, goal, &mut rng);
        return Ok((sim, rng));
    }
    let arena = arena.get_or_insert_with(|| Arena::new(world));
    let mut rng = ChaCha8Rng::seed_from_u64(run_seed(request.seed, request.index));
    let mut setup = draw_setup(world, arena, request.skill, &mut rng)?;
    let wanted = request
        .goal
        .or(if matches!(request.skill, Skill::Goto | Skill::Orient) {
            world.goal
        } else {
            None
        });
    if let Some(g) = wanted {
        let p = pt(setup.start.x, setup.start.y);
        if request.skill == Skill::Orient {
            setup.start.theta = orient_heading(p, g, &mut rng);
        }
        // The given goal is checked (inside the world, free, reachable) as `trp sim` always has.
        let (_, goal) = episode::setup(world, request.skill, Some(setup.start), Some(g), &mut rng)?;
        setup.goal = goal;
    }
    let sim = begin(world, setup, &mut rng);
    Ok((sim, rng))
}

/// How `trp record` starts episode `index` of a session seeded `seed`: drawn as it always has
/// been ([`episode::setup`], seeded by [`crate::rng::episode_rng`]), but a random start (or
/// goal) that `trp eval` could not have drawn, outside the map's main free component
/// ([`Arena::in_main`]: outside a floor plan drawn as outlines, in a laser-streak cone, in a
/// sealed closet), is drawn again from the same generator. A demonstration whose start was
/// already a place a robot can be is byte for byte what it was, so the learned programs of
/// examples/learned/, recorded on the training worlds, replay unchanged. follow's start (behind
/// the leader's first point) and leave_trap's (in a `trap` region) are the world's and kept.
pub fn record_start(
    world: &Arc<World>,
    arena: &mut Option<Arena>,
    request: EpisodeRequest,
) -> Result<(Sim, ChaCha8Rng)> {
    let mut rng = crate::rng::episode_rng(request.seed, request.index);
    let random = request.start.or(world.robot_start).is_none()
        && !matches!(request.skill, Skill::Follow | Skill::LeaveTrap);
    if !random {
        let (start, goal) =
            episode::setup(world, request.skill, request.start, request.goal, &mut rng)?;
        return Ok((Sim::new(Arc::clone(world), start, goal, &mut rng), rng));
    }
    let arena = arena.get_or_insert_with(|| Arena::new(world));
    for _ in 0..RECORD_TRIES {
        let (s, g) = episode::setup(world, request.skill, None, request.goal, &mut rng)?;
        // A given goal is the user's; a drawn one is reachable from the start already.
        if arena.in_main(pt(s.x, s.y)) {
            return Ok((Sim::new(Arc::clone(world), s, g, &mut rng), rng));
        }
    }
    Err(no_room(
        world,
        format!(
            "no random start in the main free space in {RECORD_TRIES} tries ({} cells with {} m of clearance)",
            arena.room_cells(),
            ROOM
        ),
    ))
}

/// Guide `sim`'s robot along the route to its goal when `guidance` says so (and there is a
/// goal), over `arena`'s planner (built on first need and kept), as `trp eval` does.
pub fn apply_guidance(sim: &mut Sim, arena: &mut Option<Arena>, guidance: Guidance) {
    if guidance != Guidance::Route {
        return;
    }
    if sim.goal().is_some() {
        let arena = arena.get_or_insert_with(|| Arena::new(sim.world()));
        guide_on(sim, arena, guidance);
    }
}

/// [`apply_guidance`] over an arena already built.
fn guide_on(sim: &mut Sim, arena: &Arena, guidance: Guidance) {
    if let (Guidance::Route, Some(goal)) = (guidance, sim.goal()) {
        sim.set_guide(Some(Guide::new(Arc::clone(&arena.planner), goal)));
    }
}

/// How many random starts [`record_start`] draws before it gives up.
const RECORD_TRIES: usize = 200;

/// orient: a heading at least [`ORIENT_MIN_ERROR`] off the bearing from `p` to `g`, either side.
fn orient_heading(p: Point, g: Point, rng: &mut ChaCha8Rng) -> f64 {
    let bearing = (g.y - p.y).atan2(g.x - p.x);
    let off = rng.gen_range(ORIENT_MIN_ERROR..PI);
    let side = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
    trp_runtime::nav::normalize_angle(bearing + side * off)
}

/// The operator: watches a run and, when the robot is stuck (it has stayed within
/// [`STUCK_RADIUS`] for [`STUCK_TICKS`], or within [`LOOP_RADIUS`] for [`LOOP_TICKS`]), lifts it to a free pose nearby, as a person
/// minding a robot would. The operator never does the task for the robot: in leave_trap it
/// puts a robot that is in the trap down in the trap again, in goto never nearer the goal.
/// orient is not watched: it is a turn on the spot, and a robot that does not face the goal
/// times out.
pub struct Operator<'a> {
    world: &'a World,
    arena: &'a Arena,
    skill: Skill,
    rng: ChaCha8Rng,
    recent: VecDeque<Point>,
    trap: Option<Aabb>,
    /// goto: route distances to the goal (the operator never puts the robot down nearer).
    field: Option<Vec<f32>>,
    /// Where it stepped in (before, after), for pictures.
    pub moves: Vec<(Point, Point)>,
}

impl<'a> Operator<'a> {
    pub fn new(world: &'a World, arena: &'a Arena, sim: &Sim, rng: ChaCha8Rng) -> Operator<'a> {
        let p = sim.pose();
        let here = pt(p.x, p.y);
        let trap = world
            .regions_of(RegionKind::Trap)
            .find(|r| r.area.contains(here))
            .map(|r| r.area);
        let field = sim
            .goal()
            .map(|g| arena.planner.distance_field(g, space::PASS));
        Operator {
            world,
            arena,
            skill: Skill::Wander,
            rng,
            recent: VecDeque::with_capacity(STUCK_TICKS + 1),
            trap,
            field,
            moves: Vec::new(),
        }
    }

    /// Watch an episode of `skill`.
    pub fn for_skill(mut self, skill: Skill) -> Operator<'a> {
        self.skill = skill;
        if skill != Skill::Goto {
            self.field = None;
        }
        self
    }

    /// The route distance from `p` to the goal (goto), `INFINITY` when unknown.
    fn to_goal(&self, p: Point) -> f64 {
        match (&self.field, self.arena.planner.cell_at(p)) {
            (Some(f), Some(k)) => f64::from(f[k]),
            _ => f64::INFINITY,
        }
    }

    fn stuck(&mut self, sim: &Sim) -> bool {
        let p = sim.pose();
        self.recent.push_back(pt(p.x, p.y));
        if self.recent.len() > LOOP_TICKS + 1 {
            self.recent.pop_front();
        }
        let n = self.recent.len();
        let within = |ticks: usize, radius: f64| {
            n > ticks && {
                let first = self.recent[n - 1 - ticks];
                self.recent
                    .iter()
                    .skip(n - 1 - ticks)
                    .all(|&q| dist(q, first) <= radius)
            }
        };
        within(STUCK_TICKS, STUCK_RADIUS) || within(LOOP_TICKS, LOOP_RADIUS)
    }

    /// Lift the robot to a free pose nearby that does not do the task for it.
    fn intervene(&mut self, sim: &mut Sim) {
        let p = sim.pose();
        let here = pt(p.x, p.y);
        let now = self.to_goal(here);
        let in_trap = self
            .trap
            .filter(|a| a.distance_to(here) <= RADIUS)
            .is_some();
        let movers: Vec<_> = sim.discs().collect();
        let (trap, arena, world) = (self.trap, self.arena, self.world);
        let field = self.field.as_deref();
        let to_goal = |q: Point| match (field, arena.planner.cell_at(q)) {
            (Some(f), Some(k)) => f64::from(f[k]),
            _ => f64::INFINITY,
        };
        let clearance = if in_trap { TRAP_ROOM } else { ROOM };
        let place = MOVE_RANGE.into_iter().find_map(|range| {
            arena.draw_near(world, here, range, clearance, &mut self.rng, |q| {
                movers
                    .iter()
                    .all(|d| dist(d.center, q) > d.radius + RADIUS + 0.3)
                    && (!in_trap || trap.is_some_and(|a| a.distance_to(q) <= RADIUS))
                    && (field.is_none() || to_goal(q) >= now)
            })
        });
        let theta = self.rng.gen_range(-PI..PI);
        if let Some(q) = place {
            sim.place_robot(Pose {
                x: q.x,
                y: q.y,
                theta,
            });
            self.moves.push((here, q));
        } else {
            // Nowhere better nearby: turn it round where it stands.
            sim.place_robot(Pose { theta, ..p });
            self.moves.push((here, here));
        }
        self.recent.clear();
    }
}

impl Watcher for Operator<'_> {
    fn watch(&mut self, sim: &mut Sim) -> bool {
        if self.skill == Skill::Orient || !self.stuck(sim) {
            return false;
        }
        self.intervene(sim);
        true
    }
}

/// A program's controller, which may report ticks it had to abandon (the interpreter's
/// faults): a run with any is a failure, [`Outcome::Fault`].
pub trait Program: Controller {
    fn faulted_ticks(&self) -> u64 {
        0
    }
}

/// What drives the robot in one run: a program (sees only the State, landmarks and all) or a
/// teacher (also the ground truth).
pub enum Agent {
    Program(Box<dyn Program>),
    Teacher(Box<dyn Demonstrator>),
}

/// One finished run: its record, the simulator at the end (for pictures), the operator's moves.
pub struct Finished {
    pub record: RunRecord,
    pub summary: Summary,
    pub sim: Sim,
    pub moves: Vec<(Point, Point)>,
}

/// How the runs of an experiment go, beyond the task: the episode length and goto's route
/// guidance.
#[derive(Debug, Clone, Copy, Default)]
pub struct Protocol {
    /// Overrides the task's episode length, ticks.
    pub ticks: Option<u64>,
    /// Whether a program (or teacher) is told waypoints along the route instead of the goal.
    pub guidance: Guidance,
}

/// One run of an experiment: run `index` of `skill` in `world` (with its `arena`), seeded from
/// `seed`, driven by what `agent` builds from the run's generator, as `protocol` says. The
/// controller is built inside, so nothing is shared between runs.
pub fn run_one(
    world: &Arc<World>,
    arena: &Arena,
    skill: Skill,
    seed: u64,
    index: u64,
    protocol: Protocol,
    agent: &dyn Fn(ChaCha8Rng) -> Result<Agent>,
) -> Result<Finished> {
    let ticks = protocol.ticks;
    let own = run_seed(seed, index);
    let mut rng = ChaCha8Rng::seed_from_u64(own);
    let setup = draw_setup(world, arena, skill, &mut rng)?;
    let mut sim = begin(world, setup, &mut rng);
    guide_on(&mut sim, arena, protocol.guidance);
    let agent_rng = crate::rng::split(&mut rng);
    let operator_rng = crate::rng::split(&mut rng);
    let mut agent = agent(agent_rng)?;
    let (mut driver, mut perception) = match &mut agent {
        Agent::Program(c) => (
            Driver::Program(c.as_mut() as &mut dyn Controller),
            Perception::with_landmarks(),
        ),
        Agent::Teacher(t) => (Driver::Teacher(t.as_mut()), Perception::without_landmarks()),
    };
    let options = RunOptions {
        skill,
        max_ticks: ticks.unwrap_or(skill.default_ticks()),
        stop_on_collision: true,
    };
    let mut operator = Operator::new(world, arena, &sim, operator_rng).for_skill(skill);
    let summary = episode::run_watched(
        &mut sim,
        &mut driver,
        &mut perception,
        &options,
        Some(&mut operator),
        index,
        |_| Ok(()),
    )
    .map_err(|e| no_room(world, format!("run {index}: {e}")))?;
    let moves = std::mem::take(&mut operator.moves);
    let faulted = match &agent {
        Agent::Program(p) => p.faulted_ticks() > 0,
        Agent::Teacher(_) => false,
    };
    let mut record = RunRecord {
        index,
        seed: own,
        world: world.name.clone(),
        start: summary.start,
        goal: summary.goal,
        outcome: summary.outcome,
        success: summary.success,
        ticks: summary.ticks,
        interventions: summary.interventions,
        collisions: summary.collisions as u64,
        distance: summary.distance,
    };
    if faulted {
        record.outcome = Outcome::Fault;
        record.success = false;
    }
    Ok(Finished {
        record,
        summary,
        sim,
        moves,
    })
}

/// The picture of a finished run, as the paper's Fig. 4: the map, the path, collisions, the
/// goal ([`crate::draw::svg`]), and where the operator lifted the robot (orange: from a ring, to a
/// dot) with a caption naming the run.
pub fn draw(world: &World, f: &Finished) -> String {
    let svg = crate::draw::draw_episode(world, &f.sim);
    // The markers go inside the world's flipped group, before it closes.
    let at = svg.rfind("</g>").unwrap_or(svg.len());
    let (head, tail) = svg.split_at(at);
    let mut svg = head.to_owned();
    for (a, b) in &f.moves {
        svg.push_str(&format!(
            r##"<circle cx="{:.3}" cy="{:.3}" r="0.3" fill="none" stroke="#fb8c00" stroke-width="0.06"/><line x1="{:.3}" y1="{:.3}" x2="{:.3}" y2="{:.3}" stroke="#fb8c00" stroke-width="0.04" stroke-dasharray="0.1 0.08"/><circle cx="{:.3}" cy="{:.3}" r="0.1" fill="#fb8c00"/>"##,
            a.x, a.y, a.x, a.y, b.x, b.y, b.x, b.y
        ));
        svg.push('\n');
    }
    let r = &f.record;
    svg.push_str(&format!(
        "<title>run {} in {}: {} after {} ticks, {} intervention(s), {} m driven</title>\n",
        r.index,
        world.name.replace('&', "&amp;").replace('<', "&lt;"),
        serde_json::to_value(r.outcome)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default(),
        r.ticks,
        r.interventions,
        r.distance
    ));
    svg.push_str(tail);
    svg
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    fn example(name: &str) -> World {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../examples/worlds")
            .join(name);
        World::load(&p).unwrap()
    }

    #[test]
    fn orient_starts_are_off_the_goal_bearing_and_goto_goals_far_enough() {
        let w = example("office.yaml");
        let a = Arena::new(&w);
        for i in 0..200 {
            let mut rng = ChaCha8Rng::seed_from_u64(run_seed(4, i));
            let s = draw_setup(&w, &a, Skill::Orient, &mut rng).unwrap();
            let g = s.goal.unwrap();
            let err = trp_runtime::nav::normalize_angle(
                (g.y - s.start.y).atan2(g.x - s.start.x) - s.start.theta,
            );
            assert!(err.abs() >= ORIENT_MIN_ERROR - 1e-9, "run {i}: {err}");
            let s = draw_setup(&w, &a, Skill::Goto, &mut rng).unwrap();
            let (p, g) = (pt(s.start.x, s.start.y), s.goal.unwrap());
            assert!(dist(p, g) >= GOTO_MIN_DISTANCE && a.in_main(p) && a.in_main(g));
        }
    }

    #[test]
    fn follow_starts_vary_behind_the_leader_within_the_band() {
        let w = example("leader_corridor.yaml");
        let a = Arena::new(&w);
        let mut starts = Vec::new();
        for i in 0..50 {
            let mut rng = ChaCha8Rng::seed_from_u64(run_seed(9, i));
            let s = draw_setup(&w, &a, Skill::Follow, &mut rng).unwrap();
            let (lp, _) = s.leader.unwrap();
            let gap = dist(lp, pt(s.start.x, s.start.y));
            assert!(
                gap >= episode::FOLLOW_NEAR && gap <= FOLLOW_BEHIND.1 + 1e-9,
                "{gap}"
            );
            starts.push((s.start.x * 10.0).round() as i64);
        }
        starts.sort_unstable();
        starts.dedup();
        assert!(starts.len() > 30, "starts hardly vary: {starts:?}");
    }

    /// leave_trap's program goal (`nothing within 0.8 m`, examples/nav/leave_trap.trp) can
    /// hold only where the task's test (the robot wholly out of the trap) holds: anywhere the
    /// robot's disc overlaps a trap, an obstacle is within 0.8 m.
    #[test]
    fn leave_traps_program_goal_implies_the_robot_is_wholly_out() {
        for name in ["traps.yaml", "maze.yaml", "trap_alcoves.yaml"] {
            let w = example(name);
            for t in w.regions_of(RegionKind::Trap) {
                let a = t.area;
                let steps = 40;
                for i in 0..=steps {
                    for j in 0..=steps {
                        let p = pt(
                            a.min.x - RADIUS + (a.width() + 2.0 * RADIUS) * i as f64 / steps as f64,
                            a.min.y - RADIUS
                                + (a.height() + 2.0 * RADIUS) * j as f64 / steps as f64,
                        );
                        if a.distance_to(p) > RADIUS || !w.place_is_free(p, RADIUS) {
                            continue;
                        }
                        assert!(
                            w.clearance(p, 2.0) <= 0.8,
                            "{name} {}: {p:?} overlaps the trap with {} m clear",
                            t.name,
                            w.clearance(p, 2.0)
                        );
                    }
                }
            }
        }
        let _ = Path::new("");
    }

    /// The office case: a robot stuck beside the corridor's wall was put down 1 m away in an
    /// office on the other side of the (thin) wall. Wherever the robot stands beside a wall of
    /// the office, the operator's pose is one it could have driven to: a route of at most the
    /// operator's range (the planner's distance field, a route through cells the robot fits,
    /// measured independently of the operator's own search) leads there.
    #[test]
    fn the_operator_never_puts_the_robot_down_beyond_a_wall() {
        let w = Arc::new(example("office.yaml"));
        let a = Arena::new(&w);
        let doors = [2.5, 7.5, 12.5, 17.5];
        let far = MOVE_RANGE[MOVE_RANGE.len() - 1].1;
        let mut checked = 0;
        // Beside both corridor walls and along the offices' side walls, outside door openings.
        let mut poses = Vec::new();
        for i in 2..39 {
            let x = f64::from(i) * 0.5;
            if doors.iter().any(|d| (x - d).abs() < 0.8) {
                continue;
            }
            poses.extend([pt(x, 4.3), pt(x, 5.7), pt(x, 3.7), pt(x, 6.3)]);
        }
        for y in [1.0, 2.0, 3.0, 7.0, 8.0, 9.0] {
            for x in [5.0, 10.0, 15.0] {
                poses.extend([pt(x - 0.3, y), pt(x + 0.3, y)]);
            }
        }
        for (n, &here) in poses.iter().enumerate() {
            if !w.place_is_free(here, RADIUS + 0.02) || !clear_of_movers(&w, here) {
                continue;
            }
            for s in 0..4 {
                let mut rng = ChaCha8Rng::seed_from_u64(run_seed(8, (n * 4 + s) as u64));
                let start = Pose {
                    x: here.x,
                    y: here.y,
                    theta: 0.0,
                };
                let mut sim = Sim::new(Arc::clone(&w), start, None, &mut rng);
                let mut op = Operator::new(&w, &a, &sim, crate::rng::split(&mut rng));
                op.intervene(&mut sim);
                let p = sim.pose();
                let to = pt(p.x, p.y);
                let field = a.planner.distance_field(to, RADIUS + 0.01);
                // From the cells beside the robot's (it stands nearer a wall than a route
                // passes, so its own cell may be too tight for the field).
                let (gw, gh) = a.planner.dims();
                let route = (0..gw * gh)
                    .filter(|&k| dist(a.planner.cell_centre(k), here) <= 0.16)
                    .map(|k| f64::from(field[k]) + dist(a.planner.cell_centre(k), here))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    route <= far + 0.3,
                    "from {here:?} the operator put the robot down at {to:?}, {:.2} m away in \
                     a straight line but {route:.2} m to drive",
                    dist(here, to)
                );
                checked += 1;
            }
        }
        assert!(checked > 300, "{checked} interventions checked");
    }

    #[test]
    fn a_stuck_robot_is_lifted_but_never_out_of_a_trap() {
        let w = Arc::new(example("traps.yaml"));
        let a = Arena::new(&w);
        let mut rng = ChaCha8Rng::seed_from_u64(run_seed(1, 0));
        let s = draw_setup(&w, &a, Skill::LeaveTrap, &mut rng).unwrap();
        let mut sim = Sim::new(Arc::clone(&w), s.start, None, &mut rng);
        let mut op =
            Operator::new(&w, &a, &sim, crate::rng::split(&mut rng)).for_skill(Skill::LeaveTrap);
        let trap = op.trap.unwrap();
        let mut lifted = 0;
        for _ in 0..(3 * STUCK_TICKS + 3) {
            sim.step(trp_runtime::Action::Stop);
            if op.watch(&mut sim) {
                lifted += 1;
                let p = sim.pose();
                assert!(
                    trap.distance_to(pt(p.x, p.y)) <= RADIUS,
                    "lifted out: {p:?}"
                );
            }
        }
        assert_eq!(lifted, 3, "one intervention every {STUCK_TICKS} ticks");
    }
}
