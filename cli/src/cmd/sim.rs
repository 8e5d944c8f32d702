//! `trp sim`: run a TRP (through the interpreter) or a demonstrator in the simulator, from a
//! given or random start to a given or random reachable goal; optionally draw the episode as
//! SVG (map, path, collisions, goal) and write its raw trace. Ends with a one-line JSON
//! summary on stdout.
//!
//! The trace and the SVG are written to temporary files next to them and put in place when the
//! episode is over (a crash leaves the records so far in `.NAME.XXXXXX.tmp`), and only once the
//! program has compiled and its TRP is found; neither may be the world, the program or the
//! other output. Either may be `-` (standard output; the summary then goes to stderr).
//! A trace named `*.mcap` is written as MCAP (see [`trp_learn::rosbag::write`]): the ROS
//! messages of every tick, the decisions with their rule chains, and the world as a map.
//!
//! Exit codes: 0 the episode succeeded, 3 it ran and failed its task (a scripted caller can
//! tell the two apart), 1 an error (a bad world or program, a faulted tick), 2 usage.

use super::simargs::{
    parse_goal, parse_guidance, parse_pose, parse_skill, parse_style, parse_ticks,
};
use crate::output::{self, Output};
use anyhow::bail;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_learn::rosbag::write::{is_mcap_name, FiredRule, OccupancyMap, RawOutput, Tick};
use trp_runtime::{Decision, Point, Pose};
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::episode::{self, Driver, RunOptions, Summary};
use trp_sim::eval::EpisodeRequest;
use trp_sim::guide::Guidance;
use trp_sim::{rng, Perception, World};

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("driver").required(true).args(["program", "demo"])))]
pub struct Args {
    /// A world file (YAML) or a ROS map_server YAML.
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// The .trp program to run.
    #[arg(long, value_name = "FILE.trp", requires = "trp")]
    pub program: Option<PathBuf>,
    /// The TRP of the program to run.
    #[arg(long, value_name = "NAME")]
    pub trp: Option<String>,
    /// Run a demonstrator instead of a program.
    #[arg(long, value_name = "SKILL", value_parser = parse_skill)]
    pub demo: Option<Skill>,
    /// wander's style for --demo wander: cautious (the default) or daring.
    #[arg(long, value_parser = parse_style)]
    pub style: Option<WanderStyle>,
    /// The task that decides success and how the episode starts: wander, orient, leave_trap,
    /// follow or goto. Defaults to the demonstrated skill, or the TRP's name when it is a
    /// skill, else goto.
    #[arg(long, value_parser = parse_skill)]
    pub task: Option<Skill>,
    /// Start pose `X,Y,THETA` (metres, metres, degrees) instead of a random free one.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub start: Option<Pose>,
    /// Goal `X,Y` (metres) instead of a random reachable one.
    #[arg(long, value_parser = parse_goal, allow_hyphen_values = true)]
    pub goal: Option<Point>,
    /// goto: `route` tells the robot a waypoint along the map's route to the goal instead of
    /// the goal itself, as a robot's navigation layer would (`trp eval --guide`).
    #[arg(long, default_value = "none", value_name = "none|route", value_parser = parse_guidance)]
    pub guide: Guidance,
    /// Seed of the episode's random numbers (start, goal, sensor noise, movers).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Maximum ticks (10 per second, 1 to 1000000); the task's default when not given.
    #[arg(long, value_parser = parse_ticks)]
    pub ticks: Option<u64>,
    /// Draw the episode as SVG (`-` for standard output).
    #[arg(long, value_name = "OUT.svg")]
    pub svg: Option<PathBuf>,
    /// Write the raw trace of the episode (`-` for standard output): JSON Lines, or MCAP when
    /// the name ends in `.mcap` (for Foxglove; `trp abstract` reads it back).
    #[arg(long, value_name = "OUT.jsonl|OUT.mcap")]
    pub trace: Option<PathBuf>,
    /// End the episode at the first collision.
    #[arg(long)]
    pub stop_on_collision: bool,
}

