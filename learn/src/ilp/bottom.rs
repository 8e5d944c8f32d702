//! The literals the modes allow, and each state's facts.
//!
//! [`Instances::build`] unfolds the mode declarations from the head's `+State` variable: a body
//! mode whose `+` inputs all have variables of their types gives a literal instance, whose `-`
//! outputs are new variables; new variables feed further instances, up to `i` layers (Aleph's
//! i-depth). A `#` input of a finite type gives one instance per value; a `#` output is a
//! variable the rule compares with a constant chosen during search. Each instance's output
//! variable ranges over all its solutions (at most `recall`), so a generator such as
//! `landmark(S, L)` is one literal whose `L` is existential, as in the rule text.
//!
//! [`compute_facts`] evaluates every instance on every state once (in parallel), storing the
//! solutions; the search then never calls background knowledge again. A seed's bottom clause
//! (the saturation) is the set of instances with a solution in the seed ([`Facts::holds`]).

use super::background::{finite_values, Background};
use super::{ArgMode, BodyMode, Example, LearnError, Progress, RegType, Settings, Value};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Most literal instances a bias may unfold to.
pub const MAX_INSTANCES: usize = 4096;

/// Most input combinations and solutions kept for one instance on one state.
pub const MAX_ROWS: usize = 256;

/// A variable of the unfolded clause.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub ty: RegType,
    /// The instance binding it and the output position, or `None` for the head's state.
    pub producer: Option<(u32, u32)>,
    /// A `#` output: compared with a constant, never fed to inputs.
    pub constant: bool,
}

/// An input of an instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    Var(u32),
    Const(Value),
}

/// One literal instance: body mode `mode` with these inputs (one per `+`/`#` parameter, in
/// order) binding these output variables (the `-`/`#` outputs, in order).
#[derive(Debug, Clone, PartialEq)]
pub struct Inst {
    pub mode: u32,
    pub inputs: Vec<Input>,
    pub outputs: Vec<u32>,
    /// Number of `Input::Var` inputs: the leading values of each fact row.
    pub var_inputs: u32,
}

impl Inst {
    /// Values per fact row: the variable inputs, then the outputs.
    pub fn width(&self) -> usize {
        self.var_inputs as usize + self.outputs.len()
    }
}

/// The unfolded mode language.
#[derive(Debug, Clone, PartialEq)]
pub struct Instances {
    pub vars: Vec<Var>,
    pub insts: Vec<Inst>,
    /// Recall of each instance's mode (`usize::MAX` for all).
    pub recall: Vec<usize>,
}

/// The head's state variable.
pub const HEAD: u32 = 0;

