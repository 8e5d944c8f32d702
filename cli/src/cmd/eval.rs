//! `trp eval`: the paper's protocol as an experiment. N runs of one task, dealt round-robin
//! over the worlds (files, or the manifest's `train`/`test`/`all` sets for the task), each
//! from a seed derived from `--seed` and its index, run in parallel (rayon) with a progress
//! bar on stderr; a Markdown table on stdout, the JSON report (`--json`), pictures of sample
//! runs (`--svg-dir`). `--shard K/N` runs one deterministic slice; `trp eval merge` joins the
//! shards' JSON into exactly the report of one whole run.
//!
//! Exit codes: 0 when the experiment ran (whatever its success rate), 1 on an error (a bad
//! world or program, a fault), 2 on a bad command line.

use super::simargs::{parse_guidance, parse_skill, parse_style};
use crate::output;
use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::eval::report::{parse_shard, shard_indices};
use trp_sim::eval::space::Arena;
use trp_sim::eval::{self, Agent, Experiment, Finished, Report};
use trp_sim::guide::Guidance;
use trp_sim::World;

#[derive(clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    group(clap::ArgGroup::new("driver").required(true).args(["program", "demo"]))
)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<Sub>,
    /// The task: wander, orient, leave_trap, follow or goto.
    #[arg(long, value_parser = parse_skill, required = true)]
    pub task: Option<Skill>,
    /// The .trp program to evaluate.
    #[arg(long, value_name = "FILE.trp", requires = "trp")]
    pub program: Option<PathBuf>,
    /// The TRP of the program to run.
    #[arg(long, value_name = "NAME")]
    pub trp: Option<String>,
    /// Evaluate a teacher (demonstrator) instead of a program.
    #[arg(long, value_name = "SKILL", value_parser = parse_skill)]
    pub demo: Option<Skill>,
    /// wander's style for --demo wander.
    #[arg(long, default_value = "cautious", value_parser = parse_style)]
    pub style: WanderStyle,
    /// World files, or `train`, `test` or `all`: the manifest's worlds of that split made for
    /// the task.
    #[arg(long, value_name = "W", num_args = 1.., required = true)]
    pub worlds: Vec<String>,
    /// The manifest the sets come from.
    #[arg(
        long,
        value_name = "FILE",
        default_value = "examples/worlds/manifest.json"
    )]
    pub manifest: PathBuf,
    /// Runs in all, dealt round-robin over the worlds.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000), required = true)]
    pub runs: Option<u64>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Episode length, ticks (10 per second); the task's default when not given.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub ticks: Option<u64>,
    /// goto and orient: `route` tells the program (or teacher) a waypoint along the map's
    /// route to the goal instead of the goal itself, as a robot's navigation layer would;
    /// success is still judged on the goal.
    #[arg(long, default_value = "none", value_name = "none|route", value_parser = parse_guidance)]
    pub guide: Guidance,
    /// Write the JSON report here.
    #[arg(long, value_name = "OUT.json")]
    pub json: Option<PathBuf>,
    /// Draw sample runs (the first successes and failures) as SVG into this folder.
    #[arg(long, value_name = "DIR")]
    pub svg_dir: Option<PathBuf>,
    /// How many successes and how many failures to draw.
    #[arg(long, default_value_t = 3, value_name = "N")]
    pub svg_samples: usize,
    /// Run only the K-th of N deterministic slices (runs K-1, K-1+N, ...).
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(u64, u64)>,
}

#[derive(clap::Subcommand)]
pub enum Sub {
    /// Merge the JSON reports of the shards of one experiment into the report of the whole.
    Merge(MergeArgs),
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shards' JSON reports.
    #[arg(required = true, value_name = "SHARD.json")]
    pub inputs: Vec<PathBuf>,
    /// Write the merged report here (else to standard output).
    #[arg(long, short = 'o', value_name = "OUT.json")]
    pub output: Option<PathBuf>,
}

/// The interpreter as an evaluated program: it reports the ticks it abandoned.
pub(crate) struct Interpreted(pub(crate) Interpreter);

impl trp_runtime::Controller for Interpreted {
    fn tick(&mut self, state: &trp_runtime::State) -> trp_runtime::Decision {
        self.0.tick(state)
    }
    fn tick_into(&mut self, state: &trp_runtime::State, out: &mut trp_runtime::Decision) {
        self.0.tick_into(state, out);
    }
    fn new_decision(&self) -> trp_runtime::Decision {
        self.0.new_decision()
    }
    fn trp_name(&self, trp: u32) -> &str {
        self.0.trp_name(trp)
    }
    fn reset(&mut self) {
        self.0.reset();
    }
}

