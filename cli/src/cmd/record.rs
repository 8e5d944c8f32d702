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
//!
//! `--label front_zone` (wander) also writes labelled snapshots for concept learning,
//! `DIR/front_zone-000.jsonl`, ...: each tick's high-level record as `trp abstract` makes it
//! from the raw trace (state and action) with a `label`, `obstacle` or `obstacle_free`, taken
//! from ground truth: whether anything lies in the style's front zone by the simulator's exact
//! ranges (`trp_sim::demo::front_zone_truth`), as a user labelling the states would say.

use super::simargs::{
    parse_episodes, parse_goal, parse_guidance, parse_pose, parse_skill, parse_style, parse_ticks,
};
use crate::output::{self, Output};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::cell::Cell;
use std::collections::VecDeque;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::rc::Rc;
use std::sync::Arc;
use trp_learn::abstraction::{AbstractOptions, Abstractor};
use trp_learn::concept::LabelledRecord;
use trp_learn::rosbag::write::RawOutput;
use trp_learn::trace::{JsonlWriter, RawTraceWriter};
use trp_runtime::trace::{RawRecord, TraceRecord};
use trp_runtime::{Controller, Decision, Point, Pose, State};
use trp_sim::demo::{
    demonstrator, front_zone_truth, Demonstrator, FrontZone, Skill, Teacher, WanderStyle, OBSTACLE,
    OBSTACLE_FREE,
};
use trp_sim::episode::{self, Driver, RunOptions};
use trp_sim::eval::EpisodeRequest;
use trp_sim::guide::Guidance;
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
    /// goto: `route` tells the robot a waypoint along the map's route to the goal instead of
    /// the goal itself, as a robot's navigation layer would (`trp eval --guide`).
    #[arg(long, default_value = "none", value_name = "none|route", value_parser = parse_guidance)]
    pub guide: Guidance,
    /// Drive on after a collision instead of ending the demonstration there.
    #[arg(long)]
    pub keep_going: bool,
    /// Also write labelled snapshots of a concept from ground truth, one file per episode
    /// (`DIR/front_zone-000.jsonl`, ...): `front_zone`, whether anything lies in the wander
    /// style's front zone. Only for --demo wander, not with `-o -`.
    #[arg(long, value_name = "CONCEPT", value_parser = parse_label)]
    pub label: Option<Label>,
}

/// A concept the simulator can label from ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    /// wander's front zone: `obstacle` or `obstacle_free`.
    FrontZone,
}

impl Label {
    fn name(self) -> &'static str {
        match self {
            Label::FrontZone => "front_zone",
        }
    }
}

fn parse_label(s: &str) -> Result<Label, String> {
    match s {
        "front_zone" => Ok(Label::FrontZone),
        _ => Err(format!(
            "unknown concept `{s}` to label (the simulator labels `front_zone`, wander's front zone)"
        )),
    }
}

/// A teacher that also notes, before each tick, the ground-truth label of the state it sees
/// (shared with `trp demo`).
pub(crate) struct Labelling<'a> {
    pub(crate) teacher: &'a mut dyn Demonstrator,
    /// The zone to label, when labelling.
    pub(crate) zone: Option<FrontZone>,
    /// The label of the tick under way (whether the zone holds an obstacle), read by the
    /// record sink.
    pub(crate) label: Rc<Cell<bool>>,
}

impl Teacher for Labelling<'_> {
    fn observe(&mut self, sim: &Sim) {
        if let Some(zone) = self.zone {
            self.label.set(front_zone_truth(sim, zone));
        }
        self.teacher.observe(sim);
    }
}

impl Controller for Labelling<'_> {
    fn tick(&mut self, state: &State) -> Decision {
        self.teacher.tick(state)
    }
    fn tick_into(&mut self, state: &State, out: &mut Decision) {
        self.teacher.tick_into(state, out)
    }
    fn new_decision(&self) -> Decision {
        self.teacher.new_decision()
    }
    fn trp_name(&self, trp: u32) -> &str {
        self.teacher.trp_name(trp)
    }
    fn reset(&mut self) {
        self.teacher.reset()
    }
}

/// Labelled snapshots of one episode: raw records abstracted as `trp abstract` does by
/// default, each paired with the label of its tick (matched by time).
pub(crate) struct Snapshots {
    abstractor: Abstractor,
    /// Labels of the ticks not yet abstracted, oldest first: (time, obstacle).
    pending: VecDeque<(f64, bool)>,
    ready: Vec<TraceRecord>,
}