impl Instances {
    /// Unfold `modes`; `program` gives the values of `#` inputs of its enums.
    pub fn build(
        modes: &[BodyMode],
        settings: &Settings,
        program: &trp_compiler::ir::Program,
    ) -> Result<Self, LearnError> {
        let mut vars = vec![Var {
            ty: RegType::State,
            producer: None,
            constant: false,
        }];
        let mut depth_of = vec![0usize];
        let mut insts: Vec<Inst> = Vec::new();
        let mut recall = Vec::new();
        for depth in 1..=settings.i.max(1) {
            let known = vars.len();
            for (mi, m) in modes.iter().enumerate() {
                // Candidate inputs per parameter: variables of its type, or the type's values.
                let mut choices: Vec<Vec<(Input, usize)>> = Vec::new();
                for a in m.args.iter().filter(|a| a.mode != ArgMode::Output) {
                    let c: Vec<(Input, usize)> = match a.mode {
                        ArgMode::Input => (0..known)
                            .filter(|&v| vars[v].ty == a.ty && !vars[v].constant)
                            .map(|v| (Input::Var(v as u32), depth_of[v]))
                            .collect(),
                        _ => match finite_values(program, a.ty) {
                            Some(vals) => vals.into_iter().map(|v| (Input::Const(v), 0)).collect(),
                            None => {
                                return Err(LearnError::UnsupportedMode {
                                    name: m.name.clone(),
                                    origin: m.origin.clone(),
                                    message: "a `#` argument needs a type with finitely many \
                                              values; for numbers use `-` and `compare`"
                                        .into(),
                                })
                            }
                        },
                    };
                    choices.push(c);
                }
                for combo in product(&choices) {
                    // New in this layer: at least one input from the previous layer (layer 1:
                    // the head), so no instance is made twice.
                    let deepest = combo
                        .iter()
                        .filter(|(i, _)| matches!(i, Input::Var(_)))
                        .map(|(_, d)| *d)
                        .max();
                    let new_here = match deepest {
                        Some(d) => d + 1 == depth,
                        None => depth == 1,
                    };
                    if !new_here {
                        continue;
                    }
                    if insts.len() >= MAX_INSTANCES {
                        return Err(LearnError::TooManyLiterals(MAX_INSTANCES));
                    }
                    let id = insts.len() as u32;
                    let inputs: Vec<Input> = combo.iter().map(|(i, _)| *i).collect();
                    let var_inputs =
                        inputs.iter().filter(|i| matches!(i, Input::Var(_))).count() as u32;
                    let mut outputs = Vec::new();
                    for (pos, o) in m.outputs().enumerate() {
                        outputs.push(vars.len() as u32);
                        vars.push(Var {
                            ty: o.ty,
                            producer: Some((id, pos as u32)),
                            constant: o.mode == ArgMode::Constant,
                        });
                        depth_of.push(depth);
                    }
                    insts.push(Inst {
                        mode: mi as u32,
                        inputs,
                        outputs,
                        var_inputs,
                    });
                    recall.push(m.recall.unwrap_or(usize::MAX));
                }
            }
        }
        Ok(Instances {
            vars,
            insts,
            recall,
        })
    }

    /// Every body mode must hold (have some instance with a solution) in some example.
    pub fn check_modes_hold(&self, modes: &[BodyMode], facts: &[Facts]) -> Result<(), LearnError> {
        let mut holds = vec![false; modes.len()];
        for f in facts {
            for (i, inst) in self.insts.iter().enumerate() {
                if f.holds(i) {
                    if let Some(h) = holds.get_mut(inst.mode as usize) {
                        *h = true;
                    }
                }
            }
            if holds.iter().all(|h| *h) {
                return Ok(());
            }
        }
        match holds.iter().position(|h| !*h) {
            Some(m) => Err(LearnError::ModeNeverHolds {
                name: modes[m].name.clone(),
                origin: modes[m].origin.clone(),
            }),
            None => Ok(()),
        }
    }
}

/// The cartesian product of the choices (one empty combination for no choices).
fn product<T: Copy>(choices: &[Vec<T>]) -> Vec<Vec<T>> {
    let mut out = vec![Vec::new()];
    for c in choices {
        let mut next = Vec::with_capacity(out.len() * c.len());
        for prefix in &out {
            for x in c {
                let mut p = prefix.clone();
                p.push(*x);
                next.push(p);
            }
        }
        out = next;
    }
    out
}

/// One state's solutions of every instance: rows of [`Inst::width`] values (the variable
/// inputs, then the outputs), instance after instance.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Facts {
    values: Vec<Value>,
    /// Per instance: first value index and number of rows.
    spans: Vec<(u32, u32)>,
}

impl Facts {
    /// The rows of instance `inst`, each `width` values.
    pub fn rows(&self, inst: usize, width: usize) -> impl Iterator<Item = &[Value]> + '_ {
        let (start, count) = self.spans.get(inst).copied().unwrap_or((0, 0));
        let start = start as usize;
        (0..count as usize).map(move |r| {
            self.values
                .get(start + r * width..start + (r + 1) * width)
                .unwrap_or(&[])
        })
    }

    /// Whether instance `inst` has a solution.
    pub fn holds(&self, inst: usize) -> bool {
        self.spans.get(inst).is_some_and(|s| s.1 > 0)
    }
}

