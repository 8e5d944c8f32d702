//! `trp demo`: the main job on embedded defaults, so a newcomer sees the whole tool work with
//! one command and no files of their own.
//!
//! 1. Check the paper's hand-written programs (embedded copies of `examples/nav/*.trp`).
//! 2. Tick `wander` and `goto` over an embedded high-level trace, printing each decision and
//!    the chain of rules that fired, and how often they agree with the recorded actions.
//! 3. Record a goto demonstration in a training world (the scripted teacher drives), abstract
//!    its raw trace into high-level states (landmarks, action labels), and measure how often
//!    the hand-written `goto` would have done what the teacher did.
//! 4. Run the `wander` program closed-loop in a test world the teacher never saw.
//! 5. Learn `front_zone` and `wander` from labelled wander demonstrations, show them beside
//!    the hand-written ones and try both wanders in a test world ([`super::demo_learn`]).
//! 6. Learn the hierarchical `goto` (FOSeq and the ILP learner) from three goto
//!    demonstrations in the training world, delegating to the basic orient and wander
//!    (embedded copies of `examples/learned/`), and print the learned rules.
//! 7. Tick the goto hierarchy compiled to Rust (by this crate's build script, see
//!    [`compiled`]) beside the interpreter: the same decisions, and the time of a tick of each
//!    (on stderr, as it differs from run to run; stdout stays byte-identical).
//!
//! With `--out DIR` the demonstration's raw and high-level traces and SVG pictures of both
//! episodes are written there.

use anyhow::{bail, Context};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::Program;
use trp_compiler::{MemoryLoader, MessageFormat};
use trp_learn::abstraction::{self, AbstractOptions, Abstractor};
use trp_learn::trace::{JsonlRecord, RawTraceWriter, TraceWriter};
use trp_runtime::trace::TraceRecord;
use trp_runtime::Action;
use trp_runtime::Controller;
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::episode::{self, Driver, RunOptions};
use trp_sim::eval::{self, EpisodeRequest};
use trp_sim::{rng, Perception, Sim, World};

#[derive(clap::Args)]
pub struct Args {
    /// Write the traces and SVG pictures of the simulated episodes into this folder.
    #[arg(short = 'o', long = "output", alias = "out", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Seed of the simulated episodes.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
}

/// The example programs, embedded so the demo runs from any directory.
const EXAMPLES: &[(&str, &str)] = &[
    (
        "examples/nav/wander.trp",
        include_str!("../../../examples/nav/wander.trp"),
    ),
    (
        "examples/nav/orient.trp",
        include_str!("../../../examples/nav/orient.trp"),
    ),
    (
        "examples/nav/leave_trap.trp",
        include_str!("../../../examples/nav/leave_trap.trp"),
    ),
    (
        "examples/nav/follow.trp",
        include_str!("../../../examples/nav/follow.trp"),
    ),
    (
        "examples/nav/goto.trp",
        include_str!("../../../examples/nav/goto.trp"),
    ),
];

/// The demonstration world (training set) and the evaluation world (test set).
const TRAIN_WORLD: (&str, &str) = (
    "examples/worlds/rooms_doors.yaml",
    include_str!("../../../examples/worlds/rooms_doors.yaml"),
);
const TEST_WORLD: (&str, &str) = (
    "examples/worlds/office.yaml",
    include_str!("../../../examples/worlds/office.yaml"),
);

