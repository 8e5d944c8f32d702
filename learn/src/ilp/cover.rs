//! Ordered sequential covering: the rule list, each rule searched against the examples the
//! rules before it leave, and the default rule last.
//!
//! Each step searches the best rule of every class with enough remaining positives (seeded by
//! the class's first remaining example) and scores each candidate by the first-match accuracy
//! the list would have if it ended there: the rule's positives plus the remaining examples'
//! majority, which the default would take. Stopping (the default alone) is a candidate too.
//! Lists that label the same examples apart from noise are equally good, so, as in CART's
//! one-standard-error rule, every candidate within one binomial standard error of the best
//! counts as tied and the tie goes to the simplest: stopping, then fewer literals, then the
//! candidate leaving the larger majority to the default (rules name the exceptions), then the
//! better score, then the class declared first.
//!
//! A concept's default is fixed before the search: the value most examples take, and rules are
//! searched for the other values only (Aleph learns a concept the same way: clauses for the
//! positive class, the closed world for the rest). A rule for the common value would be an
//! existential claim true almost everywhere, "some landmark is far away: the zone is free",
//! which fits the training states and says nothing about the thing ahead.

use super::bottom::{Facts, Instances};
use super::search::{CLit, Found, Space};
use super::{
    ArgMode, ArgTerm, BodyLit, LearnError, Learned, LearnedRule, Problem, Progress, TargetKind,
};
use fixedbitset::FixedBitSet;

/// Most rules a list may have before the default.
pub const MAX_RULES: usize = 256;

struct Candidate {
    class: u32,
    found: Option<Found>,
    /// First-match accuracy (count) of the list ending after this candidate.
    correct: usize,
    /// The remaining examples' majority after it: what the default would take.
    default_count: usize,
}

pub fn cover(
    problem: &Problem,
    insts: &Instances,
    facts: &[Facts],
    progress: &dyn Progress,
) -> Result<Learned, LearnError> {
    let n = problem.examples.len();
    let classes = problem.target.classes.len();
    let mut pos = vec![FixedBitSet::with_capacity(n); classes];
    for (i, ex) in problem.examples.iter().enumerate() {
        if let Some(p) = pos.get_mut(ex.class as usize) {
            p.insert(i);
        }
    }
    let minpos = problem.settings.minpos.max(1);
    if pos.iter().all(|p| p.count_ones(..) < minpos) {
        return Err(LearnError::NoPositives {
            target: problem.target.name.clone(),
            minpos,
        });
    }
    let space = Space::new(insts, facts, &problem.settings, &problem.compare);
    let majority = |set: &FixedBitSet| -> (u32, usize) {
        let mut best = (0u32, 0usize);
        for (c, p) in pos.iter().enumerate() {
            let k = set.intersection_count(p);
            if k > best.1 {
                best = (c as u32, k);
            }
        }
        best
    };
    let mut remaining = FixedBitSet::with_capacity(n);
    remaining.insert_range(..);
    // A concept's default value, fixed up front (see the module doc); a TRP's is whatever the
    // rules leave.
    let fixed = (problem.target.kind == TargetKind::Concept).then(|| majority(&remaining).0);
    let default_of = |set: &FixedBitSet| -> (u32, usize) {
        match fixed.and_then(|c| pos.get(c as usize).map(|p| (c, p))) {
            Some((c, p)) => (c, set.intersection_count(p)),
            None => majority(set),
        }
    };
    let mut rules: Vec<LearnedRule> = Vec::new();
    let mut clauses: Vec<Vec<CLit>> = Vec::new();
    let mut correct = 0usize;
    while rules.len() < MAX_RULES && remaining.count_ones(..) > 0 {
        space.new_step();
        let left = remaining.count_ones(..);
        let (_, stay) = default_of(&remaining);
        let mut cands = vec![Candidate {
            class: u32::MAX,
            found: None,
            correct: stay,
            default_count: stay,
        }];
        for (c, p) in pos.iter().enumerate() {
            if fixed == Some(c as u32) {
                continue;
            }
            let mut mine = remaining.clone();
            mine.intersect_with(p);
            if mine.count_ones(..) < minpos {
                continue;
            }
            let Some(seed) = mine.ones().next() else {
                continue;
            };
            if let Some(f) = space.best_rule(&remaining, p, seed) {
                let mut rest = remaining.clone();
                rest.difference_with(&f.covered);
                let (_, d) = default_of(&rest);
                cands.push(Candidate {
                    class: c as u32,
                    correct: f.p + d,
                    default_count: d,
                    found: Some(f),
                });
            }
        }
        let top = cands.iter().map(|c| c.correct).max().unwrap_or(0);
        let a = top as f64 / left as f64;
        let se = (left as f64 * a * (1.0 - a)).sqrt();
        let tied = |c: &Candidate| (top - c.correct) as f64 <= se;
        let pick = cands.iter().filter(|c| tied(c)).min_by(|x, y| {
            let lx = x.found.as_ref().map_or(0, |f| f.clause.len() + 1);
            let ly = y.found.as_ref().map_or(0, |f| f.clause.len() + 1);
            let sx = x.found.as_ref().map_or(f64::INFINITY, |f| f.score);
            let sy = y.found.as_ref().map_or(f64::INFINITY, |f| f.score);
            lx.cmp(&ly)
                .then(y.default_count.cmp(&x.default_count))
                .then(sy.total_cmp(&sx))
                .then(x.class.cmp(&y.class))
        });
        let Some(Candidate {
            class,
            found: Some(f),
            ..
        }) = pick
        else {
            break;
        };
        correct += f.p;
        remaining.difference_with(&f.covered);
        rules.push(LearnedRule {
            class: *class,
            body: to_body(problem, insts, &f.clause),
            pos: f.p,
            neg: f.n,
        });
        clauses.push(f.clause.clone());
        progress.rule(rules.len() - 1);
    }
    // The default: a concept's fixed value, else the majority of what no rule took (of
    // everything when nothing is left).
    let (default, dp) = if remaining.count_ones(..) > 0 {
        default_of(&remaining)
    } else {
        let mut all = FixedBitSet::with_capacity(n);
        all.insert_range(..);
        (default_of(&all).0, 0)
    };
    correct += dp;
    rules.push(LearnedRule {
        class: default,
        body: Vec::new(),
        pos: dp,
        neg: remaining.count_ones(..) - dp,
    });
    clauses.push(Vec::new());
    Ok(Learned {
        target: problem.target.clone(),
        modes: problem.modes.clone(),
        rules,
        clauses,
        examples: n,
        correct,
        faults: 0,
    })
}

