//! One traversal of the IR, for every consumer that reads it: [`walk`] visits each body (TRP
//! rule, concept rule, predicate clause) and, within it, each op in evaluation order, `not`
//! blocks bracketed; [`Op::reads`] and [`Op::writes`] say what any op reads and binds, and
//! [`Program::op_types`] the static types it reads and writes. The register typing check
//! ([`Program::check_types`]) and the listing ([`std::fmt::Display`] for [`Program`]) are built
//! on it, as a code generator is meant to be: a new op is one arm in each of these functions,
//! and nothing else matches on ops to find their operands.

use super::*;
use trp_runtime::nav::{NavMode, NavType};

/// Which body is being visited, with its frame.
#[derive(Debug, Clone, Copy)]
pub enum Body<'p> {
    /// Rule `index` of TRP `trp`.
    TrpRule {
        trp: TrpId,
        def: &'p Trp,
        index: usize,
        rule: &'p Rule,
    },
    /// Rule `index` of concept `concept`.
    ConceptRule {
        concept: ConceptId,
        def: &'p Concept,
        index: usize,
        rule: &'p ConceptRule,
    },
    /// Clause `index` of predicate `pred`.
    Clause {
        pred: PredId,
        def: &'p Pred,
        index: usize,
        clause: &'p PredClause,
    },
}

impl<'p> Body<'p> {
    pub fn cond(&self) -> &'p Cond {
        match self {
            Body::TrpRule { rule, .. } => &rule.cond,
            Body::ConceptRule { rule, .. } => &rule.cond,
            Body::Clause { clause, .. } => &clause.body,
        }
    }

    /// The static type of each register the body uses.
    pub fn regs(&self) -> &'p [RegType] {
        match self {
            Body::TrpRule { rule, .. } => &rule.regs,
            Body::ConceptRule { rule, .. } => &rule.regs,
            Body::Clause { clause, .. } => &clause.regs,
        }
    }

    /// Registers in the frame the body runs in (shared by a TRP's or concept's rules).
    pub fn frame_size(&self) -> u32 {
        match self {
            Body::TrpRule { def, .. } => def.num_regs,
            Body::ConceptRule { def, .. } => def.num_regs,
            Body::Clause { clause, .. } => clause.num_regs,
        }
    }

    /// Registers bound before the first op: the parameters, or a clause's input registers.
    pub fn bound_on_entry(&self) -> Vec<Reg> {
        let params = |n: usize| (0..n as u32).map(Reg).collect();
        match self {
            Body::TrpRule { def, .. } => params(def.params.len()),
            Body::ConceptRule { def, .. } => params(def.params.len()),
            Body::Clause { clause, .. } => clause.inputs.clone(),
        }
    }

    /// Operands read after the condition holds: a delegation's arguments, a concept's value,
    /// a clause's outputs.
    pub fn reads_after(&self) -> &'p [Operand] {
        match self {
            Body::TrpRule { rule, .. } => match &rule.kind {
                RuleKind::Action(ActionTarget::Trp { args, .. }) => args,
                _ => &[],
            },
            Body::ConceptRule { rule, .. } => std::slice::from_ref(&rule.value),
            Body::Clause { clause, .. } => &clause.outputs,
        }
    }

    /// `trp wander, rule 1`: where, for messages.
    pub fn place(&self) -> String {
        match self {
            Body::TrpRule { def, index, .. } => format!("trp {}, rule {index}", def.name),
            Body::ConceptRule { def, index, .. } => format!("concept {}, rule {index}", def.name),
            Body::Clause { def, index, .. } => format!("pred {}, clause {index}", def.name),
        }
    }
}

