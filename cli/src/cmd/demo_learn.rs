//! `trp demo`'s learning stage (issue 9): the paper's Sec. V end to end, in memory.
//!
//! 1. The cautious wander teacher drives two episodes in each of the five training worlds
//!    made for wander, recorded as `examples/learned/regenerate.sh` records them (seed 1, so
//!    the learned programs are the committed ones); every
//!    tick is abstracted (as `trp abstract` does) and labelled from ground truth with whether
//!    something lies in its front zone (as `trp record --label front_zone` does).
//! 2. `front_zone` is learned from the labelled snapshots with the bias of
//!    `examples/learned/bias/front_zone.trp`, then `wander` from the same records (state and
//!    action) with the bias of `examples/learned/bias/wander.trp`, over the learned concept:
//!    the same learner and the same rewriting as `trp learn`.
//! 3. Each learned item is printed beside the hand-written one of `examples/nav/wander.trp`,
//!    and both wanders drive a few `trp eval`-style runs in a test world (operator and all).
//!
//! With `--out DIR` the snapshots and the learned programs are written there.

use super::eval::Interpreted;
use super::learn::{learn_program, LearnFailure};
use super::record::{Labelling, Snapshots};
use anyhow::{bail, Context};
use sha2::{Digest, Sha256};
use std::cell::Cell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::Program;
use trp_compiler::{Compilation, MemoryLoader, MessageFormat};
use trp_grammar::ast::{Item, ItemKind};
use trp_learn::concept::LabelledRecord;
use trp_learn::ilp::{self, bias, Example, Problem, Value};
use trp_runtime::trace::RawRecord;
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::episode::{self, Driver, RunOptions};
use trp_sim::eval::{self, space::Arena, Agent, EpisodeRequest};
use trp_sim::{rng, Perception, World};

/// Where the demonstrations are recorded: the five training worlds made for wander, as
/// `examples/learned/regenerate.sh` records them.
const TRAIN_WORLDS: &[(&str, &str)] = &[
    (
        "examples/worlds/corridor_l.yaml",
        include_str!("../../../examples/worlds/corridor_l.yaml"),
    ),
    (
        "examples/worlds/rooms_doors.yaml",
        include_str!("../../../examples/worlds/rooms_doors.yaml"),
    ),
    (
        "examples/worlds/cluttered.yaml",
        include_str!("../../../examples/worlds/cluttered.yaml"),
    ),
    (
        "examples/worlds/traps.yaml",
        include_str!("../../../examples/worlds/traps.yaml"),
    ),
    (
        "examples/worlds/people_hall.yaml",
        include_str!("../../../examples/worlds/people_hall.yaml"),
    ),
];

/// Episodes recorded in each training world (the learner needs the teacher's rare close
/// calls, the ring of its front zone, which one episode a world rarely holds).
const EPISODES: u64 = 2;

/// Where both wanders are tried (a test world).
const TEST_WORLD: (&str, &str) = (
    "examples/worlds/office.yaml",
    include_str!("../../../examples/worlds/office.yaml"),
);

/// The biases, under the names the learned programs get (`examples/learned/`), so that the
/// wander bias's `use front_zone::...` finds the learned concept beside it.
const FRONT_ZONE: (&str, &str) = (
    "examples/learned/front_zone.trp",
    include_str!("../../../examples/learned/bias/front_zone.trp"),
);
const WANDER: (&str, &str) = (
    "examples/learned/wander.trp",
    include_str!("../../../examples/learned/bias/wander.trp"),
);

/// The hand-written programs the learned ones are shown beside.
const HAND_WRITTEN: (&str, &str) = (
    "examples/nav/wander.trp",
    include_str!("../../../examples/nav/wander.trp"),
);

/// Runs per program in the test world.
const RUNS: u64 = 5;

/// The seed the demonstrations are recorded with: `examples/learned/regenerate.sh`'s, so the
/// stage re-learns exactly the committed `examples/learned/front_zone.trp` and `wander.trp`
/// (a demonstration of reproducibility). The learned wander depends on the recording: from
/// other seeds' demonstrations the learner sometimes finds no turn for an obstacle dead
/// ahead, and that wander drives into it (see the book's Learned programs).
const RECORD_SEED: u64 = 1;

