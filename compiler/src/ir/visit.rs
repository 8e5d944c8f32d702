//! One traversal of the IR, for every consumer that reads it: [`walk`] visits each body (TRP
//! rule, concept rule, predicate clause) and, within it, each op in evaluation order, `not`
//! blocks bracketed; [`Op::fold`] takes one op apart for an [`OpFold`] (a method per kind of
//! op, with its operands), which is how [`Op::reads`], [`Op::writes`] and
//! [`Program::op_types`] say what any op reads and binds and the static types of both. The
//! interpreter executes ops through it (`interp::Exec`), and the register typing check
//! ([`Program::check_types`]) and the listing ([`std::fmt::Display`] for [`Program`]) are
//! built on it, as a code generator is meant to be: a new op is one arm in [`Op::fold`] and one
//! method of [`OpFold`], which every consumer must then implement. [`Op::fold`] is
//! `#[inline(always)]` so that a folder's methods compile to the arms of one match (the
//! interpreter's tick costs the same instructions as with a match of its own, BENCHMARKS.md).

use super::*;
use trp_runtime::nav::{NavMode, NavType};

/// One op taken apart: a method per kind of [`Op`], given the op's fields. [`Op::fold`] is
/// the match that calls them; `'o` is the op's lifetime, so a fold may return borrowed
/// operands.
pub trait OpFold<'o> {
    type Out;
    /// [`Op::CallBuiltin`]: a deterministic built-in.
    fn call_builtin(
        &mut self,
        builtin: Builtin,
        inputs: &'o [Operand],
        outputs: &'o [Reg],
    ) -> Self::Out;
    /// [`Op::ForEachLandmark`]: the generator `landmark(S, L)`.
    fn for_each_landmark(&mut self, state: &'o Operand, out: &'o Reg) -> Self::Out;
    /// [`Op::CallPred`]: a clause-defined predicate (a generator).
    fn call_pred(&mut self, pred: PredId, inputs: &'o [Operand], outputs: &'o [Reg]) -> Self::Out;
    /// [`Op::EvalConcept`]: a concept's value.
    fn eval_concept(&mut self, concept: ConceptId, args: &'o [Operand], out: &'o Reg) -> Self::Out;
    /// [`Op::EvalTrp`]: a TRP's output as a value.
    fn eval_trp(&mut self, trp: TrpId, args: &'o [Operand], out: &'o Reg) -> Self::Out;
    /// [`Op::Compare`].
    fn compare(&mut self, lhs: &'o Operand, op: CmpOp, rhs: &'o Operand) -> Self::Out;
    /// [`Op::Move`].
    fn move_to(&mut self, dst: &'o Reg, src: &'o Operand) -> Self::Out;
    /// [`Op::Not`]: its inner condition (the fold decides whether to descend).
    fn not(&mut self, inner: &'o Cond) -> Self::Out;
    /// [`Op::Memo`].
    fn memo(&mut self, slot: MemoId, outputs: &'o [Reg]) -> Self::Out;
}

impl Op {
    /// Calls the method of `f` for this kind of op: the one match on [`Op`] outside the
    /// backend (see the module docs).
    #[inline(always)]
    pub fn fold<'o, F: OpFold<'o>>(&'o self, f: &mut F) -> F::Out {
        match self {
            Op::CallBuiltin {
                builtin,
                inputs,
                outputs,
            } => f.call_builtin(*builtin, inputs, outputs),
            Op::ForEachLandmark { state, out } => f.for_each_landmark(state, out),
            Op::CallPred {
                pred,
                inputs,
                outputs,
            } => f.call_pred(*pred, inputs, outputs),
            Op::EvalConcept { concept, args, out } => f.eval_concept(*concept, args, out),
            Op::EvalTrp { trp, args, out } => f.eval_trp(*trp, args, out),
            Op::Compare { lhs, op, rhs } => f.compare(lhs, *op, rhs),
            Op::Move { dst, src } => f.move_to(dst, src),
            Op::Not(inner) => f.not(inner),
            Op::Memo { slot, outputs } => f.memo(*slot, outputs),
        }
    }
}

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

/// An op's operands: a list, then up to two single ones (all in reading order).
type OperandsRead<'o> = (&'o [Operand], Option<&'o Operand>, Option<&'o Operand>);

/// What an op reads itself.
struct Reads;

impl<'o> OpFold<'o> for Reads {
    type Out = OperandsRead<'o>;
    fn call_builtin(&mut self, _: Builtin, inputs: &'o [Operand], _: &'o [Reg]) -> Self::Out {
        (inputs, None, None)
    }
    fn for_each_landmark(&mut self, state: &'o Operand, _: &'o Reg) -> Self::Out {
        (&[], Some(state), None)
    }
    fn call_pred(&mut self, _: PredId, inputs: &'o [Operand], _: &'o [Reg]) -> Self::Out {
        (inputs, None, None)
    }
    fn eval_concept(&mut self, _: ConceptId, args: &'o [Operand], _: &'o Reg) -> Self::Out {
        (args, None, None)
    }
    fn eval_trp(&mut self, _: TrpId, args: &'o [Operand], _: &'o Reg) -> Self::Out {
        (args, None, None)
    }
    fn compare(&mut self, lhs: &'o Operand, _: CmpOp, rhs: &'o Operand) -> Self::Out {
        (&[], Some(lhs), Some(rhs))
    }
    fn move_to(&mut self, _: &'o Reg, src: &'o Operand) -> Self::Out {
        (&[], Some(src), None)
    }
    fn not(&mut self, _: &'o Cond) -> Self::Out {
        (&[], None, None)
    }
    fn memo(&mut self, _: MemoId, _: &'o [Reg]) -> Self::Out {
        (&[], None, None)
    }
}