/// A definition, before its bodies are visited.
#[derive(Debug, Clone, Copy)]
pub enum Def<'p> {
    Concept(ConceptId, &'p Concept),
    Pred(PredId, &'p Pred),
    Trp(TrpId, &'p Trp),
}

/// What [`walk`] calls. Every method has an empty default.
pub trait Visitor {
    /// A definition begins (its bodies follow; it may have none).
    fn enter_def(&mut self, _def: Def<'_>) {}
    /// A body begins.
    fn enter_body(&mut self, _body: &Body<'_>) {}
    /// Op number `index` of the current condition (numbered within its `not` block).
    fn op(&mut self, _body: &Body<'_>, _index: usize, _op: &Op) {}
    /// After [`Visitor::op`] for an [`Op::Not`]: its inner ops follow, then `leave_not`.
    fn enter_not(&mut self) {}
    fn leave_not(&mut self) {}
    /// A body ends (after its last op).
    fn leave_body(&mut self, _body: &Body<'_>) {}
}

/// Visit every body of `program`: concepts, predicates, then TRPs, each in index order.
pub fn walk(program: &Program, v: &mut impl Visitor) {
    for (i, def) in program.concepts.iter().enumerate() {
        v.enter_def(Def::Concept(ConceptId(i as u32), def));
        for (index, rule) in def.rules.iter().enumerate() {
            let concept = ConceptId(i as u32);
            body(
                &Body::ConceptRule {
                    concept,
                    def,
                    index,
                    rule,
                },
                v,
            );
        }
    }
    for (i, def) in program.preds.iter().enumerate() {
        v.enter_def(Def::Pred(PredId(i as u32), def));
        for (index, clause) in def.clauses.iter().enumerate() {
            let pred = PredId(i as u32);
            body(
                &Body::Clause {
                    pred,
                    def,
                    index,
                    clause,
                },
                v,
            );
        }
    }
    for (i, def) in program.trps.iter().enumerate() {
        v.enter_def(Def::Trp(TrpId(i as u32), def));
        for (index, rule) in def.rules.iter().enumerate() {
            let trp = TrpId(i as u32);
            body(
                &Body::TrpRule {
                    trp,
                    def,
                    index,
                    rule,
                },
                v,
            );
        }
    }
}

/// Visit one body.
pub fn body(b: &Body<'_>, v: &mut impl Visitor) {
    v.enter_body(b);
    cond(b, b.cond(), v);
    v.leave_body(b);
}

fn cond(b: &Body<'_>, c: &Cond, v: &mut impl Visitor) {
    for (index, op) in c.ops.iter().enumerate() {
        v.op(b, index, op);
        if let Op::Not(inner) = op {
            v.enter_not();
            cond(b, inner, v);
            v.leave_not();
        }
    }
}

impl Op {
    /// The operands the op reads itself, in order (not those inside a `not`).
    pub fn reads(&self) -> impl Iterator<Item = &Operand> + '_ {
        let (list, a, b): (&[Operand], Option<&Operand>, Option<&Operand>) = match self {
            Op::CallBuiltin { inputs, .. } | Op::CallPred { inputs, .. } => (inputs, None, None),
            Op::EvalConcept { args, .. } | Op::EvalTrp { args, .. } => (args, None, None),
            Op::ForEachLandmark { state, .. } => (&[], Some(state), None),
            Op::Compare { lhs, rhs, .. } => (&[], Some(lhs), Some(rhs)),
            Op::Move { src, .. } => (&[], Some(src), None),
            Op::Not(_) | Op::Memo { .. } => (&[], None, None),
        };
        list.iter().chain(a).chain(b)
    }

    /// The registers the op binds, in order.
    pub fn writes(&self) -> &[Reg] {
        match self {
            Op::CallBuiltin { outputs, .. }
            | Op::CallPred { outputs, .. }
            | Op::Memo { outputs, .. } => outputs,
            Op::ForEachLandmark { out, .. }
            | Op::EvalConcept { out, .. }
            | Op::EvalTrp { out, .. } => std::slice::from_ref(out),
            Op::Move { dst, .. } => std::slice::from_ref(dst),
            Op::Compare { .. } | Op::Not(_) => &[],
        }
    }
}

/// The static types an op reads and writes, position by position with [`Op::reads`] and
/// [`Op::writes`]. `None` in `reads` means "any type" (the two sides of a comparison and a
/// move's source, which must agree with each other or the destination instead).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct OpTypes {
    pub reads: Vec<Option<RegType>>,
    pub writes: Vec<RegType>,
}

/// The IR type of a built-in's parameter type.
pub fn nav_type(t: NavType) -> RegType {
    match t {
        NavType::State => RegType::State,
        NavType::Landmark => RegType::Landmark,
        NavType::Meters => RegType::Meters,
        NavType::Radians => RegType::Radians,
        NavType::LandmarkKind => RegType::LandmarkKind,
    }
}

fn memo_types(program: &Program, call: &MemoCall) -> Option<Vec<RegType>> {
    Some(match call {
        MemoCall::Builtin { builtin, .. } => builtin_types(*builtin).writes,
        MemoCall::Concept { concept, .. } => vec![program.concept(*concept)?.result],
        MemoCall::Trp { .. } => vec![RegType::Action],
    })
}

fn builtin_types(b: trp_runtime::nav::Builtin) -> OpTypes {
    let sig = b.signature();
    let ty = |mode: NavMode| {
        sig.params
            .iter()
            .filter(move |p| p.mode == mode)
            .map(|p| nav_type(p.ty))
    };
    OpTypes {
        reads: ty(NavMode::In).map(Some).collect(),
        writes: ty(NavMode::Out).chain(sig.result.map(nav_type)).collect(),
    }
}

impl Program {
    /// The types `op` reads and writes, from the signature of what it calls; `None` when it
    /// names something the program does not have.
    pub fn op_types(&self, op: &Op) -> Option<OpTypes> {
        let params = |ps: &[Param]| ps.iter().map(|p| Some(p.ty)).collect();
        Some(match op {
            Op::CallBuiltin { builtin, .. } => builtin_types(*builtin),
            Op::ForEachLandmark { .. } => OpTypes {
                reads: vec![Some(RegType::State)],
                writes: vec![RegType::Landmark],
            },
            Op::CallPred { pred, .. } => {
                let p = self.pred(*pred)?;
                let of = |mode: PredMode| {
                    p.params
                        .iter()
                        .filter(move |q| q.mode == mode)
                        .map(|q| q.ty)
                };
                OpTypes {
                    reads: of(PredMode::In).map(Some).collect(),
                    writes: of(PredMode::Out).chain(p.result).collect(),
                }
            }
            Op::EvalConcept { concept, .. } => {
                let c = self.concept(*concept)?;
                OpTypes {
                    reads: params(&c.params),
                    writes: vec![c.result],
                }
            }
            Op::EvalTrp { trp, .. } => OpTypes {
                reads: params(&self.trp(*trp)?.params),
                writes: vec![RegType::Action],
            },
            Op::Compare { .. } => OpTypes {
                reads: vec![None, None],
                writes: vec![],
            },
            Op::Move { .. } => OpTypes {
                reads: vec![None],
                writes: vec![],
            },
            Op::Not(_) => OpTypes::default(),
            Op::Memo { slot, .. } => OpTypes {
                reads: vec![],
                writes: memo_types(self, &self.memo_slot(*slot)?.call)?,
            },
        })
    }
}
