//! From demonstrations of a complex task to a hierarchical TRP (Sec. VI of the paper): label
//! each step with the basic TRP that explains it ([`super::applicable`]), induce the FOSeq
//! grammar of the labelled sequences, and learn with the ILP learner ([`crate::ilp`]) when to
//! delegate to which basic TRP.
//!
//! The segmentation the ILP learner is given: every step the grammar's terminals explain is an
//! example whose class is the TRP of its terminal (the segment of the demonstration that TRP
//! was in charge of); goal steps are the goal rule's, and `unexplained(a)` steps are left out
//! of both the examples and the sequences (no TRP to delegate to). The background predicates are the bias's `body` entries, among
//! them the basic TRPs' outputs (`orient(S) = nil`, `wander(S) = go_fwd`), so the learned
//! rules read like the paper's goto: `wander :- orient(S) = nil.` The result is an ordinary
//! TRP: `goal ...` first, then rules whose actions are the basic TRPs, run reactively.

use super::applicable::{label, Candidate, Labelled};
use super::text::read_line;
use super::{learn, LearnOptions, Learned, Symbols, Terminal};
use crate::ilp::{self, Example, Problem};
use trp_runtime::{Action, State};

/// One demonstration: its name (for messages) and its steps.
pub struct Demo {
    pub name: String,
    pub steps: Vec<(State, Action)>,
}

/// The demonstrations labelled and segmented, the grammar, and the ILP examples.
pub struct Segmentation {
    /// Per demonstration, how its steps were explained.
    pub labelled: Vec<Labelled>,
    /// The collapsed sequences FOSeq read (one per demonstration with steps).
    pub sequences: Vec<Vec<Terminal>>,
    /// Their terms.
    pub symbols: Symbols,
    /// What FOSeq learned.
    pub foseq: Learned,
    /// `(state, candidate index)`: every explained, non-goal step.
    pub examples: Vec<(State, u32)>,
}

/// Label and segment `demos` with `candidates` (the basic TRPs the hierarchy may use, in the
/// order that breaks ties) and `goal` (the task's goal test), then run FOSeq.
pub fn segment(
    demos: &[Demo],
    candidates: &mut [Candidate<'_>],
    goal: &mut dyn FnMut(&State) -> bool,
    options: &LearnOptions,
) -> Segmentation {
    let mut labelled = Vec::new();
    let mut sequences = Vec::new();
    let mut symbols = Symbols::new();
    let mut examples = Vec::new();
    for demo in demos {
        // One term per step (not collapsed), so terms and states line up.
        let steps = demo.steps.iter().map(|(s, a)| (s, *a));
        let l = label(steps, candidates, goal, false);
        for ((state, _), term) in demo.steps.iter().zip(&l.terms) {
            let trp = term.split_once('(').map_or(term.as_str(), |(t, _)| t);
            if let Some(k) = candidates.iter().position(|c| c.name == trp) {
                examples.push((state.clone(), k as u32));
            }
        }
        // Unexplained steps delegate to nothing: FOSeq sees the TRPs' segments only.
        let mut collapsed: Vec<&str> = Vec::new();
        for t in l.terms.iter().filter(|t| !t.starts_with("unexplained(")) {
            if collapsed.last() != Some(&t.as_str()) {
                collapsed.push(t);
            }
        }
        // The terms are `name(action)` made above, so they always read back.
        if let Ok(Some(s)) = read_line(&collapsed.join(" "), 1, &mut symbols) {
            if !s.terms.is_empty() {
                sequences.push(s.terms);
            }
        }
        labelled.push(l);
    }
    let foseq = learn(&sequences, options);
    Segmentation {
        labelled,
        sequences,
        symbols,
        foseq,
        examples,
    }
}

/// The ILP problem of the hierarchy: `problem` (from the `learn` block: its modes and
/// settings) with one class per candidate TRP and the segmentation's examples.
/// `classes` are placeholders the learner only counts; [`rules`] names them.
pub fn problem(mut problem: Problem, candidates: usize, seg: &Segmentation) -> Problem {
    problem.target.classes = (0..candidates).map(|k| ilp::Value::Num(k as f64)).collect();
    problem.examples = seg
        .examples
        .iter()
        .map(|(state, class)| Example {
            state: state.clone(),
            class: *class,
        })
        .collect();
    problem
}

/// The hierarchical TRP's rules: `goal` (as given) first, then each learned rule delegating
/// to its class's TRP, its condition the learned body.
pub fn rules(
    goal: trp_grammar::ast::TrpRule,
    learned: &ilp::Learned,
    names: &[String],
    program: &trp_compiler::ir::Program,
) -> Result<Vec<trp_grammar::ast::TrpRule>, trp_grammar::build::BuildError> {
    let mut out = vec![goal];
    for r in &learned.rules {
        let name = names.get(r.class as usize).map_or("stop", String::as_str);
        let mut rule = trp_grammar::build::action(name, ilp::emit::rule_body(learned, r, program))?;
        rule.docs = vec![format!(
            "Covers {} segment steps no earlier rule took: {} delegated here, {} elsewhere.",
            r.pos + r.neg,
            r.pos,
            r.neg
        )];
        out.push(rule);
    }
    Ok(out)
}
