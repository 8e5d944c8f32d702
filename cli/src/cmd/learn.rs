//! `trp learn PROGRAM.trp --examples FILE...`: learn the TRP or concept a `learn` block names
//! from examples, and write the program with that item's rules replaced (everything else,
//! comments included, kept) through the canonical printer. Without PROGRAM, `--sequences` /
//! `--traces` run FOSeq grammar induction instead (see [`super::learn_sequences`]).
//!
//! Examples: for a TRP, high-level traces (state + action), or raw traces and CARMEN logs,
//! abstracted on the way with `trp abstract`'s defaults; for a concept, labelled snapshots
//! (state + label). The learned item's doc comment names the example files with content hashes,
//! the example counts and the training first-match accuracy; each rule's doc its coverage.

use super::learn_sequences;

use crate::output::{self, Output};
use anyhow::Context as _;
use sha2::{Digest, Sha256};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::{FsLoader, MessageFormat};
use trp_learn::abstraction::{AbstractOptions, Abstractor};
use trp_learn::carmen::CarmenOptions;
use trp_learn::ilp::{self, bias, emit, Example, Problem, TargetKind, Value};
use trp_learn::source::{self, Format};

/// The first line of a learned item's doc section; a re-run replaces from here on.
pub(crate) const LEARNED_MARK: &str = "Learned by `trp learn` from ";

#[derive(clap::Args)]
pub struct Args {
    /// The program with the `learn` block to learn (the ILP learner); leave out for FOSeq.
    #[arg(value_parser = output::input_file, conflicts_with_all = ["sequences", "traces"])]
    pub program: Option<PathBuf>,
    /// The TRP or concept to learn (needed when the file has several `learn` blocks).
    #[arg(long, requires = "program")]
    pub target: Option<String>,
    /// Example files: high-level traces, raw traces or CARMEN logs for a TRP; labelled
    /// snapshots for a concept. Plain or gzip.
    #[arg(long, num_args = 1.., value_parser = output::input_file, requires = "program")]
    pub examples: Vec<PathBuf>,
    /// FOSeq's arguments; its `-o` is also where the learned program goes (`-` for standard
    /// output).
    #[command(flatten)]
    pub sequences: learn_sequences::SequenceArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(program) = args.program.clone() else {
        return learn_sequences::run(args.sequences);
    };
    if args.examples.is_empty() {
        return fail("`trp learn PROGRAM.trp` needs --examples FILE...");
    }
    let output = args.sequences.output.clone();
    let output = (output.as_os_str() != "-").then_some(output);
    run_program(Learn {
        program,
        target: args.target,
        examples: args.examples,
        output,
    })
}

/// What the ILP learner was asked for.
pub(crate) struct Learn {
    pub(crate) program: PathBuf,
    pub(crate) target: Option<String>,
    pub(crate) examples: Vec<PathBuf>,
    pub(crate) output: Option<PathBuf>,
}

/// An error in an input, already naming its place.
pub(crate) fn fail(message: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("error: {message}");
    Ok(ExitCode::from(1))
}