/// Run the stage, writing its report to `out`.
pub(crate) fn run(out: &mut impl Write, seed: u64, dir: Option<&Path>) -> anyhow::Result<()> {
    // 1. Demonstrations, labelled.
    let mut files: Vec<(String, Vec<LabelledRecord>)> = Vec::new();
    for world in TRAIN_WORLDS {
        let world = Arc::new(World::from_text(Path::new(world.0), world.1)?);
        for episode in 0..EPISODES {
            let snaps = demonstrate(&world, RECORD_SEED, episode)?;
            files.push((format!("wander-{}-{episode}.jsonl", world.name), snaps));
        }
    }
    let total: usize = files.iter().map(|(_, s)| s.len()).sum();
    let obstacles: usize = files
        .iter()
        .flat_map(|(_, s)| s)
        .filter(|r| r.label == trp_sim::demo::OBSTACLE)
        .count();
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    writeln!(
        out,
        "the cautious wander teacher drove {EPISODES} episodes in each of {} training worlds \
         ({}): {total} states, {obstacles} of them labelled `obstacle` from ground truth \
         (something in the 0.8 m corridor ahead, or that driving on would bring within 0.2 m \
         of the robot)",
        TRAIN_WORLDS.len(),
        names.join(", ")
    )?;
    let texts: Vec<(String, String)> = files
        .iter()
        .map(|(name, snaps)| {
            let mut text = String::new();
            for r in snaps {
                text.push_str(&serde_json::to_string(r)?);
                text.push('\n');
            }
            Ok((name.clone(), text))
        })
        .collect::<anyhow::Result<_>>()?;
    let sources: Vec<(String, String, usize)> = files
        .iter()
        .zip(&texts)
        .map(|((name, snaps), (_, text))| {
            let hash = Sha256::digest(text.as_bytes());
            let hex: String = hash.iter().take(8).map(|b| format!("{b:02x}")).collect();
            (name.clone(), hex, snaps.len())
        })
        .collect();

    // 2. front_zone, then wander over it.
    let loader = MemoryLoader::new().with(FRONT_ZONE.0, FRONT_ZONE.1);
    let zone_text = learn(&loader, FRONT_ZONE.0, "front_zone", &files, &sources)?;
    let loader = MemoryLoader::new()
        .with(FRONT_ZONE.0, zone_text.as_bytes())
        .with(WANDER.0, WANDER.1);
    let wander_text = learn(&loader, WANDER.0, "wander", &files, &sources)?;

    // 3. Beside the hand-written ones.
    let hand = trp_grammar::parse(HAND_WRITTEN.1).module;
    let learned_zone = trp_grammar::parse(&zone_text).module;
    let learned_wander = trp_grammar::parse(&wander_text).module;
    for (name, learned) in [("front_zone", &learned_zone), ("wander", &learned_wander)] {
        writeln!(out, "\n{name}, hand-written ({}):", HAND_WRITTEN.0)?;
        write_item(out, &hand.items, name)?;
        writeln!(out, "{name}, learned:")?;
        write_item(out, &learned.items, name)?;
    }

    // 4. Both wanders in a test world.
    let world = Arc::new(World::from_text(Path::new(TEST_WORLD.0), TEST_WORLD.1)?);
    let arena = Arena::new(&world);
    writeln!(
        out,
        "\nin {}, a test world, {RUNS} runs each (trp eval's protocol):",
        world.name
    )?;
    let hand_program = compile(
        &MemoryLoader::new().with(HAND_WRITTEN.0, HAND_WRITTEN.1),
        HAND_WRITTEN.0,
    )?;
    let learned_program = compile(
        &MemoryLoader::new()
            .with(FRONT_ZONE.0, zone_text.as_bytes())
            .with(WANDER.0, wander_text.as_bytes()),
        WANDER.0,
    )?;
    for (label, program) in [
        ("hand-written wander", hand_program),
        ("learned wander", learned_program),
    ] {
        let line = try_in(&world, &arena, Arc::new(program), seed)?;
        writeln!(out, "  {label:<20} {line}")?;
    }

    if let Some(dir) = dir {
        for (name, text) in &texts {
            std::fs::write(dir.join(name), text)
                .with_context(|| format!("{}: cannot write", dir.join(name).display()))?;
        }
        for (name, text) in [("front_zone.trp", &zone_text), ("wander.trp", &wander_text)] {
            let path: PathBuf = dir.join(name);
            std::fs::write(&path, text)
                .with_context(|| format!("{}: cannot write", path.display()))?;
        }
        writeln!(
            out,
            "wrote the labelled snapshots and front_zone.trp, wander.trp to {}",
            dir.display()
        )?;
    }
    Ok(())
}

/// One labelled demonstration of the cautious wander teacher in `world`.
fn demonstrate(world: &Arc<World>, seed: u64, episode: u64) -> anyhow::Result<Vec<LabelledRecord>> {
    let style = WanderStyle::Cautious;
    // Started as `trp record` starts its episodes (inside the building, in the main free
    // space), for as long (the skill's default), so the demo learns from what
    // `examples/learned/regenerate.sh` records.
    let (mut sim, mut rng) = eval::record_start(
        world,
        &mut None,
        EpisodeRequest::drawn(Skill::Wander, seed, episode),
    )?;
    let mut teacher = demonstrator(Skill::Wander, style, rng::split(&mut rng));
    let label = Rc::new(Cell::new(false));
    let mut labelling = Labelling {
        teacher: teacher.as_mut(),
        zone: Some(style.zone()),
        label: Rc::clone(&label),
    };
    let options = RunOptions {
        skill: Skill::Wander,
        max_ticks: Skill::Wander.default_ticks(),
        stop_on_collision: true,
    };
    let mut snapshots = Snapshots::new();
    let mut out = Vec::new();
    episode::run(
        &mut sim,
        &mut Driver::Teacher(&mut labelling),
        &mut Perception::without_landmarks(),
        &options,
        episode,
        |r: &RawRecord| {
            snapshots.push(r, label.get(), &mut out);
            Ok(())
        },
    )?;
    snapshots.finish(&mut out);
    Ok(out)
}

