//! The interpreter: runs a decision IR [`Program`] as a [`Controller`].
//!
//! Each tick evaluates the top TRP on the state: its rules top-down, the first whose condition
//! holds fires; a `goal` rule answers `nil`; delegating to a TRP ticks it in turn and appends to
//! the chain of fired rules. Conditions run exactly as the IR orders them (see [`crate::ir`]):
//! deterministic ops in a loop, generators and clause-defined predicates as nested loops with
//! early exit on the first solution, written in continuation-passing style so a predicate's
//! later solutions are tried when the rest of the caller's condition fails. Each op is taken
//! apart by the IR's one fold ([`Op::fold`], here with the folder `Exec`), as the validator,
//! the type check and the listing do: the interpreter has no match of its own on ops. The
//! fold runs one op; the two generators come back to [`Machine::solve`] as a [`Step`], which
//! runs the rest of the condition once per solution.
//!
//! Robustness: the checker rejects recursion and ill-typed programs, but the interpreter never
//! trusts that. Nesting is bounded by [`MAX_CALL_NESTING`], work per tick by [`MAX_STEPS`], and an op
//! that breaks the IR's contract (a register out of its frame, a wrong arity) fails. Any of
//! these aborts the tick with `stop` and `no_rule = true`, and [`Interpreter::fault`] says why.
//!
//! Steady-state ticks through [`Controller::tick_into`] allocate nothing: the register file and
//! the memo table are reused between ticks, and the chain of fired rules is written into the
//! caller's [`Decision`], whose chain [`Controller::new_decision`] sizes from the program's
//! static delegation depth ([`crate::depth::chain_depths`]).

use crate::ir::visit::OpFold;
use crate::ir::{
    ActionTarget, CmpOp, ConceptId, Cond, MemoCall, MemoId, Op, Operand, PredId, Program, Reg,
    RegType, RuleKind, TrpId, Value,
};
use std::sync::Arc;
use trp_runtime::nav::{Builtin, NavValue};
use trp_runtime::{Action, Controller, Decision, Firing, State};

/// Deepest nesting of calls (TRPs, concepts, predicates), `not`s and generators within one
/// tick (the parser's `trp_grammar::MAX_DEPTH` bounds syntax nesting; this, evaluation).
pub const MAX_CALL_NESTING: u32 = 128;

/// Most ops evaluated in one tick before the tick is abandoned.
pub const MAX_STEPS: u64 = 1_000_000;

/// Most registers one frame may ask for (a sanity bound on bad IR, far above real programs).
const MAX_FRAME: u32 = 4096;

/// Built-ins take at most this many inputs or outputs (closest_obst has three outputs).
const MAX_NAV_ARGS: usize = 4;

/// Why a tick was abandoned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// Calls or generators nested deeper than [`MAX_CALL_NESTING`] (a recursive program).
    TooDeep,
    /// More than [`MAX_STEPS`] ops in one tick.
    TooManySteps,
    /// A shared subterm needed its own value (recursion through a memo slot).
    MemoCycle,
    /// The IR broke its contract (bad index, register or arity): a bug in lowering.
    MalformedIr,
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fault::TooDeep => write!(
                f,
                "calls nested deeper than the interpreter's limit of {MAX_CALL_NESTING} levels"
            ),
            Fault::TooManySteps => write!(
                f,
                "more than {MAX_STEPS} steps in one tick (the interpreter's limit): a condition \
                 tries too many combinations, e.g. nested generators over many landmarks"
            ),
            Fault::MemoCycle => f.write_str("a shared subterm depends on itself"),
            Fault::MalformedIr => f.write_str("malformed IR (a compiler bug)"),
        }
    }
}

/// Why an interpreter could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InterpError {
    /// The top TRP index is not in the program.
    NoSuchTrp(u32),
    /// The top TRP takes a parameter other than the state, which a tick cannot supply.
    TopNeedsArguments { trp: String, param: String },
}

impl std::fmt::Display for InterpError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InterpError::NoSuchTrp(i) => write!(f, "the program has no TRP number {i}"),
            InterpError::TopNeedsArguments { trp, param } => write!(
                f,
                "TRP `{trp}` cannot be ticked directly: its parameter `{param}` is not a State"
            ),
        }
    }
}