/// A searched clause as printable literals: variables renumbered in binding order, outputs
/// nothing reads left anonymous.
fn to_body(problem: &Problem, insts: &Instances, clause: &[CLit]) -> Vec<BodyLit> {
    let mut local: Vec<Option<u32>> = vec![None; insts.vars.len()];
    let mut next = 0u32;
    // Variables read later: inputs of later calls and compared variables.
    let read_after = |at: usize, v: u32| {
        clause[at + 1..].iter().any(|l| match l {
            CLit::Cmp { var, .. } => *var == v,
            CLit::Call { inst, .. } => insts.insts.get(*inst as usize).is_some_and(|i| {
                i.inputs
                    .iter()
                    .any(|x| matches!(x, super::bottom::Input::Var(w) if *w == v))
            }),
        })
    };
    let mut out = Vec::new();
    for (at, lit) in clause.iter().enumerate() {
        match lit {
            CLit::Cmp { var, le, c } => {
                let ty = insts.vars[*var as usize].ty;
                out.push(BodyLit::Cmp {
                    var: local[*var as usize].unwrap_or(0),
                    ty,
                    le: *le,
                    value: *c,
                });
            }
            CLit::Call { inst, consts } => {
                let Some(i) = insts.insts.get(*inst as usize) else {
                    continue;
                };
                let Some(mode) = problem.modes.get(i.mode as usize) else {
                    continue;
                };
                // Inputs read variables bound by earlier literals; take their terms first.
                let input_terms: Vec<ArgTerm> = i
                    .inputs
                    .iter()
                    .map(|x| match x {
                        super::bottom::Input::Var(v) if *v == super::bottom::HEAD => ArgTerm::Head,
                        super::bottom::Input::Var(v) => match local[*v as usize] {
                            Some(id) => ArgTerm::Var(id, insts.vars[*v as usize].ty),
                            None => ArgTerm::Unused,
                        },
                        super::bottom::Input::Const(c) => ArgTerm::Const(*c),
                    })
                    .collect();
                let mut inputs = input_terms.into_iter();
                let mut outputs = i.outputs.iter().enumerate();
                let mut term_of_output = |k: usize, v: u32| -> ArgTerm {
                    if let Some((_, value)) = consts.iter().find(|(p, _)| *p as usize == k) {
                        return ArgTerm::Const(*value);
                    }
                    if read_after(at, v) {
                        let id = next;
                        next += 1;
                        local[v as usize] = Some(id);
                        ArgTerm::Var(id, insts.vars[v as usize].ty)
                    } else {
                        ArgTerm::Unused
                    }
                };
                let mut args = Vec::new();
                for a in &mode.args {
                    if a.mode == ArgMode::Output {
                        match outputs.next() {
                            Some((k, v)) => args.push(term_of_output(k, *v)),
                            None => args.push(ArgTerm::Unused),
                        }
                    } else {
                        args.push(inputs.next().unwrap_or(ArgTerm::Unused));
                    }
                }
                let result = mode
                    .result
                    .and_then(|_| outputs.next())
                    .map(|(k, v)| term_of_output(k, *v));
                out.push(BodyLit::Call {
                    mode: i.mode as usize,
                    args,
                    result,
                });
            }
        }
    }
    out
}