/// What an op binds.
struct Writes;

impl<'o> OpFold<'o> for Writes {
    type Out = &'o [Reg];
    fn call_builtin(&mut self, _: Builtin, _: &'o [Operand], outputs: &'o [Reg]) -> Self::Out {
        outputs
    }
    fn for_each_landmark(&mut self, _: &'o Operand, out: &'o Reg) -> Self::Out {
        std::slice::from_ref(out)
    }
    fn call_pred(&mut self, _: PredId, _: &'o [Operand], outputs: &'o [Reg]) -> Self::Out {
        outputs
    }
    fn eval_concept(&mut self, _: ConceptId, _: &'o [Operand], out: &'o Reg) -> Self::Out {
        std::slice::from_ref(out)
    }
    fn eval_trp(&mut self, _: TrpId, _: &'o [Operand], out: &'o Reg) -> Self::Out {
        std::slice::from_ref(out)
    }
    fn compare(&mut self, _: &'o Operand, _: CmpOp, _: &'o Operand) -> Self::Out {
        &[]
    }
    fn move_to(&mut self, dst: &'o Reg, _: &'o Operand) -> Self::Out {
        std::slice::from_ref(dst)
    }
    fn not(&mut self, _: &'o Cond) -> Self::Out {
        &[]
    }
    fn memo(&mut self, _: MemoId, outputs: &'o [Reg]) -> Self::Out {
        outputs
    }
}

impl Op {
    /// The operands the op reads itself, in order (not those inside a `not`).
    pub fn reads(&self) -> impl Iterator<Item = &Operand> + '_ {
        let (list, a, b) = self.fold(&mut Reads);
        list.iter().chain(a).chain(b)
    }

    /// The registers the op binds, in order.
    pub fn writes(&self) -> &[Reg] {
        self.fold(&mut Writes)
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

/// The static types of an op's operands, from the program's signatures.
struct Types<'p>(&'p Program);

impl Types<'_> {
    fn params(ps: &[Param]) -> Vec<Option<RegType>> {
        ps.iter().map(|p| Some(p.ty)).collect()
    }
}

impl<'o> OpFold<'o> for Types<'_> {
    type Out = Option<OpTypes>;
    fn call_builtin(&mut self, builtin: Builtin, _: &'o [Operand], _: &'o [Reg]) -> Self::Out {
        Some(builtin_types(builtin))
    }
    fn for_each_landmark(&mut self, _: &'o Operand, _: &'o Reg) -> Self::Out {
        Some(OpTypes {
            reads: vec![Some(RegType::State)],
            writes: vec![RegType::Landmark],
        })
    }
    fn call_pred(&mut self, pred: PredId, _: &'o [Operand], _: &'o [Reg]) -> Self::Out {
        let p = self.0.pred(pred)?;
        let of = |mode: PredMode| {
            p.params
                .iter()
                .filter(move |q| q.mode == mode)
                .map(|q| q.ty)
        };
        Some(OpTypes {
            reads: of(PredMode::In).map(Some).collect(),
            writes: of(PredMode::Out).chain(p.result).collect(),
        })
    }
    fn eval_concept(&mut self, concept: ConceptId, _: &'o [Operand], _: &'o Reg) -> Self::Out {
        let c = self.0.concept(concept)?;
        Some(OpTypes {
            reads: Self::params(&c.params),
            writes: vec![c.result],
        })
    }
    fn eval_trp(&mut self, trp: TrpId, _: &'o [Operand], _: &'o Reg) -> Self::Out {
        Some(OpTypes {
            reads: Self::params(&self.0.trp(trp)?.params),
            writes: vec![RegType::Action],
        })
    }
    fn compare(&mut self, _: &'o Operand, _: CmpOp, _: &'o Operand) -> Self::Out {
        Some(OpTypes {
            reads: vec![None, None],
            writes: vec![],
        })
    }
    fn move_to(&mut self, _: &'o Reg, _: &'o Operand) -> Self::Out {
        // The source's type is the destination's, whatever it is.
        Some(OpTypes {
            reads: vec![None],
            writes: vec![],
        })
    }
    fn not(&mut self, _: &'o Cond) -> Self::Out {
        Some(OpTypes::default())
    }
    fn memo(&mut self, slot: MemoId, _: &'o [Reg]) -> Self::Out {
        Some(OpTypes {
            reads: vec![],
            writes: memo_types(self.0, &self.0.memo_slot(slot)?.call)?,
        })
    }
}

impl Program {
    /// The types `op` reads and writes, from the signature of what it calls; `None` when it
    /// names something the program does not have.
    pub fn op_types(&self, op: &Op) -> Option<OpTypes> {
        op.fold(&mut Types(self))
    }
}