#[derive(Serialize)]
struct Line<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    driver: String,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut inputs = vec![("--world", args.world.as_path())];
    if let Some(program) = &args.program {
        inputs.push(("--program", program.as_path()));
    }
    for (flag, out) in [("--trace", &args.trace), ("--svg", &args.svg)] {
        if let Some(out) = out {
            output::refuse_same_file(out, flag, &inputs)?;
        }
    }
    if let (Some(trace), Some(svg)) = (&args.trace, &args.svg) {
        if trace.as_os_str() == "-" && svg.as_os_str() == "-" {
            bail!("--trace - and --svg - would both write standard output: give one a file");
        }
        output::refuse_same_output([("--svg", svg.as_path()), ("--trace", trace.as_path())])?;
    }
    let summary_to_stderr = [&args.trace, &args.svg]
        .into_iter()
        .flatten()
        .any(|p| p.as_os_str() == "-");
    let style = match (args.style, args.demo) {
        (Some(_), Some(skill)) if skill != Skill::Wander => bail!(
            "--style is wander's (cautious or daring); --demo {} has no style",
            skill.name()
        ),
        (Some(_), None) => bail!("--style is for --demo wander; a program has no style"),
        (style, _) => style.unwrap_or(WanderStyle::Cautious),
    };
    let world = Arc::new(World::load(&args.world)?);
    let task = args
        .task
        .or(args.demo)
        .or_else(|| args.trp.as_deref().and_then(Skill::from_name))
        .unwrap_or(Skill::Goto);
    // A random start is drawn as `trp eval`'s run 0 of the same seed draws it.
    let mut arena = None;
    let (mut sim, mut rng) = trp_sim::eval::start_episode(
        &world,
        &mut arena,
        EpisodeRequest {
            start: args.start,
            goal: args.goal,
            ..EpisodeRequest::drawn(task, args.seed, 0)
        },
    )?;
    trp_sim::eval::apply_guidance(&mut sim, &mut arena, args.guide);
    let options = RunOptions {
        skill: task,
        max_ticks: args.ticks.unwrap_or(task.default_ticks()),
        stop_on_collision: args.stop_on_collision,
    };
    let mut interp: Option<Interpreter> = None;
    let mut teacher;
    let mut names = RuleNames::Demo(args.demo.map_or("", Skill::name));
    let (mut driver, mut perception, driver_name) = match (&args.program, &args.demo) {
        (Some(program_path), _) => {
            let name = args.trp.clone().unwrap_or_default();
            let Some(program) = super::program::compile(program_path)? else {
                return Ok(ExitCode::from(1));
            };
            let top = super::program::find_trp(&program, program_path, &name)?;
            let program = Arc::new(program);
            names = RuleNames::Program(Arc::clone(&program));
            let interp = interp.insert(Interpreter::new(program, top)?);
            (
                Driver::Program(interp),
                Perception::with_landmarks(),
                format!("trp {name}"),
            )
        }
        (None, Some(skill)) => {
            teacher = demonstrator(*skill, style, rng::split(&mut rng));
            (
                Driver::Teacher(teacher.as_mut()),
                Perception::without_landmarks(),
                format!("demo {}", skill.name()),
            )
        }
        (None, None) => bail!("give --program and --trp, or --demo"),
    };
    // Only now that the program is known good is the trace started; its errors name it.
    let mut writer = match &args.trace {
        Some(p) => {
            let mcap = is_mcap_name(p);
            let map = mcap.then(|| occupancy_map(&world));
            Some(RawOutput::new(Output::create(p)?, mcap, map.as_ref())?)
        }
        None => None,
    };
    let mut chain = Vec::new();
    let sink = |r: &trp_runtime::trace::RawRecord, d: &Decision| match writer.as_mut() {
        Some(w) => w.write(r, names.tick(d, &mut chain)),
        None => Ok(()),
    };
    let summary = episode::run_decided(&mut sim, &mut driver, &mut perception, &options, 0, sink)?;
    if let Some(w) = writer {
        w.finish()?.commit()?;
    }
    if let Some(svg) = &args.svg {
        let mut out = Output::create(svg)?;
        std::io::Write::write_all(
            &mut out,
            trp_sim::draw::draw_episode(&world, &sim).as_bytes(),
        )?;
        out.commit()?;
    }
    let line = serde_json::to_string(&Line {
        summary: &summary,
        driver: driver_name,
    })?;
    if summary_to_stderr {
        eprintln!("{line}");
    } else {
        output::print(format_args!("{line}\n"))?;
    }
    // A tick the interpreter abandoned answered `stop`: the run did not test the program.
    if let Some((n, Some(fault))) = interp.as_ref().map(Interpreter::faults) {
        eprintln!(
            "error: {n} tick{} faulted and answered `stop` (first: {fault})",
            if n == 1 { "" } else { "s" }
        );
        return Ok(ExitCode::from(1));
    }
    Ok(if summary.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EPISODE_FAILED)
    })
}

/// The exit code of an episode that ran to its end and failed its task.
pub const EPISODE_FAILED: u8 = 3;

/// How the rules of a decision are named in an MCAP trace: by the program's TRPs, or by the
/// demonstrated skill (a demonstrator is one TRP of that name).
pub(crate) enum RuleNames<'a> {
    Program(Arc<trp_compiler::ir::Program>),
    Demo(&'a str),
}

impl RuleNames<'_> {
    /// The tick of decision `d`: its commanded velocity and its named chain (in `chain`).
    pub(crate) fn tick<'c>(&self, d: &Decision, chain: &'c mut Vec<FiredRule>) -> Tick<'c> {
        chain.clear();
        for f in &d.chain {
            let trp = match self {
                RuleNames::Program(p) => match p.fired(*f) {
                    Some((trp, _)) => trp.name.clone(),
                    None => continue,
                },
                RuleNames::Demo(name) => (*name).to_string(),
            };
            chain.push(FiredRule { trp, rule: f.rule });
        }
        Tick {
            command: trp_sim::robot::velocity(d.action),
            chain,
        }
    }
}

/// Cells of the occupancy map at most (a finer grid is coarsened to stay under it).
const MAX_MAP_CELLS: f64 = 16e6;

/// The world as an occupancy grid for MCAP's `/map`: at the world's own map resolution, else
/// 5 cm; a cell is occupied when a disc of half its size at its centre is not free.
pub(crate) fn occupancy_map(world: &World) -> OccupancyMap {
    let b = &world.bounds;
    let (w, h) = ((b.max.x - b.min.x).max(0.0), (b.max.y - b.min.y).max(0.0));
    let mut res = world.grid.as_ref().map_or(0.05, |g| g.resolution);
    if !(res.is_finite() && res > 0.0) {
        res = 0.05;
    }
    while (w / res).ceil() * (h / res).ceil() > MAX_MAP_CELLS {
        res *= 2.0;
    }
    let (nx, ny) = ((w / res).ceil() as u32, (h / res).ceil() as u32);
    let mut cells = Vec::with_capacity(nx as usize * ny as usize);
    for j in 0..ny {
        for i in 0..nx {
            let c = Point {
                x: b.min.x + (f64::from(i) + 0.5) * res,
                y: b.min.y + (f64::from(j) + 0.5) * res,
            };
            cells.push(if world.place_is_free(c, res / 2.0) {
                0
            } else {
                100
            });
        }
    }
    OccupancyMap {
        resolution: res,
        origin: b.min,
        width: nx,
        height: ny,
        cells,
    }
}