impl std::error::Error for InterpError {}

/// A TRP hierarchy running as a controller.
#[derive(Debug)]
pub struct Interpreter {
    program: Arc<Program>,
    top: TrpId,
    /// The top TRP's arguments: the tick's state for each parameter.
    top_args: Vec<Value>,
    /// The longest chain of fired rules a tick can record (see [`crate::depth::chain_depths`]).
    chain_capacity: usize,
    machine: Machine,
    faulted_ticks: u64,
    first_fault: Option<Fault>,
}

impl Interpreter {
    /// An interpreter ticking `top`, whose parameters must all be `State`s (each receives the
    /// tick's state).
    pub fn new(program: Arc<Program>, top: TrpId) -> Result<Self, InterpError> {
        let trp = program.trp(top).ok_or(InterpError::NoSuchTrp(top.0))?;
        if let Some(p) = trp.params.iter().find(|p| p.ty != RegType::State) {
            return Err(InterpError::TopNeedsArguments {
                trp: trp.name.clone(),
                param: p.name.clone(),
            });
        }
        let top_args = vec![Value::State; trp.params.len()];
        let machine = Machine::new(&program);
        let chain_capacity = crate::depth::chain_depths(&program)
            .get(top.0 as usize)
            .map_or(1, |&d| usize::try_from(d).unwrap_or(1));
        Ok(Interpreter {
            program,
            top,
            top_args,
            chain_capacity,
            machine,
            faulted_ticks: 0,
            first_fault: None,
        })
    }

    pub fn program(&self) -> &Program {
        &self.program
    }

    pub fn top(&self) -> TrpId {
        self.top
    }

    /// Why the last tick was abandoned, if it was.
    pub fn fault(&self) -> Option<Fault> {
        self.machine.fault
    }

    /// How many ticks were abandoned since the interpreter was built, and why the first was:
    /// for callers that run many ticks (the simulator) and must not let a fault pass silently.
    pub fn faults(&self) -> (u64, Option<Fault>) {
        (self.faulted_ticks, self.first_fault)
    }

    /// How many steps (ops run) the last tick took, counted against [`MAX_STEPS`].
    pub fn steps(&self) -> u64 {
        self.machine.steps
    }

    /// How many times a nav built-in has been called since the interpreter was built (each
    /// solution of a generator counts once). Memoised results are not counted again.
    pub fn builtin_calls(&self) -> u64 {
        self.machine.builtin_calls
    }
}

impl Controller for Interpreter {
    fn tick(&mut self, state: &State) -> Decision {
        let mut decision = self.new_decision();
        self.tick_into(state, &mut decision);
        decision
    }

    fn tick_into(&mut self, state: &State, out: &mut Decision) {
        let m = &mut self.machine;
        m.start_tick();
        out.chain.clear();
        let args = Args::Values(&self.top_args);
        let outcome = m.run_trp(&self.program, state, self.top, args, Some(&mut out.chain));
        if let Some(f) = m.fault {
            self.faulted_ticks += 1;
            self.first_fault.get_or_insert(f);
        }
        match outcome {
            Some(action) if m.fault.is_none() => {
                out.action = action;
                out.no_rule = false;
            }
            _ => {
                out.action = Action::Stop;
                out.no_rule = true;
            }
        }
    }

    fn new_decision(&self) -> Decision {
        Decision::with_chain_capacity(self.chain_capacity)
    }

    fn trp_name(&self, trp: u32) -> &str {
        self.program
            .trps
            .get(trp as usize)
            .map_or("<unknown>", |t| t.name.as_str())
    }
}

/// Where a callee's arguments come from.
#[derive(Clone, Copy)]
enum Args<'a> {
    /// Operands read in the caller's frame.
    Operands(&'a [Operand], Frame),
    /// Constant values (memo slots, the top TRP).
    Values(&'a [Value]),
}

impl Args<'_> {
    fn len(&self) -> usize {
        match self {
            Args::Operands(ops, _) => ops.len(),
            Args::Values(vs) => vs.len(),
        }
    }
}