fn run_program(args: Learn) -> anyhow::Result<ExitCode> {
    if let Some(out) = &args.output {
        let mut inputs: Vec<(&str, &Path)> = vec![("PROGRAM", &args.program)];
        inputs.extend(args.examples.iter().map(|e| ("--examples", e.as_path())));
        output::refuse_same_file(out, "-o", &inputs)?;
    }
    let file = args.program.display().to_string();
    let compiled = trp_compiler::compile_files(std::slice::from_ref(&args.program));
    if compiled.has_errors() {
        eprint!("{}", compiled.render(false, MessageFormat::Human));
        return fail(format!("{file} has errors; fix them before learning"));
    }
    let Some(program) = compiled.program.clone() else {
        return fail(format!("{file} could not be compiled"));
    };
    // The checked tree and its biases: what the compiler read, not a second parse.
    let Some(root) = (compiled.semantics.loaded.modules.iter())
        .find(|m| m.kind == trp_compiler::load::ModuleKind::Root)
    else {
        return fail(format!("{file} could not be read"));
    };
    let blocks = bias::root_biases(&compiled);
    let block = match (&args.target, blocks.as_slice()) {
        (_, []) => return fail(format!("{file} has no `learn` block")),
        (None, [one]) => *one,
        (None, many) => {
            let names: Vec<String> = many
                .iter()
                .map(|b| format!("`{}`", b.target_name))
                .collect();
            return fail(format!(
                "{file} has {} `learn` blocks ({}); say which with --target",
                many.len(),
                names.join(", ")
            ));
        }
        (Some(t), all) => match all.iter().find(|b| &b.target_name == t) {
            Some(b) => *b,
            None => {
                let names: Vec<String> =
                    all.iter().map(|b| format!("`{}`", b.target_name)).collect();
                return fail(format!(
                    "{file} has no `learn {t}` block (it has {})",
                    names.join(", ")
                ));
            }
        },
    };
    let mut problem = match bias::problem(&compiled, block, Arc::new(program)) {
        Ok(p) => p,
        Err(e) => {
            return fail(match e.line {
                Some(l) => format!("{file}:{l}: {}", e.message),
                None => format!("{file}: {}", e.message),
            })
        }
    };
    if let Some(h) = super::learn_hierarchy::detect(&root.ast, &problem) {
        return super::learn_hierarchy::run(&args, &file, &root.ast, problem, h);
    }
    let mut sources = Vec::new();
    for path in &args.examples {
        let before = problem.examples.len();
        if let Err(message) = read_examples(&mut problem, path) {
            return fail(message);
        }
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        let hash = Sha256::digest(&bytes);
        let hex: String = hash.iter().take(8).map(|b| format!("{b:02x}")).collect();
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        sources.push((name, hex, problem.examples.len() - before));
    }

    let bar = indicatif::ProgressBar::new(problem.examples.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} states {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if problem.examples.len() < 20_000 {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let progress = Bar(bar.clone());
    let result = learn_program(&file, &root.ast, &problem, &sources, &FsLoader, &progress);
    bar.finish_and_clear();
    let (out_text, learned) = match result {
        Ok(done) => done,
        Err(LearnFailure::Input(message)) => return fail(message),
        Err(LearnFailure::Bug(message)) => anyhow::bail!(message),
    };

    summary(&learned, &problem);
    match &args.output {
        Some(path) => {
            let mut out = Output::create(path)?;
            out.write_all(out_text.as_bytes())?;
            out.commit()?;
        }
        None => output::print(&out_text)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// Why [`learn_program`] gave no program.
pub(crate) enum LearnFailure {
    /// The examples or the bias cannot be learned from (a message naming the file).
    Input(String),
    /// The learned program does not check: a bug in the learner (diagnostics already shown).
    Bug(String),
}

/// Learn `problem` (examples read) and write `module`, the checked root tree of `file`, with
/// the target's rules replaced and its docs naming `sources` (file name, hash, examples):
/// the program's text through the one printer, checked with `loader` as `file` (so its
/// `use`s resolve where it will live), and the rule list. Shared by `trp learn` and
/// `trp demo`.
pub(crate) fn learn_program(
    file: &str,
    module: &trp_grammar::ast::Module,
    problem: &Problem,
    sources: &[(String, String, usize)],
    loader: &dyn trp_compiler::FileLoader,
    progress: &dyn ilp::Progress,
) -> Result<(String, ilp::Learned), LearnFailure> {
    let learned = ilp::learn_with(problem, progress).map_err(|e| {
        LearnFailure::Input(format!(
            "{file}: cannot learn `{}`: {e}",
            problem.target.name
        ))
    })?;
    // The item's docs: what was there before the last learned section, then this one.
    let mut module = module.clone();
    let old_docs = module
        .items
        .iter()
        .find_map(|i| match &i.kind {
            trp_grammar::ast::ItemKind::Trp(t) if t.name.name == problem.target.name => {
                Some(&i.docs)
            }
            trp_grammar::ast::ItemKind::Concept(c) if c.name.name == problem.target.name => {
                Some(&i.docs)
            }
            _ => None,
        })
        .cloned()
        .unwrap_or_default();
    let mut docs: Vec<String> = old_docs
        .iter()
        .take_while(|l| !l.starts_with(LEARNED_MARK))
        .cloned()
        .collect();
    while docs.last().is_some_and(|l| l.trim().is_empty()) {
        docs.pop();
    }
    if !docs.is_empty() {
        docs.push(String::new());
    }
    docs.extend(learned_docs(&learned, sources));
    if !emit::replace_rules(&mut module, &learned, &problem.program, docs) {
        return Err(LearnFailure::Input(format!(
            "{file}: `{}` is not a TRP or concept of this file",
            problem.target.name
        )));
    }
    let out_text = trp_grammar::print(&module);

    // The output must pass `trp check` (in the program's folder, so its `use`s resolve).
    let check = trp_compiler::compile_source_with(file, &out_text, loader);
    if check.has_errors() {
        eprint!("{}", check.render(false, MessageFormat::Human));
        return Err(LearnFailure::Bug(
            "the learned program does not check (a bug in trp learn)".into(),
        ));
    }
    Ok((out_text, learned))
}

pub(crate) struct Bar(pub(crate) indicatif::ProgressBar);

impl ilp::Progress for Bar {
    fn facts(&self, done: usize, _total: usize) {
        self.0.set_position(done as u64);
    }
    fn rule(&self, index: usize) {
        self.0.set_message(format!("{} rule(s)", index + 1));
    }
}

fn learned_docs(learned: &ilp::Learned, sources: &[(String, String, usize)]) -> Vec<String> {
    let mut docs = vec![format!(
        "{LEARNED_MARK}{} examples in {} file(s):",
        learned.examples,
        sources.len()
    )];
    for (name, hash, n) in sources {
        docs.push(format!("- {name} (sha256 {hash}…): {n} examples"));
    }
    docs.push(format!(
        "Training first-match accuracy {:.4} ({} of {}).",
        learned.accuracy(),
        learned.correct,
        learned.examples
    ));
    docs
}

pub(crate) fn summary(learned: &ilp::Learned, problem: &Problem) {
    eprintln!(
        "learned `{}` from {} examples:",
        problem.target.name, learned.examples
    );
    eprintln!("  {:>4}  {:<22} {:>8} {:>8}", "rule", "value", "pos", "neg");
    for (i, r) in learned.rules.iter().enumerate() {
        let name = problem
            .target
            .classes
            .get(r.class as usize)
            .map_or("?".to_string(), |c| emit::value_name(&problem.program, c));
        let name = if r.body.is_empty() {
            format!("{name} (default)")
        } else {
            name
        };
        eprintln!("  {:>4}  {:<22} {:>8} {:>8}", i + 1, name, r.pos, r.neg);
    }
    eprintln!(
        "  training first-match accuracy {:.4} ({} of {})",
        learned.accuracy(),
        learned.correct,
        learned.examples
    );
    if learned.faults > 0 {
        eprintln!(
            "warning: {} background evaluations were abandoned by the interpreter (counted as failing)",
            learned.faults
        );
    }
}

/// The first non-blank line of a file (plain or gzip), for telling its kind.
fn first_line(path: &Path) -> Result<String, String> {
    let mut input = trp_learn::input::open(path, None).map_err(|e| {
        format!(
            "{}: {}",
            path.display(),
            trp_learn::input::describe_read_error(&e)
        )
    })?;
    let mut line = String::new();
    for _ in 0..1000 {
        line.clear();
        match input.read_line(&mut line) {
            Ok(0) => break,
            Ok(_) if line.trim().is_empty() => continue,
            Ok(_) => return Ok(line),
            Err(e) => {
                return Err(format!(
                    "{}: {}",
                    path.display(),
                    trp_learn::input::describe_read_error(&e)
                ))
            }
        }
    }
    Ok(String::new())
}

fn add_example(
    problem: &mut Problem,
    state: trp_runtime::State,
    action: trp_runtime::Action,
) -> Result<(), String> {
    let class = problem
        .target
        .classes
        .iter()
        .position(|c| *c == Value::Action(action))
        .ok_or_else(|| {
            format!(
                "action `{action}` is not one `{}` may answer",
                problem.target.name
            )
        })?;
    problem.examples.push(Example {
        state,
        class: class as u32,
    });
    Ok(())
}

/// Read one example file into the problem; errors name the file and line.
fn read_examples(problem: &mut Problem, path: &Path) -> Result<(), String> {
    let name = path.display().to_string();
    if problem.target.kind == TargetKind::Concept {
        let reader = trp_learn::concept::read_labelled(path).map_err(|e| e.to_string())?;
        for item in reader {
            let (line, record) = item.map_err(|e| e.to_string())?;
            trp_learn::concept::add(problem, record)
                .map_err(|m| format!("{name}:{line}: field 'label': {m}"))?;
        }
        return Ok(());
    }
    let first = first_line(path)?;
    let high_level = serde_json::from_str::<serde_json::Value>(&first)
        .ok()
        .and_then(|v| v.as_object().map(|o| o.contains_key("state")))
        .unwrap_or(false);
    if high_level {
        let reader = trp_learn::trace::read_trace(path).map_err(|e| e.to_string())?;
        for item in reader {
            let (line, record) = item.map_err(|e| e.to_string())?;
            add_example(problem, record.state, record.action)
                .map_err(|m| format!("{name}:{line}: field 'action': {m}"))?;
        }
        return Ok(());
    }
    // A raw trace or a CARMEN log: abstract it as `trp abstract` does by default.
    let mut records = source::open(path, Format::Auto, CarmenOptions::default(), None)
        .map_err(|e| e.to_string())?;
    let mut abstractor = Abstractor::new(AbstractOptions::default());
    let mut ready = Vec::new();
    let push = |ready: &mut Vec<trp_runtime::trace::TraceRecord>, problem: &mut Problem| {
        for r in ready.drain(..) {
            // Abstraction labels primitive actions only, each a class of a TRP.
            let _ = add_example(problem, r.state, r.action);
        }
    };
    for item in records.by_ref() {
        let (_, raw) = item.map_err(|e| e.to_string())?;
        abstractor.push(&raw, &mut ready);
        push(&mut ready, problem);
    }
    abstractor.finish(&mut ready);
    push(&mut ready, problem);
    Ok(())
}
