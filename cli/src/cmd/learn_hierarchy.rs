//! `trp learn PROGRAM.trp --target goto --examples DEMO...` for a hierarchy: the `learn`
//! block's target starts with a `goal` rule and its `body` entries name basic TRPs (the TRPs
//! it may use, `body orient(+State) -> #Action;`). Each example file (a high-level trace) is
//! one demonstration of the task; `trp_learn::foseq::hierarchy` labels, segments and induces
//! the grammar, the ILP learner learns when to delegate to which TRP, and the program is
//! written with the TRP's rules replaced and the induced grammar stored beside it as a
//! `grammar` block of the same name.

use super::learn::{fail, Bar, Learn, LEARNED_MARK};
use crate::output::{self, Output};
use std::io::Write as _;
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::{FileLoader, FsLoader, MessageFormat};
use trp_grammar::ast::{ItemKind, Module, TrpRule, TrpRuleKind};
use trp_learn::foseq::applicable::Candidate;
use trp_learn::foseq::hierarchy::{self, Demo};
use trp_learn::foseq::text::grammar_block;
use trp_learn::foseq::LearnOptions;
use trp_learn::ilp::{self, BgRef, Problem};
use trp_runtime::{Controller, Firing, State};

/// A hierarchy to learn: the goal rule and the TRPs it may use.
pub(crate) struct Hierarchy {
    goal: TrpRule,
    uses: Vec<String>,
}

/// A hierarchy when the target TRP's first rule is `goal` and the bias names TRPs in `body`.
pub(crate) fn detect(module: &Module, problem: &Problem) -> Option<Hierarchy> {
    let goal = module.items.iter().find_map(|i| match &i.kind {
        ItemKind::Trp(t) if t.name.name == problem.target.name => t
            .rules
            .first()
            .filter(|r| matches!(r.kind, TrpRuleKind::Goal { .. }))
            .cloned(),
        _ => None,
    })?;
    let mut uses: Vec<String> = Vec::new();
    for m in &problem.modes {
        if let BgRef::Trp(t) = m.bg {
            if let Some(trp) = problem.program.trp(t) {
                if !uses.contains(&trp.name) {
                    uses.push(trp.name.clone());
                }
            }
        }
    }
    (!uses.is_empty()).then_some(Hierarchy { goal, uses })
}

