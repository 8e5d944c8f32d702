//! `trp record`: let a demonstrator drive the simulated robot for a number of episodes and
//! write one raw trace per episode (`DIR/episode-000.jsonl`, one record per tick, each line
//! flushed), with a one-line JSON summary per episode on stdout.
//!
//! Each trace is flushed record by record into a temporary file next to it
//! (`DIR/.episode-000.jsonl.XXXXXX.tmp`) and renamed into place when its episode ends: a
//! crash leaves the records so far in that file, and an existing trace is never cut short.
//! A folder that already holds episodes of an earlier run is refused unless `--force`, which
//! removes them first, so a folder never mixes two runs. `-o -` writes the episodes back to
//! back on standard output (each episode's `t` starts at 0) and the summaries on stderr.
//! `--format mcap` writes `DIR/episode-000.mcap`, ... instead (MCAP: the ROS messages of every
//! tick, the demonstrator's decisions and the world as a map, for Foxglove and `trp abstract`).

use super::simargs::{
    parse_episodes, parse_goal, parse_pose, parse_skill, parse_style, parse_ticks,
};
use crate::output::{self, Output};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use trp_learn::rosbag::write::RawOutput;
use trp_learn::trace::RawTraceWriter;
use trp_runtime::{Decision, Point, Pose};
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
    /// wander's style: cautious (turns 0.8 m before obstacles; the default) or daring (0.35 m).
    /// Only for --demo wander.
    #[arg(long, value_parser = parse_style)]
    pub style: Option<WanderStyle>,
    /// How many episodes to record, each from its own random start (1 to 100000).
    #[arg(long, default_value_t = 10, value_parser = parse_episodes)]
    pub episodes: u64,
    /// Seed of the run; episode k uses stream k of it, so any episode replays alone.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder (created if missing), or `-` for all episodes on standard output.
    #[arg(short = 'o', long = "output", alias = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// The traces' format: jsonl (JSON Lines, the default) or mcap (one MCAP file per
    /// episode; not with `-o -`).
    #[arg(long, value_enum, default_value = "jsonl")]
    pub format: TraceFormat,
    /// Replace the episodes of an earlier run in the output folder.
    #[arg(long)]
    pub force: bool,
    /// Ticks per episode (10 per second, 1 to 1000000); the skill's default when not given.
    #[arg(long, value_parser = parse_ticks)]
    pub ticks: Option<u64>,
    /// Start pose `X,Y,THETA` (metres, metres, degrees) instead of a random one.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub start: Option<Pose>,
    /// Goal `X,Y` (metres) instead of a random reachable one.
    #[arg(long, value_parser = parse_goal, allow_hyphen_values = true)]
    pub goal: Option<Point>,
    /// Drive on after a collision instead of ending the demonstration there.
    #[arg(long)]
    pub keep_going: bool,
}

/// The format of the episodes' traces.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TraceFormat {
    /// JSON Lines raw traces (`episode-000.jsonl`).
    Jsonl,
    /// MCAP files (`episode-000.mcap`).
    Mcap,
}

impl TraceFormat {
    fn extension(self) -> &'static str {
        match self {
            Self::Jsonl => "jsonl",
            Self::Mcap => "mcap",
        }
    }
}

