//! `trp learn --sequences FILE [-o OUT]`: FOSeq over a file of sequences, one a line of
//! space-separated terms (`orient(turn_left) wander(go_fwd) ... in_goal(nil)`). Writes the
//! generalised grammar as a `grammar` block (`trp_learn::foseq::text::grammar_block`, printed
//! by the one printer); a summary of every sequence's grammar, the scores and the adaptations
//! goes to stderr.
//!
//! `trp learn --traces TRACE... --from P.trp --use orient,wander --goal-of goto [-o OUT]`:
//! the step before, the applicable TRPs (`trp_learn::foseq::applicable`): each high-level
//! trace becomes one line of such a sequences file, the basic TRPs run by the interpreter.

use crate::output::{self, Output};
use anyhow::Context as _;
use std::io::IsTerminal as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::RuleKind;
use trp_compiler::MessageFormat;
use trp_learn::foseq::applicable::{label, Candidate};
use trp_learn::foseq::text::{grammar_block, read_line, SequenceError};
use trp_learn::foseq::{learn, Adaptation, InduceOptions, LearnOptions, Symbols, Terminal};
use trp_learn::input::{self, Line, LineReader};
use trp_learn::trace::TraceReader;
use trp_runtime::{Controller, Firing, State};

/// Errors shown one by one before only counting.
const SHOWN_ERRORS: usize = 10;

/// A line longer than this is refused (a sequence of about a million terms).
const MAX_LINE: usize = 32 << 20;

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("foseq_input").args(["sequences", "traces"])))]
pub struct SequenceArgs {
    /// Learn a grammar from FILE: one sequence a line of space-separated terms such as
    /// `orient(turn_left)`; blank lines and lines starting with `#` are skipped. Plain or gzip.
    #[arg(long, value_name = "FILE", value_parser = output::input_file)]
    pub sequences: Option<PathBuf>,
    /// Instead, write a sequences file: each high-level trace (.jsonl, e.g. a goto
    /// demonstration through `trp abstract`) becomes one line naming, per step, the basic TRP
    /// (`--use`) that gives the demonstrated action; needs --from, --use and --goal-of.
    #[arg(long, value_name = "TRACE", num_args = 1.., value_parser = output::input_file,
          requires_all = ["from", "use_trps", "goal_of"])]
    pub traces: Vec<PathBuf>,
    /// The program holding the basic TRPs and the goal TRP (with --traces).
    #[arg(long, value_name = "P.trp", value_parser = output::input_file)]
    pub from: Option<PathBuf>,
    /// The basic TRPs tried on every step, in the order that breaks ties (with --traces).
    #[arg(long = "use", value_name = "TRP,...", value_delimiter = ',')]
    pub use_trps: Vec<String>,
    /// The TRP whose goal rule is the task's goal: a step where it holds is `in_goal(nil)`.
    #[arg(long, value_name = "TRP")]
    pub goal_of: Option<String>,
    /// Keep runs of the same term instead of collapsing them to one (with --traces).
    #[arg(long)]
    pub no_collapse: bool,
    /// Where to write the grammar (or the sequences); `-` (the default) for standard output.
    #[arg(short, long, default_value = "-")]
    pub output: PathBuf,
    /// Minimum support t: how many times a pair must repeat to become a rule (at least 2).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(2..))]
    pub min_support: u32,
    /// How many of the best grammars are kept for the generalisation (b, at least 1).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    pub keep_best: u64,
    /// Keep Re-Pair's nested pair rules instead of inlining single-use rules into flat n-grams.
    #[arg(long)]
    pub no_flatten: bool,
    /// The name of the `grammar` block written (the task the sequences demonstrate).
    #[arg(long, default_value = "task", value_name = "NAME")]
    pub name: String,
}

