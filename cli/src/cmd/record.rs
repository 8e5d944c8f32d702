//! `trp record`: let a demonstrator drive the simulated robot for a number of episodes and
//! write one raw trace per episode (`DIR/episode-000.jsonl`, one record per tick, each line
//! flushed), with a one-line JSON summary per episode on stdout.
//!
//! Each trace is flushed record by record into a temporary file next to it
//! (`DIR/.episode-000.jsonl.XXXXXX.tmp`) and renamed into place when its episode ends: a
//! crash leaves the records so far in that file, and an existing trace is never cut short.

use super::simargs::{parse_goal, parse_pose, parse_skill, parse_style};
use crate::output::{self, Output};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use trp_learn::trace::RawTraceWriter;
use trp_runtime::{Point, Pose};
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::episode::{self, Driver, RunOptions};
use trp_sim::{rng, Perception, Sim, World};

#[derive(clap::Args)]
pub struct Args {
    /// A world file (YAML) or a ROS map_server YAML.
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// The skill to demonstrate: wander, orient, leave_trap, follow or goto.
    #[arg(long, value_name = "SKILL", value_parser = parse_skill)]
    pub demo: Skill,
    /// wander's style: cautious (turns 0.8 m before obstacles) or daring (0.35 m).
    #[arg(long, default_value = "cautious", value_parser = parse_style)]
    pub style: WanderStyle,
    #[arg(long, default_value_t = 10)]
    pub episodes: u64,
    /// Seed of the run; episode k uses stream k of it, so any episode replays alone.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder (created if missing).
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// Ticks per episode (10 per second); the skill's default when not given.
    #[arg(long)]
    pub ticks: Option<u64>,
    /// Start pose `X,Y,THETA` (metres, radians) instead of a random one.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub start: Option<Pose>,
    /// Goal `X,Y` (metres) instead of a random reachable one.
    #[arg(long, value_parser = parse_goal, allow_hyphen_values = true)]
    pub goal: Option<Point>,
    /// Drive on after a collision instead of ending the demonstration there.
    #[arg(long)]
    pub keep_going: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let world = Arc::new(World::load(&args.world)?);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    let max_ticks = args.ticks.unwrap_or(args.demo.default_ticks());
    let bar = ProgressBar::new(args.episodes);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} episodes {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("{} on {}", args.demo.name(), world.name));
    let mut successes = 0;
    for e in 0..args.episodes {
        let mut rng = rng::episode_rng(args.seed, e);
        let (start, goal) = episode::setup(&world, args.demo, args.start, args.goal, &mut rng)?;
        let mut sim = Sim::new(Arc::clone(&world), start, goal, &mut rng);
        let mut teacher = demonstrator(args.demo, args.style, rng::split(&mut rng));
        let path = args.out.join(format!("episode-{e:03}.jsonl"));
        output::refuse_same_file(&path, "-o", &[("--world", &args.world)])?;
        let mut writer = RawTraceWriter::new(Output::file(&path)?);
        let options = RunOptions {
            skill: args.demo,
            max_ticks,
            stop_on_collision: !args.keep_going,
        };
        let summary = episode::run(
            &mut sim,
            &mut Driver::Teacher(teacher.as_mut()),
            &mut Perception::without_landmarks(),
            &options,
            e,
            |record| writer.write(record),
        )?;
        writer.into_inner().commit()?;
        successes += usize::from(summary.success);
        let line = serde_json::to_string(&summary)?;
        bar.suspend(|| output::print(format_args!("{line}\n")))?;
        bar.set_message(format!("{successes} succeeded"));
        bar.inc(1);
    }
    bar.finish_and_clear();
    eprintln!(
        "{successes}/{} episodes succeeded; traces in {}",
        args.episodes,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
