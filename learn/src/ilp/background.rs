//! Background knowledge: one call of a body literal on one state.
//!
//! Nav built-ins are called through `trp_runtime::nav` (the one implementation the interpreter
//! also calls). Concepts, TRP outputs and clause-defined predicates are evaluated by the
//! compiler's interpreter, not re-implemented: for each such body mode the program gets a probe
//! TRP with one rule per possible value (`go_fwd :- front_zone(S) = obstacle.` ...), and the
//! rule that fires on a state (the tick's chain names it) is the value. A predicate test gets a
//! probe with one rule.

use super::{ArgMode, BgRef, BodyMode, LearnError, RegType, Value};
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::{
    self, ActionTarget, CmpOp, Cond, Op, Operand, Program, Reg, Rule, RuleKind, Source, TrpId,
};
use trp_runtime::nav::{Builtin, NavValue};
use trp_runtime::{Action, Controller, LandmarkKind, State};

/// Every value of a finite type, in declaration order; `None` for numbers and structures.
pub fn finite_values(program: &Program, ty: RegType) -> Option<Vec<Value>> {
    match ty {
        RegType::Bool => Some(vec![Value::Bool(false), Value::Bool(true)]),
        RegType::Action => Some(Action::ALL.iter().map(|a| Value::Action(*a)).collect()),
        RegType::LandmarkKind => Some(LandmarkKind::ALL.iter().map(|k| Value::Kind(*k)).collect()),
        RegType::Enum(id) => {
            let e = program.enum_(id)?;
            Some(
                (0..e.variants.len() as u32)
                    .map(|k| Value::Enum(id, k))
                    .collect(),
            )
        }
        _ => None,
    }
}

/// How one body mode is evaluated.
#[derive(Debug, Clone)]
enum Eval {
    Builtin(Builtin),
    /// Probe TRP `probe`; rule `k` fires when the value is `values[k]` (a predicate test has
    /// one rule and no values).
    Probe {
        probe: TrpId,
        values: Vec<Value>,
    },
}

/// The evaluators of a problem's body modes, sharing one program with the probes added.
#[derive(Debug, Clone)]
pub struct Background {
    program: Arc<Program>,
    evals: Vec<Eval>,
}

/// Per-thread evaluation state: one interpreter per probe.
pub struct Ctx {
    interps: Vec<Option<Interpreter>>,
    pub faults: u64,
}

impl Background {
    pub fn new(program: &Program, modes: &[BodyMode]) -> Result<Self, LearnError> {
        let mut program = program.clone();
        let mut evals = Vec::with_capacity(modes.len());
        for m in modes {
            let unsupported = |message: &str| LearnError::UnsupportedMode {
                name: m.name.clone(),
                origin: m.origin.clone(),
                message: message.to_string(),
            };
            if let BgRef::Builtin(b) = m.bg {
                evals.push(Eval::Builtin(b));
                continue;
            }
            // Probes tick with the state as every argument, so only `+State` inputs.
            if m.args
                .iter()
                .any(|a| a.mode != ArgMode::Input || a.ty != RegType::State)
            {
                return Err(unsupported(
                    "the learner evaluates concepts, TRPs and predicates of the program only \
                     with `+State` arguments",
                ));
            }
            let n = m.args.len() as u32;
            let params: Vec<ir::Param> = (0..n)
                .map(|i| ir::Param {
                    name: format!("S{i}"),
                    ty: RegType::State,
                })
                .collect();
            let args: Vec<Operand> = (0..n).map(|i| Operand::Reg(Reg(i))).collect();
            let out = Reg(n);
            let (values, conds): (Vec<Value>, Vec<Cond>) = match m.bg {
                BgRef::Concept(_) | BgRef::Trp(_) => {
                    let Some(result) = m.result else {
                        return Err(unsupported("a concept or TRP has a result"));
                    };
                    let Some(values) = finite_values(&program, result.ty) else {
                        return Err(unsupported("the result's type has no finite set of values"));
                    };
                    let conds = values
                        .iter()
                        .map(|v| {
                            let eval = match m.bg {
                                BgRef::Concept(concept) => Op::EvalConcept {
                                    concept,
                                    args: args.clone(),
                                    out,
                                },
                                BgRef::Trp(trp) => Op::EvalTrp {
                                    trp,
                                    args: args.clone(),
                                    out,
                                },
                                _ => unreachable!("matched above"),
                            };
                            Cond {
                                ops: vec![
                                    eval,
                                    Op::Compare {
                                        lhs: Operand::Reg(out),
                                        op: CmpOp::Eq,
                                        rhs: Operand::Const(*v),
                                    },
                                ],
                            }
                        })
                        .collect();
                    (values, conds)
                }
                BgRef::Pred(pred) => {
                    if m.result.is_some() {
                        return Err(unsupported(
                            "predicates with outputs or results are not supported by the learner yet",
                        ));
                    }
                    let cond = Cond {
                        ops: vec![Op::CallPred {
                            pred,
                            inputs: args.clone(),
                            outputs: vec![],
                        }],
                    };
                    (vec![], vec![cond])
                }
                BgRef::Builtin(_) => unreachable!("handled above"),
            };
            // Registers: the state parameters, then the value read (none for a test).
            let regs: Vec<RegType> = std::iter::repeat_n(RegType::State, n as usize)
                .chain(m.result.map(|r| r.ty))
                .collect();
            let rules = conds
                .into_iter()
                .map(|cond| Rule {
                    kind: RuleKind::Action(ActionTarget::Primitive(Action::GoFwd)),
                    cond,
                    regs: regs.clone(),
                    source: Source::default(),
                })
                .collect();
            let probe = TrpId(program.trps.len() as u32);
            program.trps.push(ir::Trp {
                name: format!("__learn_probe_{}", m.name),
                params,
                num_regs: regs.len() as u32,
                rules,
                source: Source::default(),
            });
            evals.push(Eval::Probe { probe, values });
        }
        program.memoize();
        Ok(Background {
            program: Arc::new(program),
            evals,
        })
    }