impl Snapshots {
    pub(crate) fn new() -> Snapshots {
        Snapshots {
            abstractor: Abstractor::new(AbstractOptions::default()),
            pending: VecDeque::new(),
            ready: Vec::new(),
        }
    }

    /// One tick's raw record and label; the snapshots ready go to `out`.
    pub(crate) fn push(&mut self, raw: &RawRecord, obstacle: bool, out: &mut Vec<LabelledRecord>) {
        self.pending.push_back((raw.t, obstacle));
        self.abstractor.push(raw, &mut self.ready);
        self.drain(out);
    }

    /// The episode ended: the last snapshots to `out`.
    pub(crate) fn finish(&mut self, out: &mut Vec<LabelledRecord>) {
        self.abstractor.finish(&mut self.ready);
        self.drain(out);
        self.pending.clear();
    }

    fn drain(&mut self, out: &mut Vec<LabelledRecord>) {
        for r in self.ready.drain(..) {
            // Each abstracted record comes from one raw record, in order, with its time.
            while self.pending.front().is_some_and(|&(t, _)| t < r.t) {
                self.pending.pop_front();
            }
            let Some(&(_, obstacle)) = self.pending.front().filter(|&&(t, _)| t == r.t) else {
                continue;
            };
            out.push(LabelledRecord {
                t: Some(r.t),
                state: r.state,
                action: Some(r.action),
                label: if obstacle { OBSTACLE } else { OBSTACLE_FREE }.to_string(),
            });
        }
    }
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

/// Whether `name` is a trace `trp record` writes: `episode-NNN.jsonl` or `episode-NNN.mcap`,
/// or labelled snapshots `front_zone-NNN.jsonl` (a folder never mixes two runs, whatever
/// their formats).
fn is_episode_file(name: &str) -> bool {
    let labels = name
        .strip_prefix("front_zone-")
        .and_then(|n| n.strip_suffix(".jsonl"));
    name.strip_prefix("episode-")
        .and_then(|n| n.strip_suffix(".jsonl").or_else(|| n.strip_suffix(".mcap")))
        .or(labels)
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
    if let Some(label) = args.label {
        if args.demo != Skill::Wander {
            anyhow::bail!(
                "--label {} labels wander's front zone; give --demo wander (not {})",
                label.name(),
                args.demo.name()
            );
        }
        if to_stdout {
            anyhow::bail!(
                "-o - --label {}: labelled snapshots are files (front_zone-000.jsonl, ...); give a folder",
                label.name()
            );
        }
    }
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
    let mut arena = None;
    for e in 0..args.episodes {
        // A random start is redrawn where `trp eval` could not have drawn it.
        let (mut sim, mut rng) = trp_sim::eval::record_start(
            &world,
            &mut arena,
            EpisodeRequest {
                start: args.start,
                goal: args.goal,
                ..EpisodeRequest::drawn(args.demo, args.seed, e)
            },
        )?;
        trp_sim::eval::apply_guidance(&mut sim, &mut arena, args.guide);
        let mut teacher = demonstrator(args.demo, style, rng::split(&mut rng));
        let label = Rc::new(Cell::new(false));
        let mut labelling = Labelling {
            teacher: teacher.as_mut(),
            zone: args.label.map(|_| style.zone()),
            label: Rc::clone(&label),
        };
        let mut snapshots = match args.label {
            Some(l) => {
                let path = args.out.join(format!("{}-{e:03}.jsonl", l.name()));
                output::refuse_same_file(&path, "-o", &[("--world", &args.world)])?;
                Some((Snapshots::new(), JsonlWriter::new(Output::file(&path)?)))
            }
            None => None,
        };
        let mut ready = Vec::new();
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
            &mut Driver::Teacher(&mut labelling),
            &mut Perception::without_landmarks(),
            &options,
            e,
            |record, d: &Decision| {
                if let Some((s, w)) = &mut snapshots {
                    s.push(record, label.get(), &mut ready);
                    ready.drain(..).try_for_each(|r| w.write(&r))?;
                }
                match (&mut file, &mut stream) {
                    (Some(w), _) => w.write(record, names.tick(d, &mut chain)),
                    (None, Some(w)) => w.write(record),
                    (None, None) => Ok(()),
                }
            },
        )?;
        if let Some(w) = file {
            w.finish()?.commit()?;
        }
        if let Some((mut s, mut w)) = snapshots {
            s.finish(&mut ready);
            ready.drain(..).try_for_each(|r| w.write(&r))?;
            w.into_inner().commit()?;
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
