//! Applicable TRPs: a demonstration of a complex task (a high-level trace of states and the
//! demonstrated actions) becomes a sequence of terms `trp(action)`, naming for each step a
//! basic TRP that gives the demonstrated action in that state, as FOSeq's input.
//!
//! Rules, in order, for one step with state `s` and demonstrated action `a`:
//!
//! 1. if the task's goal holds in `s` (the `goal` test), the term is `in_goal(nil)`;
//! 2. else every candidate TRP is ticked on `s`; those whose action is `a` *explain* the step.
//!    Among several (a tie): the one whose own rule chose `a` (the shortest chain of firings,
//!    so `wander(go_fwd)` rather than `orient(go_fwd)` when orient only delegated to wander),
//!    then the one that explained the previous step (a demonstrator keeps doing what it was
//!    doing), then the first in the candidates' order;
//! 3. a step no candidate explains becomes `unexplained(a)`: kept rather than dropped, so the
//!    sequence does not join steps that were apart, and counted in [`Labelled`].
//!
//! Runs of the same term are collapsed to one when `collapse` is set (the default): a TRP
//! acts for many ticks, and the grammar is about which TRP follows which (the paper's
//! sequence alternates terms), not about how long each one ran; without collapsing, a run of
//! `n` ticks becomes `log n` nested rules that say only "this repeated".

use trp_runtime::{Action, Controller, State};

/// A basic TRP to try on every step, under the name it has in the terms.
pub struct Candidate<'a> {
    /// The TRP's name, e.g. `orient`.
    pub name: String,
    /// The TRP, ready to tick.
    pub controller: &'a mut dyn Controller,
}

/// The sequence of one demonstration and how its steps were explained.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Labelled {
    /// The terms, e.g. `orient(turn_left)`.
    pub terms: Vec<String>,
    /// Steps explained by each candidate (in the candidates' order).
    pub explained: Vec<usize>,
    /// Steps where more than one candidate gave the action.
    pub ties: usize,
    /// Steps no candidate explained.
    pub unexplained: usize,
    /// Steps where the goal held.
    pub goal: usize,
}

/// Label each `(state, demonstrated action)` step (see the module docs).
pub fn label<'s>(
    steps: impl IntoIterator<Item = (&'s State, Action)>,
    candidates: &mut [Candidate<'_>],
    goal: &mut dyn FnMut(&State) -> bool,
    collapse: bool,
) -> Labelled {
    let mut out = Labelled {
        explained: vec![0; candidates.len()],
        ..Labelled::default()
    };
    for c in candidates.iter_mut() {
        c.controller.reset();
    }
    let mut previous: Option<usize> = None;
    for (state, action) in steps {
        let term = if goal(state) {
            out.goal += 1;
            previous = None;
            "in_goal(nil)".to_owned()
        } else {
            // (chain length, not the previous one, order) of each candidate agreeing.
            let mut best: Option<((usize, bool, usize), usize)> = None;
            let mut agreeing = 0;
            for (k, c) in candidates.iter_mut().enumerate() {
                let d = c.controller.tick(state);
                if d.no_rule || d.action != action {
                    continue;
                }
                agreeing += 1;
                let key = (d.chain.len(), previous != Some(k), k);
                if best.is_none_or(|(b, _)| key < b) {
                    best = Some((key, k));
                }
            }
            if agreeing > 1 {
                out.ties += 1;
            }
            match best {
                Some((_, k)) => {
                    out.explained[k] += 1;
                    previous = Some(k);
                    format!("{}({})", candidates[k].name, action.name())
                }
                None => {
                    out.unexplained += 1;
                    previous = None;
                    format!("unexplained({})", action.name())
                }
            }
        };
        if !(collapse && out.terms.last() == Some(&term)) {
            out.terms.push(term);
        }
    }
    out
}