    /// A fresh per-thread context.
    pub fn ctx(&self) -> Ctx {
        let interps = self
            .evals
            .iter()
            .map(|e| match e {
                Eval::Builtin(_) => None,
                Eval::Probe { probe, .. } => Interpreter::new(self.program.clone(), *probe).ok(),
            })
            .collect();
        Ctx { interps, faults: 0 }
    }

    /// The solutions of body mode `mode` on `state` with `inputs` (one value per `+`/`#`
    /// parameter, in order), at most `limit`: each pushes its outputs (the `-` parameters, then
    /// the result) onto `out`, `width` values per solution. Returns the number of solutions.
    pub fn call(
        &self,
        ctx: &mut Ctx,
        mode: usize,
        state: &State,
        inputs: &[Value],
        limit: usize,
        out: &mut Vec<Value>,
    ) -> usize {
        match self.evals.get(mode) {
            Some(Eval::Builtin(b)) => call_builtin(*b, state, inputs, limit, out),
            Some(Eval::Probe { probe, values }) => {
                let Some(Some(interp)) = ctx.interps.get_mut(mode) else {
                    return 0;
                };
                let decision = interp.tick(state);
                if interp.fault().is_some() {
                    ctx.faults += 1;
                    return 0;
                }
                if decision.no_rule {
                    return 0;
                }
                let Some(firing) = decision.chain.iter().find(|f| f.trp == probe.0) else {
                    return 0;
                };
                if values.is_empty() {
                    return usize::from(limit > 0);
                }
                match values.get(firing.rule as usize) {
                    Some(v) if limit > 0 => {
                        out.push(*v);
                        1
                    }
                    _ => 0,
                }
            }
            None => 0,
        }
    }
}

fn to_nav(v: Value) -> Option<NavValue> {
    Some(match v {
        Value::State => NavValue::State,
        Value::Num(x) => NavValue::Num(x),
        Value::Landmark(l) => NavValue::Landmark(l),
        Value::Kind(k) => NavValue::Kind(k),
        _ => return None,
    })
}

fn from_nav(v: NavValue) -> Value {
    match v {
        NavValue::State => Value::State,
        NavValue::Num(x) => Value::Num(x),
        NavValue::Landmark(l) => Value::Landmark(l),
        NavValue::Kind(k) => Value::Kind(k),
    }
}

/// Built-ins take at most this many inputs or outputs.
const MAX_NAV_ARGS: usize = 4;

fn call_builtin(
    b: Builtin,
    state: &State,
    inputs: &[Value],
    limit: usize,
    out: &mut Vec<Value>,
) -> usize {
    let mut nav_in = [NavValue::State; MAX_NAV_ARGS];
    if inputs.len() > MAX_NAV_ARGS {
        return 0;
    }
    for (slot, v) in nav_in.iter_mut().zip(inputs) {
        match to_nav(*v) {
            Some(n) => *slot = n,
            None => return 0,
        }
    }
    let width = b.signature().output_count();
    if width > MAX_NAV_ARGS {
        return 0;
    }
    let mut nav_out = [NavValue::State; MAX_NAV_ARGS];
    let mut found = 0;
    while found < limit {
        match b.call(state, &nav_in[..inputs.len()], found, &mut nav_out[..width]) {
            Ok(true) => {
                out.extend(nav_out[..width].iter().map(|v| from_nav(*v)));
                found += 1;
            }
            // A signature mismatch cannot come from a checked bias; treat it as no solution.
            Ok(false) | Err(_) => break,
        }
        if !b.is_generator() {
            break;
        }
    }
    found
}