/// A window of the register file.
#[derive(Debug, Clone, Copy)]
struct Frame {
    base: usize,
    len: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum MemoState {
    Unset,
    InProgress,
    Failed,
    Ready,
}

/// The mutable part of the interpreter, reused across ticks.
#[derive(Debug)]
struct Machine {
    regs: Vec<Value>,
    memo_state: Vec<MemoState>,
    /// Outputs of memo slot `i` live at `memo_values[memo_offset[i]..]`.
    memo_offset: Vec<usize>,
    memo_values: Vec<Value>,
    depth: u32,
    steps: u64,
    fault: Option<Fault>,
    builtin_calls: u64,
}

impl Machine {
    fn new(program: &Program) -> Self {
        let mut memo_offset = Vec::with_capacity(program.memo_slots.len());
        let mut total = 0;
        for slot in &program.memo_slots {
            memo_offset.push(total);
            total += slot.call.output_count();
        }
        Machine {
            regs: Vec::with_capacity(256),
            memo_state: vec![MemoState::Unset; program.memo_slots.len()],
            memo_offset,
            memo_values: vec![Value::Bool(false); total],
            depth: 0,
            steps: 0,
            fault: None,
            builtin_calls: 0,
        }
    }

    fn start_tick(&mut self) {
        self.regs.clear();
        self.memo_state.fill(MemoState::Unset);
        self.depth = 0;
        self.steps = 0;
        self.fault = None;
    }

    /// Record a fault (the first one wins) and fail.
    fn fail(&mut self, fault: Fault) -> bool {
        self.fault.get_or_insert(fault);
        false
    }

    fn push_frame(&mut self, size: u32) -> Option<Frame> {
        if size > MAX_FRAME {
            self.fail(Fault::MalformedIr);
            return None;
        }
        let base = self.regs.len();
        self.regs.resize(base + size as usize, Value::Bool(false));
        Some(Frame {
            base,
            len: size as usize,
        })
    }

    fn pop_frame(&mut self, frame: Frame) {
        self.regs.truncate(frame.base);
    }

    /// Enter one level of nesting; false (with a fault) past [`MAX_CALL_NESTING`].
    fn enter(&mut self) -> bool {
        if self.depth >= MAX_CALL_NESTING {
            return self.fail(Fault::TooDeep);
        }
        self.depth += 1;
        true
    }

    fn leave(&mut self) {
        self.depth = self.depth.saturating_sub(1);
    }

    fn step(&mut self) -> bool {
        if self.fault.is_some() {
            return false;
        }
        self.steps += 1;
        if self.steps > MAX_STEPS {
            return self.fail(Fault::TooManySteps);
        }
        true
    }

    fn read(&mut self, frame: Frame, operand: &Operand) -> Option<Value> {
        match operand {
            Operand::Const(v) => Some(*v),
            Operand::Reg(r) => {
                let value = (r.0 as usize)
                    .lt(&frame.len)
                    .then(|| self.regs.get(frame.base + r.0 as usize).copied())
                    .flatten();
                if value.is_none() {
                    self.fail(Fault::MalformedIr);
                }
                value
            }
        }
    }

    fn write(&mut self, frame: Frame, reg: Reg, value: Value) -> bool {
        let slot = (reg.0 as usize)
            .lt(&frame.len)
            .then(|| self.regs.get_mut(frame.base + reg.0 as usize))
            .flatten();
        match slot {
            Some(slot) => {
                *slot = value;
                true
            }
            None => self.fail(Fault::MalformedIr),
        }
    }

    /// Copy arguments into the first registers of `callee`.
    fn bind_args(&mut self, callee: Frame, args: Args<'_>) -> bool {
        for i in 0..args.len() {
            let value = match args {
                Args::Operands(ops, caller) => match ops.get(i) {
                    Some(op) => self.read(caller, op),
                    None => None,
                },
                Args::Values(vs) => vs.get(i).copied(),
            };
            let Some(value) = value else {
                return self.fail(Fault::MalformedIr);
            };
            let Ok(reg) = u32::try_from(i) else {
                return self.fail(Fault::MalformedIr);
            };
            if !self.write(callee, Reg(reg), value) {
                return false;
            }
        }
        true
    }