/// Every state's facts, in example order, and the number of background calls the interpreter
/// abandoned.
pub fn compute_facts(
    bg: &Background,
    insts: &Instances,
    examples: &[Example],
    progress: &dyn Progress,
) -> (Vec<Facts>, u64) {
    let done = AtomicUsize::new(0);
    let total = examples.len();
    let step = (total / 100).max(1);
    let results: Vec<(Facts, u64)> = examples
        .par_iter()
        .map_init(
            || (bg.ctx(), Scratch::default()),
            |(ctx, scratch), ex| {
                let before = ctx.faults;
                let f = state_facts(bg, ctx, scratch, insts, &ex.state);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if n.is_multiple_of(step) || n == total {
                    progress.facts(n, total);
                }
                (f, ctx.faults - before)
            },
        )
        .collect();
    let faults = results.iter().map(|r| r.1).sum();
    (results.into_iter().map(|r| r.0).collect(), faults)
}

#[derive(Default)]
struct Scratch {
    /// Distinct values of each variable in this state.
    values: Vec<Vec<Value>>,
    inputs: Vec<Value>,
    out: Vec<Value>,
}

fn state_facts(
    bg: &Background,
    ctx: &mut super::background::Ctx,
    s: &mut Scratch,
    insts: &Instances,
    state: &trp_runtime::State,
) -> Facts {
    s.values.resize_with(insts.vars.len(), Vec::new);
    for v in &mut s.values {
        v.clear();
    }
    s.values[HEAD as usize].push(Value::State);
    let mut facts = Facts {
        values: Vec::new(),
        spans: Vec::with_capacity(insts.insts.len()),
    };
    for (ii, inst) in insts.insts.iter().enumerate() {
        let start = facts.values.len() as u32;
        let mut rows = 0u32;
        // Outputs are newer variables than inputs, so the value lists split cleanly.
        let first_out = inst
            .outputs
            .first()
            .map_or(s.values.len(), |o| *o as usize)
            .min(s.values.len());
        let (in_values, out_values) = s.values.split_at_mut(first_out);
        // Input combinations over the variables' distinct values.
        let var_choices: Vec<&[Value]> = inst
            .inputs
            .iter()
            .filter_map(|i| match i {
                Input::Var(v) => Some(in_values.get(*v as usize).map_or(&[][..], |x| x.as_slice())),
                Input::Const(_) => None,
            })
            .collect();
        let combos: usize = var_choices
            .iter()
            .map(|c| c.len())
            .try_fold(1usize, |a, b| a.checked_mul(b))
            .unwrap_or(usize::MAX)
            .min(MAX_ROWS);
        let recall = insts.recall[ii];
        let width_out = inst.outputs.len();
        'combos: for k in 0..combos {
            // Decode combination `k` (mixed radix) into the input values.
            let mut idx = k;
            let mut chosen: [usize; 8] = [0; 8];
            for (j, c) in var_choices.iter().enumerate().rev() {
                if j >= chosen.len() {
                    break 'combos;
                }
                chosen[j] = idx % c.len();
                idx /= c.len();
            }
            s.inputs.clear();
            let mut vj = 0;
            for i in &inst.inputs {
                match i {
                    Input::Var(_) => {
                        s.inputs.push(var_choices[vj][chosen[vj]]);
                        vj += 1;
                    }
                    Input::Const(c) => s.inputs.push(*c),
                }
            }
            s.out.clear();
            let limit = recall.min(MAX_ROWS - rows as usize);
            let n = bg.call(ctx, inst.mode as usize, state, &s.inputs, limit, &mut s.out);
            for sol in 0..n {
                for (i, v) in inst.inputs.iter().zip(&s.inputs) {
                    if matches!(i, Input::Var(_)) {
                        facts.values.push(*v);
                    }
                }
                let outs = s
                    .out
                    .get(sol * width_out..(sol + 1) * width_out)
                    .unwrap_or(&[]);
                facts.values.extend_from_slice(outs);
                for (o, v) in inst.outputs.iter().zip(outs) {
                    if let Some(vals) = out_values.get_mut(*o as usize - first_out) {
                        if !vals.contains(v) {
                            vals.push(*v);
                        }
                    }
                }
                rows += 1;
            }
            if rows as usize >= MAX_ROWS {
                break;
            }
        }
        facts.spans.push((start, rows));
    }
    facts
}
