//! `trp demo`: the main job on embedded defaults, so a newcomer sees the whole tool work with
//! one command and no files of their own.
//!
//! 1. Check the paper's hand-written programs (embedded copies of `examples/nav/*.trp`).
//! 2. Tick `wander` and `goto` over an embedded high-level trace, printing each decision and
//!    the chain of rules that fired, and how often they agree with the recorded actions.

use anyhow::{bail, Context};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::Program;
use trp_compiler::{MemoryLoader, MessageFormat};
use trp_learn::trace::JsonlRecord;
use trp_runtime::trace::TraceRecord;
use trp_runtime::Controller;

#[derive(clap::Args)]
pub struct Args {}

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

/// A short hand-made high-level trace: a corridor, a box ahead, turns, then on to the goal.
const TRACE: &str = include_str!("../demo/trace.jsonl");

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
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
        "checked {} modules: {} errors, {} warnings",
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
    Ok(ExitCode::SUCCESS)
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
            "  t={:>4.1}s  {:<11} (demonstrated {:<11})  {}",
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