    /// Run `ops` in `frame`; for each solution call `k`; true as soon as `k` accepts one.
    fn solve(
        &mut self,
        prog: &Program,
        state: &State,
        ops: &[Op],
        frame: Frame,
        k: &mut dyn FnMut(&mut Machine) -> bool,
    ) -> bool {
        let mut ops = ops;
        loop {
            let Some((op, rest)) = ops.split_first() else {
                return k(self);
            };
            if !self.step() {
                return false;
            }
            let mut exec = Exec {
                m: self,
                prog,
                state,
                frame,
            };
            let held = match op.fold(&mut exec) {
                Step::Held(held) => held,
                // A generator runs the rest of the condition itself, once per solution.
                Step::Landmarks { source, out } => {
                    return self.for_each_landmark(prog, state, source, out, rest, frame, k);
                }
                Step::Pred {
                    pred,
                    inputs,
                    outputs,
                } => {
                    return self.call_pred(prog, state, pred, inputs, outputs, rest, frame, k);
                }
            };
            if !held {
                return false;
            }
            ops = rest;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn for_each_landmark(
        &mut self,
        prog: &Program,
        state: &State,
        source: &Operand,
        out: Reg,
        rest: &[Op],
        frame: Frame,
        k: &mut dyn FnMut(&mut Machine) -> bool,
    ) -> bool {
        if self.read(frame, source) != Some(Value::State) {
            return self.fail(Fault::MalformedIr);
        }
        if !self.enter() {
            return false;
        }
        let mut found = false;
        for lm in &state.landmarks {
            self.builtin_calls += 1;
            if !self.write(frame, out, Value::Landmark(*lm)) {
                break;
            }
            if self.solve(prog, state, rest, frame, k) {
                found = true;
                break;
            }
            if self.fault.is_some() {
                break;
            }
        }
        self.leave();
        found
    }

    #[allow(clippy::too_many_arguments)]
    fn call_pred(
        &mut self,
        prog: &Program,
        state: &State,
        pred: PredId,
        inputs: &[Operand],
        outputs: &[Reg],
        rest: &[Op],
        frame: Frame,
        k: &mut dyn FnMut(&mut Machine) -> bool,
    ) -> bool {
        let Some(p) = prog.pred(pred) else {
            return self.fail(Fault::MalformedIr);
        };
        if !self.enter() {
            return false;
        }
        let mut found = false;
        for clause in &p.clauses {
            if clause.inputs.len() != inputs.len() || clause.outputs.len() != outputs.len() {
                self.fail(Fault::MalformedIr);
                break;
            }
            let Some(callee) = self.push_frame(clause.num_regs) else {
                break;
            };
            let mut bound = true;
            for (dst, src) in clause.inputs.iter().zip(inputs) {
                bound = match self.read(frame, src) {
                    Some(v) => self.write(callee, *dst, v),
                    None => false,
                };
                if !bound {
                    break;
                }
            }
            found = bound
                && self.solve(
                    prog,
                    state,
                    &clause.body.ops,
                    callee,
                    &mut |m: &mut Machine| {
                        for (dst, src) in outputs.iter().zip(&clause.outputs) {
                            let Some(v) = m.read(callee, src) else {
                                return false;
                            };
                            if !m.write(frame, *dst, v) {
                                return false;
                            }
                        }
                        m.solve(prog, state, rest, frame, k)
                    },
                );
            self.pop_frame(callee);
            if found || self.fault.is_some() {
                break;
            }
        }
        self.leave();
        found
    }

    /// Call a deterministic built-in with operands from `frame`, writing its outputs there.
    #[inline]
    fn call_builtin_in(
        &mut self,
        state: &State,
        builtin: Builtin,
        inputs: &[Operand],
        frame: Frame,
        solution: usize,
        outputs: &[Reg],
    ) -> bool {
        if inputs.len() > MAX_NAV_ARGS || outputs.len() > MAX_NAV_ARGS {
            return self.fail(Fault::MalformedIr);
        }
        let mut ins = [NavValue::State; MAX_NAV_ARGS];
        for (slot, operand) in ins.iter_mut().zip(inputs) {
            match self.read(frame, operand).and_then(to_nav) {
                Some(v) => *slot = v,
                None => return self.fail(Fault::MalformedIr),
            }
        }
        let mut outs = [NavValue::State; MAX_NAV_ARGS];
        let (Some(ins), Some(outs)) = (ins.get(..inputs.len()), outs.get_mut(..outputs.len()))
        else {
            return self.fail(Fault::MalformedIr);
        };
        self.builtin_calls += 1;
        match builtin.call(state, ins, solution, outs) {
            Ok(true) => outputs
                .iter()
                .zip(outs.iter())
                .all(|(reg, v)| self.write(frame, *reg, from_nav(*v))),
            Ok(false) => false,
            Err(_) => self.fail(Fault::MalformedIr),
        }
    }

    fn eval_concept(
        &mut self,
        prog: &Program,
        state: &State,
        id: ConceptId,
        args: Args<'_>,
    ) -> Option<Value> {
        let Some(concept) = prog.concept(id) else {
            self.fail(Fault::MalformedIr);
            return None;
        };
        if args.len() != concept.params.len() {
            self.fail(Fault::MalformedIr);
            return None;
        }
        if !self.enter() {
            return None;
        }
        let mut value = None;
        if let Some(callee) = self.push_frame(concept.num_regs) {
            if self.bind_args(callee, args) {
                for rule in &concept.rules {
                    if self.solve(prog, state, &rule.cond.ops, callee, &mut |_| true) {
                        value = self.read(callee, &rule.value);
                        break;
                    }
                    if self.fault.is_some() {
                        break;
                    }
                }
            }
            self.pop_frame(callee);
        }
        self.leave();
        value.filter(|_| self.fault.is_none())
    }

    /// Tick TRP `id`: the action it answers (following delegation), or `None` when no rule
    /// applies (or the tick faulted). With a `chain`, fired rules are appended to it.
    fn run_trp(
        &mut self,
        prog: &Program,
        state: &State,
        id: TrpId,
        args: Args<'_>,
        mut chain: Option<&mut Vec<Firing>>,
    ) -> Option<Action> {
        let Some(trp) = prog.trp(id) else {
            self.fail(Fault::MalformedIr);
            return None;
        };
        if args.len() != trp.params.len() {
            self.fail(Fault::MalformedIr);
            return None;
        }
        if !self.enter() {
            return None;
        }
        let mut outcome = None;
        if let Some(frame) = self.push_frame(trp.num_regs) {
            if self.bind_args(frame, args) {
                for (index, rule) in trp.rules.iter().enumerate() {
                    if !self.solve(prog, state, &rule.cond.ops, frame, &mut |_| true) {
                        if self.fault.is_some() {
                            break;
                        }
                        continue;
                    }
                    if let Some(chain) = chain.as_deref_mut() {
                        chain.push(Firing {
                            trp: id.0,
                            rule: u32::try_from(index).unwrap_or(u32::MAX),
                        });
                    }
                    outcome = match &rule.kind {
                        RuleKind::Goal => Some(Action::Nil),
                        RuleKind::Action(ActionTarget::Primitive(a)) => Some(*a),
                        RuleKind::Action(ActionTarget::Trp { trp, args }) => {
                            self.run_trp(prog, state, *trp, Args::Operands(args, frame), chain)
                        }
                    };
                    break;
                }
            }
            self.pop_frame(frame);
        }
        self.leave();
        outcome.filter(|_| self.fault.is_none())
    }

    /// `Op::Memo`: copy slot `id`'s outputs into `outputs`, computing them first if needed.
    #[inline]
    fn read_memo(
        &mut self,
        prog: &Program,
        state: &State,
        id: MemoId,
        outputs: &[Reg],
        frame: Frame,
    ) -> bool {
        let index = id.0 as usize;
        let (Some(status), Some(&offset), Some(slot)) = (
            self.memo_state.get(index).copied(),
            self.memo_offset.get(index),
            prog.memo_slot(id),
        ) else {
            return self.fail(Fault::MalformedIr);
        };
        let count = slot.call.output_count();
        if outputs.len() != count {
            return self.fail(Fault::MalformedIr);
        }
        match status {
            MemoState::Failed => return false,
            MemoState::InProgress => return self.fail(Fault::MemoCycle),
            MemoState::Ready => {}
            MemoState::Unset => {
                if let Some(s) = self.memo_state.get_mut(index) {
                    *s = MemoState::InProgress;
                }
                let ok = self.compute_memo(prog, state, &slot.call, offset, count);
                if self.fault.is_some() {
                    return false;
                }
                if let Some(s) = self.memo_state.get_mut(index) {
                    *s = if ok {
                        MemoState::Ready
                    } else {
                        MemoState::Failed
                    };
                }
                if !ok {
                    return false;
                }
            }
        }
        for (i, reg) in outputs.iter().enumerate() {
            let Some(v) = self.memo_values.get(offset + i).copied() else {
                return self.fail(Fault::MalformedIr);
            };
            if !self.write(frame, *reg, v) {
                return false;
            }
        }
        true
    }

    #[inline]
    fn compute_memo(
        &mut self,
        prog: &Program,
        state: &State,
        call: &MemoCall,
        offset: usize,
        count: usize,
    ) -> bool {
        let result = match call {
            MemoCall::Builtin { builtin, inputs } => {
                if builtin.is_generator() || inputs.len() > MAX_NAV_ARGS || count > MAX_NAV_ARGS {
                    return self.fail(Fault::MalformedIr);
                }
                let mut ins = [NavValue::State; MAX_NAV_ARGS];
                for (slot, v) in ins.iter_mut().zip(inputs) {
                    match to_nav(*v) {
                        Some(v) => *slot = v,
                        None => return self.fail(Fault::MalformedIr),
                    }
                }
                let mut outs = [NavValue::State; MAX_NAV_ARGS];
                let (Some(ins), Some(outs)) = (ins.get(..inputs.len()), outs.get_mut(..count))
                else {
                    return self.fail(Fault::MalformedIr);
                };
                self.builtin_calls += 1;
                match builtin.call(state, ins, 0, outs) {
                    Ok(true) => {
                        for (i, v) in outs.iter().enumerate() {
                            if let Some(dst) = self.memo_values.get_mut(offset + i) {
                                *dst = from_nav(*v);
                            }
                        }
                        return true;
                    }
                    Ok(false) => return false,
                    Err(_) => return self.fail(Fault::MalformedIr),
                }
            }
            MemoCall::Concept { concept, args } => {
                self.eval_concept(prog, state, *concept, Args::Values(args))
            }
            MemoCall::Trp { trp, args } => self
                .run_trp(prog, state, *trp, Args::Values(args), None)
                .map(Value::Action),
        };
        match (result, self.memo_values.get_mut(offset)) {
            (Some(v), Some(dst)) => {
                *dst = v;
                true
            }
            (Some(_), None) => self.fail(Fault::MalformedIr),
            (None, _) => false,
        }
    }
}

/// What one op did, as [`Exec`] reports it to [`Machine::solve`].
enum Step<'o> {
    /// A deterministic op held (or failed, or faulted: `false`).
    Held(bool),
    /// The generator `landmark(S, L)`: the caller runs the rest once per landmark.
    Landmarks { source: &'o Operand, out: Reg },
    /// A clause-defined predicate: the caller runs the rest once per solution.
    Pred {
        pred: PredId,
        inputs: &'o [Operand],
        outputs: &'o [Reg],
    },
}

/// One op executed through the IR's fold ([`OpFold`]): the machine and where it runs.
struct Exec<'e, 'p> {
    m: &'e mut Machine,
    prog: &'p Program,
    state: &'p State,
    frame: Frame,
}

impl<'o> OpFold<'o> for Exec<'_, '_> {
    type Out = Step<'o>;

    #[inline(always)]
    fn call_builtin(
        &mut self,
        builtin: Builtin,
        inputs: &'o [Operand],
        outputs: &'o [Reg],
    ) -> Step<'o> {
        Step::Held(if builtin.is_generator() {
            self.m.fail(Fault::MalformedIr)
        } else {
            self.m
                .call_builtin_in(self.state, builtin, inputs, self.frame, 0, outputs)
        })
    }

    #[inline(always)]
    fn for_each_landmark(&mut self, state: &'o Operand, out: &'o Reg) -> Step<'o> {
        Step::Landmarks {
            source: state,
            out: *out,
        }
    }