fn compile(loader: &MemoryLoader, file: &str) -> anyhow::Result<Program> {
    let compiled = trp_compiler::compile_paths_with(&[PathBuf::from(file)], loader);
    checked(compiled, file)
}

fn checked(compiled: Compilation, file: &str) -> anyhow::Result<Program> {
    if compiled.has_errors() {
        eprint!("{}", compiled.render(false, MessageFormat::Human));
        bail!("{file} does not check (see above)");
    }
    compiled
        .program
        .with_context(|| format!("{file} could not be compiled"))
}

/// Learn `target` of `file` (in `loader`) from the snapshots: labels for a concept, actions
/// for a TRP. Returns the rewritten program's text.
fn learn(
    loader: &MemoryLoader,
    file: &str,
    target: &str,
    files: &[(String, Vec<LabelledRecord>)],
    sources: &[(String, String, usize)],
) -> anyhow::Result<String> {
    let compiled = trp_compiler::compile_paths_with(&[PathBuf::from(file)], loader);
    if compiled.has_errors() {
        eprint!("{}", compiled.render(false, MessageFormat::Human));
        bail!("{file} does not check (see above)");
    }
    let program = compiled
        .program
        .clone()
        .with_context(|| format!("{file} could not be compiled"))?;
    let block = bias::root_biases(&compiled)
        .into_iter()
        .find(|b| b.target_name == target)
        .with_context(|| format!("{file} has no `learn {target}` block"))?;
    let root = (compiled.semantics.loaded.modules.iter())
        .find(|m| m.kind == trp_compiler::load::ModuleKind::Root)
        .with_context(|| format!("{file} could not be read"))?;
    let mut problem: Problem = bias::problem(&compiled, block, Arc::new(program))
        .map_err(|e| anyhow::anyhow!("{file}: {}", e.message))?;
    for (name, snaps) in files {
        for (line, r) in snaps.iter().enumerate() {
            let class = if problem.target.kind == ilp::TargetKind::Concept {
                trp_learn::concept::class_of(&problem.target, &problem.program, &r.label)
                    .map_err(|m| anyhow::anyhow!("{name}:{}: {m}", line + 1))?
            } else {
                let action = r.action.unwrap_or(trp_runtime::Action::Stop);
                let found = problem
                    .target
                    .classes
                    .iter()
                    .position(|c| *c == Value::Action(action));
                match found {
                    Some(c) => c as u32,
                    None => bail!(
                        "{name}:{}: action `{action}` is not one `{target}` may answer",
                        line + 1
                    ),
                }
            };
            problem.examples.push(Example {
                state: r.state.clone(),
                class,
            });
        }
    }
    match learn_program(file, &root.ast, &problem, sources, loader, &ilp::Quiet) {
        Ok((text, _)) => Ok(text),
        Err(LearnFailure::Input(m) | LearnFailure::Bug(m)) => bail!(m),
    }
}

/// Print the rules of item `name` of `items` (its own docs left out; each rule's kept).
fn write_item(out: &mut impl Write, items: &[Item], name: &str) -> anyhow::Result<()> {
    let item = items
        .iter()
        .find(|i| match &i.kind {
            ItemKind::Trp(t) => t.name.name == name,
            ItemKind::Concept(c) => c.name.name == name,
            _ => false,
        })
        .with_context(|| format!("no item `{name}` to show"))?;
    let mut item = item.clone();
    item.docs.clear();
    for line in trp_grammar::print_item(&item).lines() {
        writeln!(out, "    {line}")?;
    }
    Ok(())
}

/// `RUNS` runs of `program`'s wander in `world`: successes, interventions and outcomes.
fn try_in(
    world: &Arc<World>,
    arena: &Arena,
    program: Arc<Program>,
    seed: u64,
) -> anyhow::Result<String> {
    let top = program
        .trp_by_name("wander")
        .context("the program defines no TRP `wander`")?;
    let (mut ok, mut interventions) = (0, 0);
    let mut outcomes: Vec<String> = Vec::new();
    for index in 0..RUNS {
        let agent = |_rng| {
            let i = Interpreter::new(Arc::clone(&program), top)
                .map_err(|e| trp_sim::SimError::NoRoom(e.to_string()))?;
            Ok(Agent::Program(Box::new(Interpreted(i))))
        };
        let f = eval::run_one(
            world,
            arena,
            Skill::Wander,
            seed,
            index,
            eval::Protocol::default(),
            &agent,
        )?;
        ok += usize::from(f.record.success);
        interventions += f.record.interventions;
        if !f.record.success {
            outcomes.push(serde_json::to_string(&f.record.outcome)?);
        }
    }
    let failures = if outcomes.is_empty() {
        String::new()
    } else {
        format!(" (failed: {})", outcomes.join(", "))
    };
    Ok(format!(
        "{ok}/{RUNS} runs succeeded, {interventions} interventions{failures}"
    ))
}