impl eval::Program for Interpreted {
    fn faulted_ticks(&self) -> u64 {
        self.0.faults().0
    }
}

#[derive(serde::Deserialize)]
struct Manifest {
    worlds: Vec<ManifestWorld>,
}

#[derive(serde::Deserialize)]
struct ManifestWorld {
    file: String,
    split: String,
    skills: Vec<String>,
}

/// The world files `spec` names: a file, or a manifest set for `task`.
fn world_files(spec: &str, manifest: &Path, task: Skill) -> anyhow::Result<Vec<PathBuf>> {
    if !matches!(spec, "train" | "test" | "all") {
        return Ok(vec![PathBuf::from(spec)]);
    }
    let text = std::fs::read_to_string(manifest)
        .with_context(|| format!("cannot read the manifest {}", manifest.display()))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    let m: Manifest = serde_path_to_error::deserialize(de).map_err(|e| {
        anyhow::anyhow!(
            "{}: field `{}`: {}",
            manifest.display(),
            e.path(),
            e.inner()
        )
    })?;
    let dir = manifest.parent().unwrap_or(Path::new("."));
    let files: Vec<PathBuf> = m
        .worlds
        .iter()
        .filter(|w| (spec == "all" || w.split == spec) && w.skills.iter().any(|s| s == task.name()))
        .map(|w| dir.join(&w.file))
        .collect();
    if files.is_empty() {
        bail!(
            "{}: no `{spec}` world is made for {}",
            manifest.display(),
            task.name()
        );
    }
    Ok(files)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(Sub::Merge(m)) = args.command {
        return merge(m);
    }
    let (Some(task), Some(runs)) = (args.task, args.runs) else {
        bail!("give --task and --runs");
    };
    for (flag, out) in [("--json", &args.json)] {
        if let Some(out) = out {
            let mut inputs: Vec<(&str, &Path)> = Vec::new();
            if let Some(p) = &args.program {
                inputs.push(("--program", p.as_path()));
            }
            output::refuse_same_file(out, flag, &inputs)?;
        }
    }
    let mut files = Vec::new();
    for spec in &args.worlds {
        files.extend(world_files(spec, &args.manifest, task)?);
    }
    // Load the worlds and sample their free space once, in parallel.
    let loaded: Vec<anyhow::Result<(Arc<World>, Arena)>> = files
        .par_iter()
        .map(|f| {
            let w = World::load(f)?;
            let a = Arena::new(&w);
            Ok((Arc::new(w), a))
        })
        .collect();
    let mut worlds = Vec::new();
    for w in loaded {
        worlds.push(w?);
    }
    let names: Vec<String> = worlds.iter().map(|(w, _)| w.name.clone()).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            bail!("two worlds are named `{n}`: give each world once (runs are reported by world name)");
        }
    }
    for ((w, a), f) in worlds.iter().zip(&files) {
        if a.room_cells() == 0 {
            bail!(
                "{}: no free place for the robot (world `{}`)",
                f.display(),
                w.name
            );
        }
    }
    // The driver: a program compiled once and interpreted afresh in every run, or a teacher.
    let (agent, driver): (
        Box<dyn Fn(rand_chacha::ChaCha8Rng) -> trp_sim::error::Result<Agent> + Sync>,
        String,
    ) = match (&args.program, args.demo) {
        (Some(path), _) => {
            let name = args.trp.clone().unwrap_or_default();
            let Some(program) = super::program::compile(path)? else {
                return Ok(ExitCode::from(1));
            };
            let top = super::program::find_trp(&program, path, &name)?;
            // Fail now, not in every run, if the interpreter refuses it.
            let program = Arc::new(program);
            Interpreter::new(Arc::clone(&program), top)?;
            let file = path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            (
                Box::new(move |_rng| {
                    let i = Interpreter::new(Arc::clone(&program), top)
                        .map_err(|e| trp_sim::SimError::NoRoom(e.to_string()))?;
                    Ok(Agent::Program(Box::new(Interpreted(i))))
                }),
                format!("trp {name} ({file})"),
            )
        }
        (None, Some(skill)) => {
            let style = args.style;
            let label = if skill == Skill::Wander {
                format!("demo wander ({})", style.name())
            } else {
                format!("demo {}", skill.name())
            };
            (
                Box::new(move |rng| Ok(Agent::Teacher(demonstrator(skill, style, rng)))),
                label,
            )
        }
        (None, None) => bail!("give --program and --trp, or --demo"),
    };
    let experiment = Experiment {
        task: task.name().into(),
        driver,
        seed: args.seed,
        runs,
        worlds: names,
        ticks: args.ticks.unwrap_or(task.default_ticks()),
        guidance: args.guide,
        shard: args.shard.map(|(k, n)| format!("{k}/{n}")),
    };
    let indices: Vec<u64> = match args.shard {
        Some(s) => shard_indices(runs, s).collect(),
        None => (0..runs).collect(),
    };
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(indices.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("eval {}", task.name()));
    let protocol = eval::Protocol {
        ticks: Some(experiment.ticks),
        guidance: experiment.guidance,
    };
    let one = |i: u64| -> anyhow::Result<Finished> {
        let (world, arena) = &worlds[(i % worlds.len() as u64) as usize];
        Ok(eval::run_one(
            world,
            arena,
            task,
            args.seed,
            i,
            protocol,
            agent.as_ref(),
        )?)
    };
    let results: Vec<anyhow::Result<eval::RunRecord>> = indices
        .par_iter()
        .map(|&i| {
            let r = one(i).map(|f| f.record);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let mut records = Vec::with_capacity(results.len());
    for r in results {
        records.push(r?);
    }
    let faults = records
        .iter()
        .filter(|r| r.outcome == trp_sim::Outcome::Fault)
        .count();
    if faults > 0 {
        eprintln!(
            "warning: {faults} run{} faulted (the interpreter abandoned a tick) and count as failures",
            if faults == 1 { "" } else { "s" }
        );
    }
    let report = Report::new(experiment, records);
    if let Some(dir) = &args.svg_dir {
        draw_samples(dir, &report, &worlds, task, &args, agent.as_ref())?;
    }
    if let Some(path) = &args.json {
        output::write_file(path, report.to_json())?;
    }
    output::print(report.markdown())?;
    Ok(ExitCode::SUCCESS)
}

/// Replay the first successes and failures (by index) and draw them; the replay is the run
/// itself, from its seed.
fn draw_samples(
    dir: &Path,
    report: &Report,
    worlds: &[(Arc<World>, Arena)],
    task: Skill,
    args: &Args,
    agent: &(dyn Fn(rand_chacha::ChaCha8Rng) -> trp_sim::error::Result<Agent> + Sync),
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let pick = |ok: bool| {
        report
            .runs
            .iter()
            .filter(move |r| r.success == ok)
            .take(args.svg_samples)
    };
    let protocol = eval::Protocol {
        ticks: Some(report.experiment.ticks),
        guidance: report.experiment.guidance,
    };
    for r in pick(true).chain(pick(false)) {
        let (world, arena) = &worlds[(r.index % worlds.len() as u64) as usize];
        let f = eval::run_one(world, arena, task, args.seed, r.index, protocol, agent)?;
        let name = format!(
            "{}-{:05}-{}-{}.svg",
            task.name(),
            r.index,
            world.name,
            if r.success { "success" } else { "failure" }
        );
        output::write_file(&dir.join(name), eval::draw(world, &f))?;
    }
    Ok(())
}

fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let mut parts = Vec::new();
    for p in &args.inputs {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        let de = &mut serde_json::Deserializer::from_str(&text);
        let report: Report = serde_path_to_error::deserialize(de).map_err(|e| {
            anyhow::anyhow!(
                "{}: line {}, field `{}`: {}",
                p.display(),
                e.inner().line(),
                e.path(),
                e.inner()
            )
        })?;
        parts.push((p.display().to_string(), report));
    }
    let merged = Report::merge(&parts).map_err(|e| anyhow::anyhow!(e))?;
    match &args.output {
        Some(out) => {
            let inputs: Vec<(&str, &Path)> =
                args.inputs.iter().map(|p| ("input", p.as_path())).collect();
            output::refuse_same_file(out, "--output", &inputs)?;
            output::write_file(out, merged.to_json())?;
            output::print(merged.markdown())?;
        }
        None => output::print(merged.to_json())?,
    }
    Ok(ExitCode::SUCCESS)
}
