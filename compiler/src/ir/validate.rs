//! The IR's contract, checked: every index names something, every register is inside its frame
//! and written before it is read, and every call has the arity of what it calls.
//!
//! Lowering's output must pass (the tests hold it to that). The interpreter does not rely on it,
//! it fails a tick on any breach instead, but a code generator may: generated Rust turns
//! registers into local variables, which must be assigned before use.

use super::visit::{self, Body, Visitor};
use super::*;
use trp_runtime::nav::{Builtin, NavMode, NavType};

/// One breach of the IR's contract.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IrError {
    /// Where: `trp wander, rule 1, op 3`.
    pub at: String,
    pub message: String,
}

impl std::fmt::Display for IrError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.at, self.message)
    }
}

impl Program {
    /// Check the IR's contract (see the module docs of [`crate::ir`]); all breaches found.
    /// The typing half is [`Program::check_types`].
    pub fn validate(&self) -> Result<(), Vec<IrError>> {
        let mut v = Validator {
            program: self,
            errors: Vec::new(),
            frames: Vec::new(),
            places: Vec::new(),
            at: String::new(),
        };
        visit::walk(self, &mut v);
        for (i, slot) in self.memo_slots.iter().enumerate() {
            let at = format!("memo slot {i}");
            match &slot.call {
                MemoCall::Builtin { builtin, inputs } => {
                    v.builtin_inputs(&at, *builtin, inputs.len());
                    if builtin.is_generator() {
                        v.error(&at, format!("`{}` is a generator", builtin.name()));
                    }
                }
                MemoCall::Concept { concept, args } => match self.concept(*concept) {
                    Some(c) => v.arity(&at, &c.name, c.params.len(), args.len()),
                    None => v.error(&at, format!("no concept {}", concept.0)),
                },
                MemoCall::Trp { trp, args } => match self.trp(*trp) {
                    Some(t) => v.arity(&at, &t.name, t.params.len(), args.len()),
                    None => v.error(&at, format!("no TRP {}", trp.0)),
                },
            }
        }
        if v.errors.is_empty() {
            Ok(())
        } else {
            Err(v.errors)
        }
    }
}

/// The numbers of inputs and outputs a call of `pred` has.
fn pred_arity(pred: &Pred) -> (usize, usize) {
    let ins = pred
        .params
        .iter()
        .filter(|p| p.mode == PredMode::In)
        .count();
    (
        ins,
        pred.params.len() - ins + usize::from(pred.result.is_some()),
    )
}

