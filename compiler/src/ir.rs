//! The decision IR: what a checked TRP hierarchy means, in a form both the interpreter
//! ([`crate::interp`]) and the Rust code generator consume.
//!
//! Soufflé style: a condition is a flat sequence of [`Op`]s read left to right as nested loops
//! with early exit. Deterministic ops (comparisons, most built-ins, concepts, TRP outputs) either
//! succeed once or fail; generators ([`Op::ForEachLandmark`], [`Op::CallPred`]) try each
//! solution in turn and the rest of the sequence runs for each, until the whole sequence
//! succeeds (first solution wins) or every solution is exhausted. Evaluation order is exactly
//! the order of the ops; nothing is reordered by a consumer.
//!
//! Values live in a **register file**, one frame per TRP, concept or predicate clause. A frame's
//! first registers are the parameters (`Reg(0)` is the first parameter); the rest are variables
//! and temporaries numbered by lowering. Every register an op reads was written earlier in the
//! same sequence (the checker's mode analysis guarantees it); outputs always go to registers not
//! yet bound on that path, so an output into an already-bound variable is lowered as a fresh
//! register followed by [`Op::Compare`] with [`CmpOp::Eq`].
//!
//! The `nav` module's `LandmarkKind` enum is not a user enum: its type is
//! [`RegType::LandmarkKind`] and its values are [`Value::Kind`], as the `kind` built-in returns.
//!
//! There is exactly one `State` per tick: the one being decided on. [`Value::State`] stands for
//! it, so TRP and concept outputs over the state can be computed once per tick and shared
//! ([`Op::Memo`], [`MemoSlot`], [`Program::memoize`]).
//!
//! [`Program::validate`] checks this contract; lowering's output passes it. `Display` prints a
//! readable listing.
//!
//! How a code generator reads a rule, e.g. wander's
//! `turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.`
//! (memoised) — each op a statement, a generator a `for` whose body is the rest:
//!
//! ```text
//! Memo { slot: 1, outputs: [r1] }        let Some(r1) = memo1(s) else { next rule };
//! Compare { r1 = Enum(Zone, 0) }         if r1 != Zone::Obstacle { next rule }
//! Memo { slot: 0, outputs: [r2, r3, r4]} let Some((r2, r3, r4)) = memo0(s) else { next rule };
//! Compare { r4 <= -1.51 }                if !(r4 <= -1.51) { next rule }
//!                                        fire: return TurnLeft
//! ```
//!
//! With `ForEachLandmark { out: r1 }` first, the rest becomes the body of
//! `for r1 in &s.landmarks { ...; fire }` where a failing test `continue`s; a `CallPred` becomes
//! a loop over the predicate's clauses and, inside, the clause body's own loops, the caller's
//! rest nested innermost (or a closure / callback per solution).

mod display;
mod typecheck;
mod validate;
pub mod visit;

pub use trp_grammar::ast::CmpOp;
use trp_runtime::nav::Builtin;
use trp_runtime::{Action, Landmark, LandmarkKind, Point, Pose};
pub use validate::IrError;

/// Index of a TRP in [`Program::trps`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TrpId(pub u32);

/// Index of a concept in [`Program::concepts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConceptId(pub u32);

/// Index of a clause-defined predicate in [`Program::preds`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PredId(pub u32);

/// Index of a user enum in [`Program::enums`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EnumId(pub u32);

/// Index of a memo slot in [`Program::memo_slots`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MemoId(pub u32);

/// A register in the current frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Reg(pub u32);

/// A whole checked program: every TRP, concept, predicate and enum reachable from the files
/// that were compiled, with names resolved to indices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Program {
    pub trps: Vec<Trp>,
    pub concepts: Vec<Concept>,
    pub preds: Vec<Pred>,
    pub enums: Vec<Enum>,
    /// Shared subterms computed at most once per tick; see [`Op::Memo`].
    pub memo_slots: Vec<MemoSlot>,
}

/// The static type of a value, as in `.trp` source. Units are types: `Meters`, `Radians`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RegType {
    State,
    Landmark,
    Pose,
    Point,
    Meters,
    Radians,
    /// A number without unit.
    Real,
    Bool,
    Action,
    LandmarkKind,
    Enum(EnumId),
}

/// A run-time value. `Copy` and small, so a register file is a plain `Vec<Value>`.
///
/// Numbers of every unit are `Num` in SI units (a `deg` literal is converted to radians by
/// lowering). Comparisons follow IEEE 754: any ordering comparison with NaN is false, `=` with
/// NaN is false and `!=` with NaN is true.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Num(f64),
    Bool(bool),
    Action(Action),
    Kind(LandmarkKind),
    Landmark(Landmark),
    Pose(Pose),
    Point(Point),
    /// The state of the current tick.
    State,
    /// Variant number `.1` (0-based, declaration order) of enum `.0`.
    Enum(EnumId, u32),
}