/// A short hand-made high-level trace: a corridor, a box ahead, turns, then on to the goal.
const TRACE: &str = include_str!("../demo/trace.jsonl");

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Locked and buffered; a failed write says `cannot write standard output` (see output.rs).
    let mut out = crate::output::stdout();
    let color = std::io::stderr().is_terminal();

    writeln!(out, "== 1. check the paper's programs")?;
    let loader = EXAMPLES
        .iter()
        .fold(MemoryLoader::new(), |l, (name, text)| l.with(*name, *text));
    let paths: Vec<PathBuf> = EXAMPLES.iter().map(|(n, _)| PathBuf::from(n)).collect();
    let compilation = trp_compiler::compile_paths_with(&paths, &loader);
    eprint!("{}", compilation.render(color, MessageFormat::Human));
    writeln!(
        out,
        "checked {} files: {} errors, {} warnings",
        compilation.checked_modules,
        compilation.error_count(),
        compilation.warning_count()
    )?;
    let Some(program) = compilation.program else {
        bail!("the embedded examples do not compile (see the diagnostics above)");
    };
    let program = Arc::new(program);

    writeln!(out, "\n== 2. tick wander and goto over an embedded trace")?;
    let records = TRACE
        .lines()
        .enumerate()
        .map(|(i, line)| {
            TraceRecord::parse_line(line)
                .map_err(|e| anyhow::anyhow!("embedded trace line {}: {e:?}", i + 1))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    for name in ["wander", "goto"] {
        tick_trace(&mut out, &program, name, &records)?;
    }

    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the directory", dir.display()))?;
    }
    writeln!(out, "\n== 3. record a goto demonstration and abstract it")?;
    demonstrate(&mut out, &program, &args)?;
    writeln!(out, "\n== 4. run wander in a world it has never seen")?;
    run_program(&mut out, &program, &args)?;
    // ---- learning (issue 9): front_zone and wander learned from demonstrations ----
    writeln!(
        out,
        "\n== 5. learn front_zone and wander from demonstrations, and try them"
    )?;
    super::demo_learn::run(&mut out, args.seed, args.out.as_deref())?;
    // ---- end of learning ----
    // ---- hierarchy learning (issue 10): goto learned with FOSeq ----
    writeln!(
        out,
        "\n== 6. learn goto from three demonstrations (FOSeq + ILP)"
    )?;
    learn_goto(&mut out, &args)?;
    // ---- end of hierarchy learning ----
    // ---- native controller (issue 11): the compiled goto beside the interpreter ----
    writeln!(out, "\n== 7. goto compiled to Rust, beside the interpreter")?;
    compiled::step(&mut out, &program, &records)?;
    // ---- end of native controller ----
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// Step 5 (issue 11): the goto hierarchy as native code. Compiling a crate inside the demo
/// would take a minute, so the code is generated when `trp` itself is built: `build.rs` runs
/// `trp_compiler::Build` on examples/nav/goto.trp, the file embedded above, and the module is
/// included here; what is timed is exactly what `trp build` and a build script produce.
mod compiled {
    use super::*;
    use std::time::{Duration, Instant};

    #[allow(dead_code)] // the generated module offers more than the demo uses
    mod goto {
        include!(concat!(env!("OUT_DIR"), "/goto.rs"));
    }

    /// Mean time of one tick over `states`, the median of five runs of about 40 ms each.
    fn time_tick(controller: &mut dyn Controller, states: &[&trp_runtime::State]) -> f64 {
        let mut decision = controller.new_decision();
        let mut runs = Vec::new();
        for _ in 0..5 {
            let (start, mut ticks) = (Instant::now(), 0u64);
            while start.elapsed() < Duration::from_millis(40) {
                for s in states {
                    controller.tick_into(std::hint::black_box(s), &mut decision);
                    std::hint::black_box(decision.action);
                }
                ticks += states.len() as u64;
            }
            runs.push(start.elapsed().as_nanos() as f64 / ticks.max(1) as f64);
        }
        runs.sort_by(f64::total_cmp);
        runs[runs.len() / 2]
    }

    pub fn step(
        out: &mut impl Write,
        program: &Arc<Program>,
        records: &[TraceRecord],
    ) -> anyhow::Result<()> {
        let top = program
            .trp_by_name("goto")
            .context("the examples define no TRP `goto`")?;
        let mut interp = Interpreter::new(Arc::clone(program), top)?;
        let mut native =
            goto::Native::new("goto").context("the compiled module has no TRP `goto`")?;
        writeln!(
            out,
            "goto, wander and orient were compiled to Rust when trp was built (trp_compiler::Build, as `trp build` does)"
        )?;
        let states: Vec<&trp_runtime::State> = records.iter().map(|r| &r.state).collect();
        let mut same = 0;
        for s in &states {
            let (a, b) = (interp.tick(s), native.tick(s));
            // Firings name TRPs by index: compare them by name, the two programs number apart.
            let names = |d: &trp_runtime::Decision, c: &dyn Controller| -> Vec<(String, u32)> {
                d.chain
                    .iter()
                    .map(|f| (c.trp_name(f.trp).to_string(), f.rule))
                    .collect()
            };
            if a.action == b.action
                && a.no_rule == b.no_rule
                && names(&a, &interp) == names(&b, &native)
            {
                same += 1;
            }
        }
        writeln!(
            out,
            "compiled and interpreted goto decide alike (action and rules fired) on {same}/{} states of the embedded trace",
            states.len()
        )?;
        if same != states.len() {
            bail!("the compiled goto disagrees with the interpreter (a compiler bug)");
        }
        let interpreted = time_tick(&mut interp, &states);
        let native_ns = time_tick(&mut native, &states);
        writeln!(
            out,
            "the time of a tick is on stderr (it changes from run to run)"
        )?;
        eprintln!(
            "tick of goto, mean over the trace's states (this run, this machine): interpreter {interpreted:.0} ns, compiled {native_ns:.0} ns, {:.1}x faster",
            interpreted / native_ns.max(1e-9)
        );
        Ok(())
    }
}

fn embedded_world((name, text): (&str, &str)) -> anyhow::Result<Arc<World>> {
    Ok(Arc::new(World::from_text(Path::new(name), text)?))
}

/// Stage 3: the teacher drives, the trace is abstracted, the program is compared with it.
fn demonstrate(out: &mut impl Write, program: &Arc<Program>, args: &Args) -> anyhow::Result<()> {
    let world = embedded_world(TRAIN_WORLD)?;
    // Starts and goals are drawn as `trp eval`'s runs of the same seed draw them.
    let (mut sim, mut rng) = eval::start_episode(
        &world,
        &mut None,
        EpisodeRequest::drawn(Skill::Goto, args.seed, 0),
    )?;
    let mut teacher = demonstrator(Skill::Goto, WanderStyle::Cautious, rng::split(&mut rng));
    let options = RunOptions {
        skill: Skill::Goto,
        max_ticks: Skill::Goto.default_ticks(),
        stop_on_collision: true,
    };
    let mut raw = Vec::new();
    let summary = episode::run(
        &mut sim,
        &mut Driver::Teacher(teacher.as_mut()),
        &mut Perception::without_landmarks(),
        &options,
        0,
        |r| {
            raw.push(r.clone());
            Ok(())
        },
    )?;
    writeln!(
        out,
        "teacher in {}: {} after {} ticks, {} collisions, {:.1} m driven",
        world.name,
        serde_json::to_string(&summary.outcome)?,
        summary.ticks,
        summary.collisions,
        summary.distance
    )?;

    let mut abstractor = Abstractor::new(AbstractOptions::default());
    let mut high = Vec::with_capacity(raw.len());
    for r in &raw {
        abstractor.push(r, &mut high);
    }
    abstractor.finish(&mut high);
    let mut stats = abstraction::Summary::default();
    high.iter().for_each(|r| stats.add(r));
    let shares: Vec<String> = Action::ALL
        .iter()
        .filter(|&&a| stats.share(a) > 0.0)
        .map(|&a| format!("{} {:.1}%", a.name(), 100.0 * stats.share(a)))
        .collect();
    let (median, max) = stats.landmarks_per_scan().unwrap_or((0.0, 0));
    writeln!(
        out,
        "abstracted {} scans: actions {}; landmarks per scan median {median}, max {max}",
        stats.records,
        shares.join(", ")
    )?;

    let top = program
        .trp_by_name("goto")
        .context("the examples define no TRP `goto`")?;
    let mut interp = Interpreter::new(Arc::clone(program), top)?;
    let agreed = high
        .iter()
        .filter(|r| interp.tick(&r.state).action == r.action)
        .count();
    writeln!(
        out,
        "the hand-written goto agrees with the teacher on {agreed}/{} ticks ({:.1}%)",
        high.len(),
        100.0 * agreed as f64 / high.len().max(1) as f64
    )?;

    if let Some(dir) = &args.out {
        let mut w = RawTraceWriter::create(&dir.join("demonstration.raw.jsonl"))?;
        raw.iter().try_for_each(|r| w.write(r))?;
        let mut w = TraceWriter::create(&dir.join("demonstration.jsonl"))?;
        high.iter().try_for_each(|r| w.write(r))?;
        write_svg(&dir.join("demonstration.svg"), &world, &sim)?;
        writeln!(
            out,
            "wrote {}/demonstration.{{raw.jsonl,jsonl,svg}}",
            dir.display()
        )?;
    }
    Ok(())
}

/// Stage 4: the program drives in a test world.
fn run_program(out: &mut impl Write, program: &Arc<Program>, args: &Args) -> anyhow::Result<()> {
    let world = embedded_world(TEST_WORLD)?;
    let (mut sim, _) = eval::start_episode(
        &world,
        &mut None,
        EpisodeRequest::drawn(Skill::Wander, args.seed, 1),
    )?;
    let top = program
        .trp_by_name("wander")
        .context("the examples define no TRP `wander`")?;
    let mut interp = Interpreter::new(Arc::clone(program), top)?;
    let options = RunOptions {
        skill: Skill::Wander,
        max_ticks: Skill::Wander.default_ticks(),
        stop_on_collision: false,
    };
    let summary = episode::run(
        &mut sim,
        &mut Driver::Program(&mut interp),
        &mut Perception::with_landmarks(),
        &options,
        0,
        |_| Ok(()),
    )?;
    writeln!(out, "{}", serde_json::to_string(&summary)?)?;
    if let Some(dir) = &args.out {
        write_svg(&dir.join("wander.svg"), &world, &sim)?;
        writeln!(out, "wrote {}/wander.svg", dir.display())?;
    }
    Ok(())
}

fn write_svg(path: &Path, world: &World, sim: &Sim) -> anyhow::Result<()> {
    std::fs::write(path, trp_sim::draw::draw_episode(world, sim))
        .with_context(|| format!("{}: cannot write", path.display()))
}

/// Tick `name` over `records`, printing one line per decision with the rules that fired.
fn tick_trace(
    out: &mut impl Write,
    program: &Arc<Program>,
    name: &str,
    records: &[TraceRecord],
) -> anyhow::Result<()> {
    let top = program
        .trp_by_name(name)
        .with_context(|| format!("the examples define no TRP `{name}`"))?;
    let mut interp = Interpreter::new(Arc::clone(program), top)?;
    writeln!(out, "\n{name}:")?;
    writeln!(
        out,
        "  {:>6}  {:<11}  {:<11}  rules that fired (file:line  rule), top TRP first",
        "time", "decided", "demonstrated"
    )?;
    let mut agreed = 0;
    for record in records {
        let decision = interp.tick(&record.state);
        agreed += usize::from(decision.action == record.action);
        let chain: Vec<String> = decision
            .chain
            .iter()
            .filter_map(|f| {
                let trp = program.trps.get(f.trp as usize)?;
                let rule = trp.rules.get(f.rule as usize)?;
                Some(format!(
                    "{}:{}  {}",
                    rule.source.file, rule.source.line, rule.source.text
                ))
            })
            .collect();
        writeln!(
            out,
            "  {:>5.1}s  {:<11}  {:<11}  {}",
            record.t,
            decision.action.name(),
            record.action.name(),
            if decision.no_rule {
                "no rule applied".to_string()
            } else {
                chain.join("  ->  ")
            }
        )?;
    }
    writeln!(
        out,
        "  {name} agrees with the demonstration on {agreed}/{} ticks",
        records.len()
    )?;
    Ok(())
}

// ---- Stage 5 (issue 10): the learned goto -------------------------------------------------

/// The learned goto and the basic TRPs it delegates to, embedded (its `learn goto` block is
/// the bias).
const LEARNED_GOTO: &[(&str, &str)] = &[
    (
        "examples/learned/goto.trp",
        include_str!("../../../examples/learned/goto.trp"),
    ),
    (
        "examples/learned/basic/orient.trp",
        include_str!("../../../examples/learned/basic/orient.trp"),
    ),
    (
        "examples/learned/basic/wander.trp",
        include_str!("../../../examples/learned/basic/wander.trp"),
    ),
];

/// Stage 5: record three goto demonstrations in the training world, abstract them, and learn
/// the goto hierarchy from them with `trp learn --target goto`'s code; print the summary and
/// the learned TRP.
fn learn_goto(out: &mut impl Write, args: &Args) -> anyhow::Result<()> {
    use super::learn_hierarchy::{self, Refused};
    use trp_learn::foseq::hierarchy::Demo;

    let world = embedded_world(TRAIN_WORLD)?;
    let mut demos = Vec::new();
    let mut arena = None;
    for k in 0..3 {
        let (mut sim, mut rng) = eval::start_episode(
            &world,
            &mut arena,
            EpisodeRequest::drawn(Skill::Goto, args.seed, 100 + k),
        )?;
        let mut teacher = demonstrator(Skill::Goto, WanderStyle::Cautious, rng::split(&mut rng));
        let options = RunOptions {
            skill: Skill::Goto,
            max_ticks: Skill::Goto.default_ticks(),
            stop_on_collision: true,
        };
        let mut abstractor = Abstractor::new(AbstractOptions::default());
        let mut high = Vec::new();
        episode::run(
            &mut sim,
            &mut Driver::Teacher(teacher.as_mut()),
            &mut Perception::without_landmarks(),
            &options,
            0,
            |r| {
                abstractor.push(r, &mut high);
                Ok(())
            },
        )?;
        abstractor.finish(&mut high);
        demos.push(Demo {
            name: format!("demonstration {}", k + 1),
            steps: high.into_iter().map(|r| (r.state, r.action)).collect(),
        });
    }

    let (file, _) = LEARNED_GOTO[0];
    let loader = LEARNED_GOTO
        .iter()
        .fold(MemoryLoader::new(), |l, (name, text)| l.with(*name, *text));
    let compiled = trp_compiler::compile_paths_with(&[PathBuf::from(file)], &loader);
    let (Some(program), false) = (compiled.program.clone(), compiled.has_errors()) else {
        eprint!("{}", compiled.render(false, MessageFormat::Human));
        bail!("the embedded learned goto does not compile");
    };
    let root = (compiled.semantics.loaded.modules.iter())
        .find(|m| m.kind == trp_compiler::load::ModuleKind::Root)
        .context("the embedded learned goto was not loaded")?;
    let block = trp_learn::ilp::bias::root_biases(&compiled)
        .into_iter()
        .find(|b| b.target_name == "goto")
        .context("the embedded learned goto has no `learn goto` block")?;
    let problem = trp_learn::ilp::bias::problem(&compiled, block, Arc::new(program))
        .map_err(|e| anyhow::anyhow!("{file}: {}", e.message))?;
    let hierarchy = learn_hierarchy::detect(&root.ast, &problem)
        .context("the embedded `learn goto` block names no basic TRPs")?;
    let learned = match learn_hierarchy::learn(
        file, &root.ast, problem, &hierarchy, &demos, &loader, false,
    ) {
        Ok(l) => l,
        Err(Refused::Input(m) | Refused::Bug(m)) => bail!("learning goto: {m}"),
    };
    // The labelling of each demonstration and the totals; the per-sequence lines are long.
    for line in learned.summary.iter().filter(|l| !l.starts_with("  ")) {
        writeln!(out, "{line}")?;
    }
    // The learned TRP itself (the grammar block is long; `trp learn` stores it).
    let mut inside = false;
    for line in learned.text.lines() {
        inside |= line.starts_with("trp goto(");
        if inside && !line.trim_start().starts_with("///") {
            writeln!(out, "{line}")?;
        }
        if inside && line == "}" {
            break;
        }
    }
    Ok(())
}