    #[inline(always)]
    fn call_pred(&mut self, pred: PredId, inputs: &'o [Operand], outputs: &'o [Reg]) -> Step<'o> {
        Step::Pred {
            pred,
            inputs,
            outputs,
        }
    }

    #[inline(always)]
    fn eval_concept(&mut self, concept: ConceptId, args: &'o [Operand], out: &'o Reg) -> Step<'o> {
        let frame = self.frame;
        Step::Held(
            match self
                .m
                .eval_concept(self.prog, self.state, concept, Args::Operands(args, frame))
            {
                Some(v) => self.m.write(frame, *out, v),
                None => false,
            },
        )
    }

    #[inline(always)]
    fn eval_trp(&mut self, trp: TrpId, args: &'o [Operand], out: &'o Reg) -> Step<'o> {
        let frame = self.frame;
        Step::Held(
            match self.m.run_trp(
                self.prog,
                self.state,
                trp,
                Args::Operands(args, frame),
                None,
            ) {
                Some(a) => self.m.write(frame, *out, Value::Action(a)),
                None => false,
            },
        )
    }

    #[inline(always)]
    fn compare(&mut self, lhs: &'o Operand, op: CmpOp, rhs: &'o Operand) -> Step<'o> {
        Step::Held(
            match (self.m.read(self.frame, lhs), self.m.read(self.frame, rhs)) {
                (Some(l), Some(r)) => compare(l, op, r),
                _ => false,
            },
        )
    }

    #[inline(always)]
    fn move_to(&mut self, dst: &'o Reg, src: &'o Operand) -> Step<'o> {
        Step::Held(match self.m.read(self.frame, src) {
            Some(v) => self.m.write(self.frame, *dst, v),
            None => false,
        })
    }

    #[inline(always)]
    fn not(&mut self, inner: &'o Cond) -> Step<'o> {
        if !self.m.enter() {
            return Step::Held(false);
        }
        let inner_held = self
            .m
            .solve(self.prog, self.state, &inner.ops, self.frame, &mut |_| true);
        self.m.leave();
        Step::Held(!inner_held && self.m.fault.is_none())
    }

    #[inline(always)]
    fn memo(&mut self, slot: MemoId, outputs: &'o [Reg]) -> Step<'o> {
        Step::Held(
            self.m
                .read_memo(self.prog, self.state, slot, outputs, self.frame),
        )
    }
}

/// `lhs op rhs` on values (see [`Op::Compare`]).
#[inline]
fn compare(lhs: Value, op: CmpOp, rhs: Value) -> bool {
    match (lhs, rhs) {
        (Value::Num(a), Value::Num(b)) => match op {
            CmpOp::Lt => a < b,
            CmpOp::Le => a <= b,
            CmpOp::Gt => a > b,
            CmpOp::Ge => a >= b,
            CmpOp::Eq => a == b,
            CmpOp::Ne => a != b,
        },
        _ => match op {
            CmpOp::Eq => lhs == rhs,
            CmpOp::Ne => lhs != rhs,
            _ => false,
        },
    }
}

fn to_nav(v: Value) -> Option<NavValue> {
    match v {
        Value::State => Some(NavValue::State),
        Value::Num(n) => Some(NavValue::Num(n)),
        Value::Landmark(l) => Some(NavValue::Landmark(l)),
        Value::Kind(k) => Some(NavValue::Kind(k)),
        _ => None,
    }
}

fn from_nav(v: NavValue) -> Value {
    match v {
        NavValue::State => Value::State,
        NavValue::Num(n) => Value::Num(n),
        NavValue::Landmark(l) => Value::Landmark(l),
        NavValue::Kind(k) => Value::Kind(k),
    }
}

#[cfg(test)]
mod tests;