pub(crate) fn run(
    args: &Learn,
    file: &str,
    module: &Module,
    problem: Problem,
    h: Hierarchy,
) -> anyhow::Result<ExitCode> {
    let mut demos = Vec::new();
    for path in &args.examples {
        let name = path.display().to_string();
        let reader = trp_learn::trace::read_trace(path).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut steps = Vec::new();
        for item in reader {
            match item {
                Ok((_, r)) => steps.push((r.state, r.action)),
                Err(e) => return fail(e),
            }
        }
        demos.push(Demo { name, steps });
    }
    let learned = match learn(file, module, problem, &h, &demos, &FsLoader, true) {
        Ok(l) => l,
        Err(Refused::Input(message)) => return fail(message),
        Err(Refused::Bug(message)) => anyhow::bail!(message),
    };
    for line in &learned.summary {
        eprintln!("{line}");
    }
    match &args.output {
        Some(path) => {
            let mut out = Output::create(path)?;
            out.write_all(learned.text.as_bytes())?;
            out.commit()?;
        }
        None => output::print(&learned.text)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// A learned hierarchy: the program's text and the summary (one line each).
pub(crate) struct Learned {
    pub(crate) text: String,
    pub(crate) summary: Vec<String>,
}

/// Why [`learn`] gave up.
pub(crate) enum Refused {
    /// Bad input (a message naming the file).
    Input(String),
    /// The learned program does not check: a bug of `trp learn` (the diagnostics are printed).
    Bug(String),
}

/// Learn the hierarchy `h` of `file` (its checked tree `module`, its bias `problem`) from
/// `demos`; the output is checked with `loader` (the program's `use`s resolve through it).
/// `bar_wanted` shows a progress bar for large problems.
pub(crate) fn learn(
    file: &str,
    module: &Module,
    problem: Problem,
    h: &Hierarchy,
    demos: &[Demo],
    loader: &dyn FileLoader,
    bar_wanted: bool,
) -> Result<Learned, Refused> {
    let input = |m: String| Refused::Input(m);
    let program = Arc::clone(&problem.program);
    let target = problem.target.name.clone();
    let Some(target_id) = program.trp_by_name(&target) else {
        return Err(input(format!("{file}: `{target}` is not a TRP")));
    };
    let mut interps = Vec::new();
    for name in &h.uses {
        let Some(id) = program.trp_by_name(name) else {
            return Err(input(format!("{file}: no TRP `{name}`")));
        };
        let interp = Interpreter::new(Arc::clone(&program), id)
            .map_err(|e| input(format!("{file}: `{name}`: {e}")))?;
        interps.push((name.clone(), interp));
    }
    let mut goal_interp = Interpreter::new(Arc::clone(&program), target_id)
        .map_err(|e| input(format!("{file}: `{target}`: {e}")))?;
    let goal_firing = Firing {
        trp: target_id.0,
        rule: 0,
    };
    let mut goal = |s: &State| goal_interp.tick(s).chain.first() == Some(&goal_firing);
    let mut candidates: Vec<Candidate<'_>> = interps
        .iter_mut()
        .map(|(name, i)| Candidate {
            name: name.clone(),
            controller: i as &mut dyn Controller,
        })
        .collect();
    let seg = hierarchy::segment(demos, &mut candidates, &mut goal, &LearnOptions::default());
    drop(candidates);
    let faults: u64 = interps.iter().map(|(_, i)| i.faults().0).sum::<u64>();
    if faults > 0 {
        return Err(input(format!(
            "{faults} tick(s) of the basic TRPs faulted while labelling the demonstrations"
        )));
    }
    let problem = hierarchy::problem(problem, h.uses.len(), &seg);

    let bar = indicatif::ProgressBar::new(problem.examples.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} states {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if !bar_wanted || problem.examples.len() < 20_000 {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let learned = match ilp::learn_with(&problem, &Bar(bar.clone())) {
        Ok(l) => l,
        Err(e) => {
            bar.finish_and_clear();
            return Err(input(format!("{file}: cannot learn `{target}`: {e}")));
        }
    };
    bar.finish_and_clear();

    let rules = hierarchy::rules(h.goal.clone(), &learned, &h.uses, &program)
        .map_err(|e| Refused::Bug(format!("a learned rule cannot be written: {e}")))?;
    let block = match grammar_block(&target, &seg.foseq.grammar, &seg.sequences, &seg.symbols) {
        Ok(b) => b,
        Err(e) => {
            return Err(Refused::Bug(format!(
                "the induced grammar cannot be written: {e}"
            )))
        }
    };
    let mut out_module = module.clone();
    let mut docs = vec![
        format!(
            "{LEARNED_MARK}{} demonstration(s) of `{target}`:",
            demos.len()
        ),
        format!(
            "{} steps delegated to {}, segmented by the grammar `{target}` below.",
            learned.examples,
            h.uses.join(", ")
        ),
        format!(
            "Training first-match accuracy of the delegation {:.4} ({} of {}).",
            learned.accuracy(),
            learned.correct,
            learned.examples
        ),
    ];
    let mut replaced = false;
    for item in &mut out_module.items {
        if let ItemKind::Trp(t) = &mut item.kind {
            if t.name.name == target {
                t.rules = rules.clone();
                let mut kept: Vec<String> = item
                    .docs
                    .iter()
                    .take_while(|l| !l.starts_with(LEARNED_MARK))
                    .cloned()
                    .collect();
                while kept.last().is_some_and(|l| l.trim().is_empty()) {
                    kept.pop();
                }
                if !kept.is_empty() {
                    kept.push(String::new());
                }
                kept.append(&mut docs);
                item.docs = std::mem::take(&mut kept);
                replaced = true;
            }
        }
    }
    if !replaced {
        return Err(input(format!(
            "{file}: `{target}` is not a TRP of this file"
        )));
    }
    // The grammar replaces one of the same name, or goes last.
    let mut grammar_item = Some(block.item);
    for item in &mut out_module.items {
        if matches!(&item.kind, ItemKind::Grammar(g) if g.name.name == target) {
            if let Some(g) = grammar_item.take() {
                item.kind = g.kind;
            }
        }
    }
    if let Some(g) = grammar_item {
        out_module.items.push(g);
    }
    let out_text = trp_grammar::print(&out_module);
    let check = trp_compiler::compile_source_with(file, &out_text, loader);
    if check.has_errors() {
        eprint!("{}", check.render(false, MessageFormat::Human));
        return Err(Refused::Bug(
            "the learned hierarchy does not check (a bug in trp learn)".into(),
        ));
    }

    // Summary: labelling, grammar sizes and scores, the delegation rules.
    let m = seg.sequences.len();
    let mut summary = Vec::new();
    for (d, l) in demos.iter().zip(&seg.labelled) {
        let explained: Vec<String> = h
            .uses
            .iter()
            .zip(&l.explained)
            .map(|(n, c)| format!("{n} {c}"))
            .collect();
        summary.push(format!(
            "{}: {} steps: {}, goal {}, unexplained {}, ties {}",
            d.name,
            d.steps.len(),
            explained.join(", "),
            l.goal,
            l.unexplained,
            l.ties
        ));
    }
    for (i, g) in seg.foseq.grammars.iter().enumerate() {
        summary.push(format!(
            "  sequence {}: {} terms, {} rule(s), size {}, eval {:.3} of {m}",
            i + 1,
            seg.sequences[i].len(),
            g.rules().len(),
            g.size(),
            seg.foseq.scores[i]
        ));
    }
    summary.push(format!(
        "grammar `{target}`: {} rule(s), {} start rule(s), eval {:.3} of {m}, {} adaptation(s)",
        seg.foseq.grammar.rules().len() - block.dropped_rules,
        block.starts,
        seg.foseq.score,
        seg.foseq.adaptations.len()
    ));
    summary.push(format!(
        "learned `{target}` from {} steps: {} rule(s) after the goal, training first-match accuracy {:.4}",
        learned.examples,
        learned.rules.len(),
        learned.accuracy()
    ));
    Ok(Learned {
        text: out_text,
        summary,
    })
}