impl Visitor for Validator<'_> {
    fn enter_body(&mut self, b: &Body<'_>) {
        let at = b.place();
        let mut frame = Frame::with_params(b.frame_size(), 0);
        match b {
            Body::TrpRule { def, .. } => {
                frame = Frame::with_params(def.num_regs, def.params.len());
                self.frame_fits(&at, def.num_regs, def.params.len());
            }
            Body::ConceptRule { def, .. } => {
                self.frame_fits(&at, def.num_regs, def.params.len());
                frame = Frame::with_params(def.num_regs, def.params.len());
            }
            Body::Clause { def, clause, .. } => {
                let (ins, outs) = pred_arity(def);
                self.arity(
                    &format!("{at}, inputs"),
                    &def.name,
                    ins,
                    clause.inputs.len(),
                );
                self.arity(
                    &format!("{at}, outputs"),
                    &def.name,
                    outs,
                    clause.outputs.len(),
                );
                for r in &clause.inputs {
                    self.write(&at, *r, &mut frame);
                }
            }
        }
        self.frames = vec![frame];
        self.places = vec![at];
    }

    fn op(&mut self, _b: &Body<'_>, index: usize, op: &Op) {
        let place = self.places.last().cloned().unwrap_or_default();
        self.at = format!("{place}, op {index}");
        let at = self.at.clone();
        let mut frame = self
            .frames
            .pop()
            .unwrap_or_else(|| Frame::with_params(0, 0));
        self.check_op(&at, op, &mut frame);
        self.frames.push(frame);
    }

    fn enter_not(&mut self) {
        // Bindings made inside a negation are not visible after it.
        let inside = self
            .frames
            .last()
            .cloned()
            .unwrap_or_else(|| Frame::with_params(0, 0));
        self.frames.push(inside);
        self.places.push(format!("{} (not)", self.at));
    }

    fn leave_not(&mut self) {
        self.frames.pop();
        self.places.pop();
    }

    fn leave_body(&mut self, b: &Body<'_>) {
        let at = b.place();
        let frame = self
            .frames
            .pop()
            .unwrap_or_else(|| Frame::with_params(0, 0));
        match b {
            Body::TrpRule { rule, .. } => match &rule.kind {
                RuleKind::Goal => {}
                RuleKind::Action(ActionTarget::Primitive(Action::Nil)) => {
                    self.error(&at, "`nil` is not an action; use a goal rule".into());
                }
                RuleKind::Action(ActionTarget::Primitive(_)) => {}
                RuleKind::Action(ActionTarget::Trp { trp: callee, args }) => {
                    let at = format!("{at}, action");
                    match self.program.trp(*callee) {
                        Some(t) => self.arity(&at, &t.name, t.params.len(), args.len()),
                        None => self.error(&at, format!("no TRP {}", callee.0)),
                    }
                    for a in args {
                        self.read(&at, a, &frame);
                    }
                }
            },
            Body::ConceptRule { rule, .. } => {
                self.read(&format!("{at}, value"), &rule.value, &frame);
            }
            Body::Clause { clause, .. } => {
                for o in &clause.outputs {
                    self.read(&format!("{at}, outputs"), o, &frame);
                }
            }
        }
        self.frames.clear();
        self.places.clear();
    }
}

/// Which registers of a frame are bound at a point of a condition.
#[derive(Clone)]
struct Frame {
    bound: Vec<bool>,
}

impl Frame {
    fn with_params(size: u32, params: usize) -> Self {
        let mut bound = vec![false; size as usize];
        for b in bound.iter_mut().take(params) {
            *b = true;
        }
        Frame { bound }
    }
}

/// The structural check as a visitor of the one traversal: a stack of bound-register sets, one
/// per open `not`, and where each op is, for messages.
struct Validator<'p> {
    program: &'p Program,
    errors: Vec<IrError>,
    frames: Vec<Frame>,
    /// `trp t, rule 0`, then `trp t, rule 0, op 1 (not)` inside a negation.
    places: Vec<String>,
    /// The current op.
    at: String,
}