pub fn run(args: SequenceArgs) -> anyhow::Result<ExitCode> {
    if !args.traces.is_empty() {
        return run_traces(&args);
    }
    let Some(path) = args.sequences.as_deref() else {
        anyhow::bail!("give --sequences FILE or --traces TRACE...");
    };
    output::refuse_same_file(&args.output, "-o", &[("--sequences", path)])?;
    let mut symbols = Symbols::new();
    let (sequences, lines, errors) = read(path, &mut symbols)?;
    if !errors.is_empty() {
        for e in errors.iter().take(SHOWN_ERRORS) {
            eprintln!(
                "error: {}:{}:{}: {}",
                path.display(),
                e.line,
                e.column,
                e.message
            );
        }
        if errors.len() > SHOWN_ERRORS {
            eprintln!("error: ... and {} more", errors.len() - SHOWN_ERRORS);
        }
        return Ok(ExitCode::from(1));
    }
    if sequences.is_empty() {
        eprintln!(
            "error: {}: no sequences (every line is blank or a # comment)",
            path.display()
        );
        return Ok(ExitCode::from(1));
    }
    let options = LearnOptions {
        induce: InduceOptions {
            min_support: args.min_support,
            flatten: !args.no_flatten,
        },
        keep_best: usize::try_from(args.keep_best).unwrap_or(usize::MAX),
    };
    let learned = learn(&sequences, &options);
    let block = match grammar_block(&args.name, &learned.grammar, &sequences, &symbols) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return Ok(ExitCode::from(1));
        }
    };

    let mut out = Output::create(&args.output)?;
    out.write_all(trp_grammar::print(&trp_grammar::build::module(vec![block.item])).as_bytes())?;
    out.commit()?;

    let m = sequences.len();
    eprintln!(
        "{}: {m} sequence{}, {} items, {} distinct terms",
        path.display(),
        if m == 1 { "" } else { "s" },
        sequences.iter().map(Vec::len).sum::<usize>(),
        symbols.len()
    );
    for (i, g) in learned.grammars.iter().enumerate() {
        eprintln!(
            "  line {}: {} items, {} rule(s), size {}, eval {:.3} of {m}",
            lines[i],
            sequences[i].len(),
            g.rules().len(),
            g.size(),
            learned.scores[i]
        );
    }
    let best: Vec<String> = learned
        .best
        .iter()
        .map(|&i| format!("line {}", lines[i]))
        .collect();
    eprintln!("kept the best {}: {}", best.len(), best.join(", "));
    for a in &learned.adaptations {
        match a {
            Adaptation::Modify {
                rule,
                to,
                source,
                score,
                ..
            } => eprintln!(
                "  modified R{} to `{}` (from line {}): eval {score:.3}",
                rule + 1,
                names(&symbols, to),
                lines[*source]
            ),
            Adaptation::Add {
                body,
                source,
                score,
            } => eprintln!(
                "  added `{}` (from line {}): eval {score:.3}",
                names(&symbols, body),
                lines[*source]
            ),
        }
    }
    let most = learned.final_coverage.iter().filter(|&&c| c >= 0.5).count();
    eprintln!(
        "grammar: {} rule(s), eval {:.3} of {m}; covers at least half of {most} of {m} sequences",
        learned.grammar.rules().len(),
        learned.score
    );
    eprintln!(
        "written: {} rule(s) some parse uses ({} unused dropped), {} start rule(s)",
        learned.grammar.rules().len() - block.dropped_rules,
        block.dropped_rules,
        block.starts
    );
    Ok(ExitCode::SUCCESS)
}

fn names(symbols: &Symbols, terms: &[Terminal]) -> String {
    let v: Vec<&str> = terms.iter().map(|&t| symbols.name(t)).collect();
    v.join(" ")
}

type Read = (Vec<Vec<Terminal>>, Vec<usize>, Vec<SequenceError>);

/// The sequences of `path`, the line of each, and every bad term.
fn read(path: &Path, symbols: &mut Symbols) -> anyhow::Result<Read> {
    let file = input::open(path, None)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), input::describe_read_error(&e)))?;
    let mut reader = LineReader::new(file, MAX_LINE);
    let mut buf = Vec::new();
    let (mut sequences, mut lines, mut errors) = (Vec::new(), Vec::new(), Vec::new());
    let mut line = 0usize;
    while let Some(kind) = reader
        .read_line(&mut buf)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), input::describe_read_error(&e)))?
    {
        line += 1;
        if let Line::TooLong(len) = kind {
            anyhow::bail!(
                "{}:{line}: line of {len} bytes, longer than the limit of {MAX_LINE}",
                path.display()
            );
        }
        let text = std::str::from_utf8(&buf)
            .with_context(|| format!("{}:{line}: not UTF-8 text", path.display()))?;
        match read_line(text, line, symbols) {
            Ok(Some(s)) => {
                sequences.push(s.terms);
                lines.push(line);
            }
            Ok(None) => {}
            Err(mut e) => errors.append(&mut e),
        }
    }
    Ok((sequences, lines, errors))
}