impl Value {
    /// The static type of a constant: numbers are [`RegType::Real`] whatever their unit (the unit
    /// is the register's or parameter's type; a constant only carries SI magnitudes).
    pub fn ty(&self) -> RegType {
        match self {
            Value::Num(_) => RegType::Real,
            Value::Bool(_) => RegType::Bool,
            Value::Action(_) => RegType::Action,
            Value::Kind(_) => RegType::LandmarkKind,
            Value::Landmark(_) => RegType::Landmark,
            Value::Pose(_) => RegType::Pose,
            Value::Point(_) => RegType::Point,
            Value::State => RegType::State,
            Value::Enum(e, _) => RegType::Enum(*e),
        }
    }
}

impl RegType {
    /// A number of some unit.
    pub fn is_numeric(self) -> bool {
        matches!(self, RegType::Meters | RegType::Radians | RegType::Real)
    }
}

/// What an op reads: a register of the current frame or a constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Operand {
    Reg(Reg),
    Const(Value),
}

/// Where a definition or rule came from, for explanations (`trp tick` prints which rule fired).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Source {
    /// The file as given to the compiler (or the module path for embedded modules).
    pub file: String,
    /// 1-based line of the first character.
    pub line: u32,
    /// The rule's text on one line (whitespace runs collapsed), e.g.
    /// `turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.`;
    /// for a definition, its header, e.g. `trp wander(S: State) -> Action`.
    pub text: String,
}

/// A parameter of a TRP, concept or predicate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Param {
    pub name: String,
    pub ty: RegType,
}

/// `trp name(params) -> Action { rules }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trp {
    pub name: String,
    /// Bound to `Reg(0)..Reg(params.len())` when the TRP is ticked.
    pub params: Vec<Param>,
    /// Size of the TRP's frame (parameters included), shared by all its rules.
    pub num_regs: u32,
    /// In source order. A `goal` rule, if any, is first. Rule `i` is [`trp_runtime::Firing::rule`] `i`.
    pub rules: Vec<Rule>,
    pub source: Source,
}

/// One rule of a TRP: when `cond` holds (first solution), the rule fires.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub kind: RuleKind,
    pub cond: Cond,
    /// The static type of each register this rule uses (parameters first), from the checked
    /// signatures; see [`Program::check_types`]. Rules of one TRP share the frame but not its
    /// types: `r3` may be a `Landmark` in one rule and `Meters` in the next.
    pub regs: Vec<RegType>,
    pub source: Source,
}

#[derive(Debug, Clone, PartialEq)]
pub enum RuleKind {
    /// `goal C.`: the TRP answers [`Action::Nil`] (achieved).
    Goal,
    /// `action :- C.` or `action.`
    Action(ActionTarget),
}

/// What a firing rule does.
#[derive(Debug, Clone, PartialEq)]
pub enum ActionTarget {
    /// A primitive action (never `Nil`; that is what `goal` rules are for).
    Primitive(Action),
    /// Delegate: tick TRP `trp` with `args`, read in this frame after `cond`'s first solution
    /// (so a variable bound by the condition may be passed). `orient` written without
    /// arguments is lowered to this TRP's own parameters.
    Trp { trp: TrpId, args: Vec<Operand> },
}

/// A conjunction, as a sequence of ops evaluated left to right with backtracking into the
/// nearest earlier generator. The empty sequence holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cond {
    pub ops: Vec<Op>,
}