impl Validator<'_> {
    fn error(&mut self, at: &str, message: String) {
        self.errors.push(IrError {
            at: at.to_string(),
            message,
        });
    }

    fn frame_fits(&mut self, at: &str, size: u32, params: usize) {
        if (size as usize) < params {
            self.error(
                at,
                format!("frame of {size} registers cannot hold {params} parameters"),
            );
        }
    }

    fn arity(&mut self, at: &str, name: &str, expected: usize, got: usize) {
        if expected != got {
            self.error(at, format!("`{name}` takes {expected}, given {got}"));
        }
    }

    fn read(&mut self, at: &str, operand: &Operand, frame: &Frame) {
        if let Operand::Reg(r) = operand {
            match frame.bound.get(r.0 as usize) {
                None => self.error(at, format!("register {} is outside the frame", r.0)),
                Some(false) => {
                    self.error(at, format!("register {} is read before it is written", r.0))
                }
                Some(true) => {}
            }
        }
    }

    fn write(&mut self, at: &str, reg: Reg, frame: &mut Frame) {
        match frame.bound.get_mut(reg.0 as usize) {
            Some(b) => *b = true,
            None => self.error(at, format!("register {} is outside the frame", reg.0)),
        }
    }

    /// A constant given where a value of `ty` is due must be one (registers are not typed in
    /// the IR; the checker has seen to them).
    fn constant_kind(&mut self, at: &str, operand: &Operand, ty: NavType) {
        let Operand::Const(v) = operand else { return };
        let fits = matches!(
            (ty, v),
            (NavType::State, Value::State)
                | (NavType::Landmark, Value::Landmark(_))
                | (NavType::Meters | NavType::Radians, Value::Num(_))
                | (NavType::LandmarkKind, Value::Kind(_))
        );
        if !fits {
            self.error(at, format!("constant {v:?} where a {} is due", ty.name()));
        }
    }

    fn builtin_inputs(&mut self, at: &str, builtin: Builtin, given: usize) {
        let expected = builtin.signature().input_count();
        self.arity(at, builtin.name(), expected, given);
    }

    /// One op against the registers bound before it (a `not`'s inner ops are visited after).
    fn check_op(&mut self, at: &str, op: &Op, frame: &mut Frame) {
        let p = self.program;
        match op {
            Op::CallBuiltin {
                builtin,
                inputs,
                outputs,
            } => {
                if builtin.is_generator() {
                    self.error(
                        at,
                        format!("`{}` is a generator: use ForEachLandmark", builtin.name()),
                    );
                }
                self.builtin_inputs(at, *builtin, inputs.len());
                let wanted = builtin
                    .signature()
                    .params
                    .iter()
                    .filter(|p| p.mode == NavMode::In);
                for (input, param) in inputs.iter().zip(wanted) {
                    self.constant_kind(at, input, param.ty);
                }
                let outs = builtin.signature().output_count();
                self.arity(at, builtin.name(), outs, outputs.len());
                self.reads_then_writes(at, inputs, outputs, frame);
            }
            Op::ForEachLandmark { state, out } => {
                self.constant_kind(at, state, NavType::State);
                self.read(at, state, frame);
                self.write(at, *out, frame);
            }
            Op::CallPred {
                pred,
                inputs,
                outputs,
            } => {
                match p.pred(*pred) {
                    Some(d) => {
                        let ins = d.params.iter().filter(|p| p.mode == PredMode::In).count();
                        let outs = d.params.len() - ins + usize::from(d.result.is_some());
                        self.arity(at, &d.name, ins, inputs.len());
                        self.arity(at, &d.name, outs, outputs.len());
                    }
                    None => self.error(at, format!("no predicate {}", pred.0)),
                }
                self.reads_then_writes(at, inputs, outputs, frame);
            }
            Op::EvalConcept { concept, args, out } => {
                match p.concept(*concept) {
                    Some(c) => self.arity(at, &c.name, c.params.len(), args.len()),
                    None => self.error(at, format!("no concept {}", concept.0)),
                }
                self.reads_then_writes(at, args, std::slice::from_ref(out), frame);
            }
            Op::EvalTrp { trp, args, out } => {
                match p.trp(*trp) {
                    Some(t) => self.arity(at, &t.name, t.params.len(), args.len()),
                    None => self.error(at, format!("no TRP {}", trp.0)),
                }
                self.reads_then_writes(at, args, std::slice::from_ref(out), frame);
            }
            Op::Compare { lhs, rhs, .. } => {
                self.read(at, lhs, frame);
                self.read(at, rhs, frame);
            }
            Op::Move { dst, src } => {
                self.read(at, src, frame);
                self.write(at, *dst, frame);
            }
            Op::Not(_) => {}
            Op::Memo { slot, outputs } => {
                match p.memo_slot(*slot) {
                    Some(s) => self.arity(at, "memo slot", s.call.output_count(), outputs.len()),
                    None => self.error(at, format!("no memo slot {}", slot.0)),
                }
                self.reads_then_writes(at, &[], outputs, frame);
            }
        }
    }

    fn reads_then_writes(
        &mut self,
        at: &str,
        inputs: &[Operand],
        outputs: &[Reg],
        frame: &mut Frame,
    ) {
        for i in inputs {
            self.read(at, i, frame);
        }
        for o in outputs {
            self.write(at, *o, frame);
        }
    }
}