/// `--traces`: label every trace's steps and write one sequence a line.
fn run_traces(args: &SequenceArgs) -> anyhow::Result<ExitCode> {
    let (Some(from), Some(goal_of)) = (args.from.as_deref(), args.goal_of.as_deref()) else {
        anyhow::bail!("--traces needs --from P.trp, --use TRP,... and --goal-of TRP");
    };
    let inputs: Vec<(&str, &Path)> = args.traces.iter().map(|t| ("TRACE", t.as_path())).collect();
    output::refuse_same_file(&args.output, "-o", &inputs)?;
    let compilation = trp_compiler::compile_files(&[from.to_path_buf()]);
    eprint!(
        "{}",
        compilation.render(std::io::stderr().is_terminal(), MessageFormat::Human)
    );
    if compilation.has_errors() {
        return Ok(ExitCode::from(1));
    }
    let Some(program) = compilation.program else {
        anyhow::bail!("{}: the compiler produced no program", from.display());
    };
    let program = Arc::new(program);
    let find = |name: &str| {
        program.trp_by_name(name).ok_or_else(|| {
            let names: Vec<&str> = program.trps.iter().map(|t| t.name.as_str()).collect();
            anyhow::anyhow!(
                "{}: no TRP named `{name}` (the program has: {})",
                from.display(),
                names.join(", ")
            )
        })
    };
    let goal_id = find(goal_of)?;
    let has_goal = program
        .trp(goal_id)
        .and_then(|t| t.rules.first())
        .is_some_and(|r| r.kind == RuleKind::Goal);
    if !has_goal {
        anyhow::bail!("{}: TRP `{goal_of}` has no goal rule", from.display());
    }
    let mut goal_interp = Interpreter::new(Arc::clone(&program), goal_id)?;
    let goal_firing = Firing {
        trp: goal_id.0,
        rule: 0,
    };
    let mut interps = Vec::new();
    for name in &args.use_trps {
        interps.push((
            name.clone(),
            Interpreter::new(Arc::clone(&program), find(name)?)?,
        ));
    }
    let mut text = String::new();
    for path in &args.traces {
        let records = read_trace(path)?;
        let mut candidates: Vec<Candidate<'_>> = interps
            .iter_mut()
            .map(|(name, i)| Candidate {
                name: name.clone(),
                controller: i as &mut dyn Controller,
            })
            .collect();
        let mut goal = |s: &State| goal_interp.tick(s).chain.first() == Some(&goal_firing);
        let steps = records.iter().map(|r| (&r.state, r.action));
        let l = label(steps, &mut candidates, &mut goal, !args.no_collapse);
        let faults: u64 =
            interps.iter().map(|(_, i)| i.faults().0).sum::<u64>() + goal_interp.faults().0;
        if faults > 0 {
            anyhow::bail!(
                "{}: {faults} tick(s) of the TRPs faulted (the interpreter abandoned them)",
                path.display()
            );
        }
        let explained: Vec<String> = args
            .use_trps
            .iter()
            .zip(&l.explained)
            .map(|(n, c)| format!("{n} {c}"))
            .collect();
        eprintln!(
            "{}: {} steps: {}, goal {}, unexplained {}, ties {}; {} terms",
            path.display(),
            records.len(),
            explained.join(", "),
            l.goal,
            l.unexplained,
            l.ties,
            l.terms.len()
        );
        text.push_str(&format!("# {}\n", path.display()));
        text.push_str(&l.terms.join(" "));
        text.push('\n');
    }
    let mut out = Output::create(&args.output)?;
    out.write_all(text.as_bytes())?;
    out.commit()?;
    Ok(ExitCode::SUCCESS)
}

/// The records of a high-level trace; a bad record stops with its file, line and field.
fn read_trace(path: &Path) -> anyhow::Result<Vec<trp_runtime::trace::TraceRecord>> {
    let file = input::open(path, None)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), input::describe_read_error(&e)))?;
    let mut out = Vec::new();
    for item in TraceReader::new(file, path.display().to_string()) {
        let (_, record) = item.map_err(|e| anyhow::anyhow!("{e}"))?;
        out.push(record);
    }
    Ok(out)
}