/// One step of a condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    /// A deterministic built-in (never a generator: see [`Op::ForEachLandmark`]). `inputs`
    /// are the `+` parameters in order, `outputs` the `-` parameters then the result. Fails
    /// when the built-in has no solution (e.g. `goal_dist` without a goal); a built-in without
    /// outputs is a test (`in_goal(S)`).
    CallBuiltin {
        builtin: Builtin,
        inputs: Vec<Operand>,
        outputs: Vec<Reg>,
    },
    /// The generator `landmark(S, L)`: binds `out` to each landmark of the state in order and
    /// runs the rest of the sequence for each.
    ForEachLandmark { state: Operand, out: Reg },
    /// A clause-defined predicate: tries its clauses in order and, within a clause, each
    /// solution of its body; the rest of the sequence runs for each solution (backtracking).
    /// `inputs` are the `+`/`#` parameters in order; `outputs` receive the `-` parameters in
    /// order, then the result of a predicate with one.
    CallPred {
        pred: PredId,
        inputs: Vec<Operand>,
        outputs: Vec<Reg>,
    },
    /// The value of a concept: the value of its first rule whose body holds; fails when none
    /// holds. Deterministic.
    EvalConcept {
        concept: ConceptId,
        args: Vec<Operand>,
        out: Reg,
    },
    /// A TRP's output as a value (`wander(S) = go_fwd`): the action it would answer this tick,
    /// following delegation down to a primitive, or `nil` when a goal holds on the way. Fails
    /// when no rule applies. Does not add to the tick's chain of fired rules.
    EvalTrp {
        trp: TrpId,
        args: Vec<Operand>,
        out: Reg,
    },
    /// `lhs op rhs`. Numbers compare numerically (IEEE); other values only by `=` / `!=`
    /// (values of different variants are unequal); an ordering comparison of non-numbers fails.
    Compare {
        lhs: Operand,
        op: CmpOp,
        rhs: Operand,
    },
    /// `X = term` with `X` unbound: copy a value into a register. Always succeeds.
    Move { dst: Reg, src: Operand },
    /// Negation as failure: succeeds (binding nothing) when the inner condition has no
    /// solution. The inner condition runs in the same frame.
    Not(Cond),
    /// Read the outputs of shared subterm `slot` into `outputs`, computing it on first use in
    /// the tick; fails when the computation failed.
    Memo { slot: MemoId, outputs: Vec<Reg> },
}

/// A computation whose inputs are constant during a tick (constants and the state), evaluated
/// at most once per tick however many rules ask for it.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoSlot {
    pub call: MemoCall,
}

/// The computations a memo slot may hold. Arguments are constants ([`Value::State`] for the
/// tick's state). The outputs are those of the corresponding op.
#[derive(Debug, Clone, PartialEq)]
pub enum MemoCall {
    /// As [`Op::CallBuiltin`] (never a generator).
    Builtin {
        builtin: Builtin,
        inputs: Vec<Value>,
    },
    /// As [`Op::EvalConcept`]: one output.
    Concept {
        concept: ConceptId,
        args: Vec<Value>,
    },
    /// As [`Op::EvalTrp`]: one output.
    Trp { trp: TrpId, args: Vec<Value> },
}

impl MemoCall {
    /// How many values the computation produces.
    pub fn output_count(&self) -> usize {
        match self {
            MemoCall::Builtin { builtin, .. } => builtin.signature().output_count(),
            MemoCall::Concept { .. } | MemoCall::Trp { .. } => 1,
        }
    }
}

/// `concept name(params) -> T { value :- body. ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Concept {
    pub name: String,
    pub params: Vec<Param>,
    pub result: RegType,
    /// Size of the concept's frame (parameters included), shared by all its rules.
    pub num_regs: u32,
    pub rules: Vec<ConceptRule>,
    pub source: Source,
}

/// `value :- cond.`: when `cond` holds, the concept's value is `value` read in the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ConceptRule {
    pub value: Operand,
    pub cond: Cond,
    /// The static type of each register the rule uses, as [`Rule::regs`].
    pub regs: Vec<RegType>,
    pub source: Source,
}

/// Whether a predicate parameter is given (`+`, `#`) or bound by the call (`-`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PredMode {
    In,
    Out,
}

/// A predicate parameter with its mode.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PredParam {
    pub name: String,
    pub mode: PredMode,
    pub ty: RegType,
}

/// `pred name(params) [-> T] { clauses }`. (`extern pred`s of `nav` lower to
/// [`Op::CallBuiltin`]; they are not here.)
#[derive(Debug, Clone, PartialEq)]
pub struct Pred {
    pub name: String,
    pub params: Vec<PredParam>,
    pub result: Option<RegType>,
    pub clauses: Vec<PredClause>,
    pub source: Source,
}

/// One Horn clause, in its own frame of `num_regs` registers.
///
/// Calling it copies the caller's inputs into `inputs` (head positions of the `+` parameters,
/// in order; a constant or repeated variable in an input head position is lowered as a fresh
/// register and a [`Op::Compare`] at the start of `body`), runs `body`, and for each solution
/// reads `outputs` (the `-` head positions in order, then the result) into the caller's
/// output registers.
#[derive(Debug, Clone, PartialEq)]
pub struct PredClause {
    pub num_regs: u32,
    pub inputs: Vec<Reg>,
    pub body: Cond,
    pub outputs: Vec<Operand>,
    /// The static type of each register of the clause's frame, as [`Rule::regs`].
    pub regs: Vec<RegType>,
    pub source: Source,
}

/// `enum Zone { obstacle, obstacle_free }`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Enum {
    pub name: String,
    pub variants: Vec<String>,
}

impl Program {
    pub fn trp(&self, id: TrpId) -> Option<&Trp> {
        self.trps.get(id.0 as usize)
    }