/// Whether `name` is a trace `trp record` writes: `episode-NNN.jsonl` or `episode-NNN.mcap`
/// (a folder never mixes two runs, whatever their formats).
fn is_episode_file(name: &str) -> bool {
    name.strip_prefix("episode-")
        .and_then(|n| n.strip_suffix(".jsonl").or_else(|| n.strip_suffix(".mcap")))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Make sure the output folder can take this run, before any episode is recorded: create it,
/// or find the episodes of an earlier run in it (refused, or removed with `--force`).
fn prepare_folder(dir: &std::path::Path, force: bool) -> anyhow::Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => anyhow::bail!(
            "-o {}: is a file; trp record writes a folder of traces (episode-000.jsonl, ...)",
            dir.display()
        ),
        Ok(_) => {}
        Err(_) => {
            return std::fs::create_dir_all(dir)
                .with_context(|| format!("-o {}: cannot create the folder", dir.display()));
        }
    }
    let listing = std::fs::read_dir(dir)
        .with_context(|| format!("-o {}: cannot read the folder", dir.display()))?;
    let mut earlier: Vec<PathBuf> = listing
        .flatten()
        .filter(|e| e.file_name().to_str().is_some_and(is_episode_file))
        .map(|e| e.path())
        .collect();
    earlier.sort();
    if earlier.is_empty() {
        return Ok(());
    }
    if !force {
        anyhow::bail!(
            "-o {}: holds {} episode{} of an earlier run ({}...); give --force to replace them, or another folder",
            dir.display(),
            earlier.len(),
            if earlier.len() == 1 { "" } else { "s" },
            earlier[0].display()
        );
    }
    for path in &earlier {
        std::fs::remove_file(path)
            .with_context(|| format!("{}: cannot remove the earlier episode", path.display()))?;
    }
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let style = match (args.style, args.demo) {
        (Some(_), skill) if skill != Skill::Wander => anyhow::bail!(
            "--style is wander's (cautious or daring); --demo {} has no style",
            skill.name()
        ),
        (style, _) => style.unwrap_or(WanderStyle::Cautious),
    };
    let to_stdout = args.out.as_os_str() == "-";
    if to_stdout && args.format == TraceFormat::Mcap {
        anyhow::bail!(
            "-o - --format mcap: MCAP episodes are files (episode-000.mcap, ...); give a folder"
        );
    }
    let world = Arc::new(World::load(&args.world)?);
    let map = (args.format == TraceFormat::Mcap).then(|| super::sim::occupancy_map(&world));
    let names = super::sim::RuleNames::Demo(args.demo.name());
    let mut chain = Vec::new();
    if !to_stdout {
        prepare_folder(&args.out, args.force)?;
    }
    let mut stream = to_stdout.then(|| RawTraceWriter::new(output::stdout()));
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
        let mut teacher = demonstrator(args.demo, style, rng::split(&mut rng));
        let mut file = match &stream {
            Some(_) => None,
            None => {
                let path = args
                    .out
                    .join(format!("episode-{e:03}.{}", args.format.extension()));
                output::refuse_same_file(&path, "-o", &[("--world", &args.world)])?;
                Some(RawOutput::new(
                    Output::file(&path)?,
                    args.format == TraceFormat::Mcap,
                    map.as_ref(),
                )?)
            }
        };
        let options = RunOptions {
            skill: args.demo,
            max_ticks,
            stop_on_collision: !args.keep_going,
        };
        let summary = episode::run_decided(
            &mut sim,
            &mut Driver::Teacher(teacher.as_mut()),
            &mut Perception::without_landmarks(),
            &options,
            e,
            |record, d: &Decision| match (&mut file, &mut stream) {
                (Some(w), _) => w.write(record, names.tick(d, &mut chain)),
                (None, Some(w)) => w.write(record),
                (None, None) => Ok(()),
            },
        )?;
        if let Some(w) = file {
            w.finish()?.commit()?;
        }
        successes += usize::from(summary.success);
        let line = serde_json::to_string(&summary)?;
        if stream.is_some() {
            bar.suspend(|| eprintln!("{line}"));
        } else {
            bar.suspend(|| output::print(format_args!("{line}\n")))?;
        }
        bar.set_message(format!("{successes} succeeded"));
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(w) = stream {
        w.into_inner().flush()?;
    }
    let place = if to_stdout {
        "standard output".to_string()
    } else {
        args.out.display().to_string()
    };
    eprintln!(
        "{successes}/{} episodes succeeded; traces in {place}",
        args.episodes
    );
    Ok(ExitCode::SUCCESS)
}