    pub fn trp_by_name(&self, name: &str) -> Option<TrpId> {
        self.trps
            .iter()
            .position(|t| t.name == name)
            .and_then(|i| u32::try_from(i).ok())
            .map(TrpId)
    }

    /// The TRP and rule a [`trp_runtime::Firing`] names, for explaining a decision.
    pub fn fired(&self, firing: trp_runtime::Firing) -> Option<(&Trp, &Rule)> {
        let trp = self.trps.get(firing.trp as usize)?;
        Some((trp, trp.rules.get(firing.rule as usize)?))
    }

    pub fn concept(&self, id: ConceptId) -> Option<&Concept> {
        self.concepts.get(id.0 as usize)
    }

    pub fn pred(&self, id: PredId) -> Option<&Pred> {
        self.preds.get(id.0 as usize)
    }

    pub fn enum_(&self, id: EnumId) -> Option<&Enum> {
        self.enums.get(id.0 as usize)
    }

    pub fn memo_slot(&self, id: MemoId) -> Option<&MemoSlot> {
        self.memo_slots.get(id.0 as usize)
    }
}

impl Program {
    /// Share tick-invariant subterms: every deterministic built-in call, concept value and TRP
    /// output whose arguments are constants or the state becomes an [`Op::Memo`] of one slot per
    /// distinct computation, so `closest_obst(S, ...)` asked by five rules runs once per tick.
    ///
    /// Relies on lowering's contract that parameter registers are never written: a `State`
    /// parameter of a TRP or concept then always holds the tick's state. Idempotent.
    pub fn memoize(&mut self) {
        let mut slots = std::mem::take(&mut self.memo_slots);
        for trp in &mut self.trps {
            let state_regs = state_params(&trp.params);
            for rule in &mut trp.rules {
                memoize_cond(&mut rule.cond, &state_regs, &mut slots);
            }
        }
        for concept in &mut self.concepts {
            let state_regs = state_params(&concept.params);
            for rule in &mut concept.rules {
                memoize_cond(&mut rule.cond, &state_regs, &mut slots);
            }
        }
        for pred in &mut self.preds {
            // Clause inputs are not parameter registers, so only constants count there.
            for clause in &mut pred.clauses {
                memoize_cond(&mut clause.body, &[], &mut slots);
            }
        }
        self.memo_slots = slots;
    }
}

/// Which of a frame's first registers hold the tick's state.
fn state_params(params: &[Param]) -> Vec<bool> {
    params.iter().map(|p| p.ty == RegType::State).collect()
}

/// The constant an operand has throughout a tick, if it has one.
fn invariant(operand: &Operand, state_regs: &[bool]) -> Option<Value> {
    match operand {
        Operand::Const(v) => Some(*v),
        Operand::Reg(r) => state_regs
            .get(r.0 as usize)
            .copied()
            .unwrap_or(false)
            .then_some(Value::State),
    }
}

fn invariants(operands: &[Operand], state_regs: &[bool]) -> Option<Vec<Value>> {
    operands.iter().map(|o| invariant(o, state_regs)).collect()
}

fn intern(slots: &mut Vec<MemoSlot>, call: MemoCall) -> Option<MemoId> {
    let index = match slots.iter().position(|s| s.call == call) {
        Some(i) => i,
        None => {
            slots.push(MemoSlot { call });
            slots.len() - 1
        }
    };
    u32::try_from(index).ok().map(MemoId)
}

fn memoize_cond(cond: &mut Cond, state_regs: &[bool], slots: &mut Vec<MemoSlot>) {
    for op in &mut cond.ops {
        let (call, outputs) = match op {
            Op::Not(inner) => {
                memoize_cond(inner, state_regs, slots);
                continue;
            }
            Op::CallBuiltin {
                builtin,
                inputs,
                outputs,
            } if !builtin.is_generator() => match invariants(inputs, state_regs) {
                Some(inputs) => (
                    MemoCall::Builtin {
                        builtin: *builtin,
                        inputs,
                    },
                    outputs.clone(),
                ),
                None => continue,
            },
            Op::EvalConcept { concept, args, out } => match invariants(args, state_regs) {
                Some(args) => (
                    MemoCall::Concept {
                        concept: *concept,
                        args,
                    },
                    vec![*out],
                ),
                None => continue,
            },
            Op::EvalTrp { trp, args, out } => match invariants(args, state_regs) {
                Some(args) => (MemoCall::Trp { trp: *trp, args }, vec![*out]),
                None => continue,
            },
            _ => continue,
        };
        if let Some(slot) = intern(slots, call) {
            *op = Op::Memo { slot, outputs };
        }
    }
}
