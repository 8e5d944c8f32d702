//! Lowering: a checked program to the decision IR ([`crate::ir::Program`]).
//!
//! Runs only when checking found no errors. Every name becomes an index (TRPs, concepts,
//! clause-defined predicates, user enums; `nav` predicates become [`Builtin`]s), `deg` literals
//! become radians, variables become registers of their rule's frame, `landmark(S, L)` becomes
//! a loop ([`Op::ForEachLandmark`]) and an output into an already-bound variable becomes a fresh
//! register plus an equality test. Parameter registers are never written, which is what
//! [`Program::memoize`] relies on to share tick-invariant calls (run at the end).
//!
//! Every register gets a static type ([`ir::Rule::regs`]) from the checked signatures: a
//! parameter its declared type, a call's output the type of the parameter it binds, `X = t`
//! the type of `t`.
//!
//! Lowering trusts the checker but never panics: a name it cannot resolve, or a register it
//! cannot type (neither happens after a clean check), lowers to a condition that fails.

use crate::diagnostics::SourceFiles;
use crate::ir::{
    self, ActionTarget, ConceptId, ConceptRule, Cond, EnumId, Op, Operand, PredClause, PredId,
    PredMode, PredParam, Program, Reg, RuleKind, TrpId, Value,
};
use crate::load::{Loaded, ModuleId, ModuleKind};
use crate::symbols::{CheckedType, DefId, DefKind, DefSignature, Symbols};
use crate::types::{FastHash, Res, Resolutions};
use std::collections::HashMap;
use trp_grammar::ast::{
    ActionRef, CmpOp, ItemKind, Literal, Mode, PredBody, Span, Term, TrpRuleKind, Unit,
};
use trp_runtime::nav::Builtin;
use trp_runtime::LandmarkKind;

/// What a definition became in the IR.
#[derive(Debug, Clone, Copy)]
enum Target {
    Trp(TrpId),
    Concept(ConceptId),
    Pred(PredId),
    Builtin(Builtin),
    Enum(EnumId),
    LandmarkKind,
}

pub fn lower(
    loaded: &Loaded,
    symbols: &Symbols,
    res: &Resolutions,
    files: &SourceFiles,
) -> Program {
    let mut targets: HashMap<DefId, Target, FastHash> = HashMap::default();
    let mut counts = [0u32; 4];
    for id in symbols.ids() {
        let def = symbols.def(id);
        let nav = loaded.modules[def.module].kind == ModuleKind::Nav;
        let t = match def.kind {
            DefKind::Enum if nav && def.name == "LandmarkKind" => Target::LandmarkKind,
            DefKind::Enum => Target::Enum(EnumId(bump(&mut counts[0]))),
            DefKind::Trp => Target::Trp(TrpId(bump(&mut counts[1]))),
            DefKind::Concept => Target::Concept(ConceptId(bump(&mut counts[2]))),
            DefKind::Pred => Target::Pred(PredId(bump(&mut counts[3]))),
            DefKind::ExternPred => match Builtin::from_name(&def.name) {
                Some(b) => Target::Builtin(b),
                None => continue,
            },
        };
        targets.insert(id, t);
    }
    let lw = Lowerer {
        loaded,
        symbols,
        res,
        files,
        targets,
    };
    let mut program = Program::default();
    for id in symbols.ids() {
        let def = symbols.def(id);
        let module = &loaded.modules[def.module];
        let Some(item) = module.ast.items.get(def.item) else {
            continue;
        };
        let sig = symbols.sig(id);
        match (&item.kind, lw.targets.get(&id)) {
            (ItemKind::Enum(_), Some(Target::Enum(_))) => program.enums.push(ir::Enum {
                name: def.name.clone(),
                variants: symbols.variants[id.index()]
                    .iter()
                    .map(|(n, _)| n.clone())
                    .collect(),
            }),
            (ItemKind::Trp(t), Some(Target::Trp(_))) => {
                let mut frame_max = sig.params.len() as u32;
                let mut rules = Vec::new();
                for rule in &t.rules {
                    let mut f = Frame::new(def.module, sig, lw.param_types(sig));
                    let (kind, mut cond) = match &rule.kind {
                        TrpRuleKind::Goal { condition } => {
                            (RuleKind::Goal, lw.cond(&mut f, condition))
                        }
                        TrpRuleKind::Action { action, condition } => {
                            let mut cond = lw.cond(&mut f, condition);
                            let target = lw.action(&mut f, action, sig, &mut cond);
                            (RuleKind::Action(target), cond)
                        }
                    };
                    frame_max = frame_max.max(f.next);
                    let regs = f.finish(&mut cond);
                    rules.push(ir::Rule {
                        kind,
                        cond,
                        regs,
                        source: lw.source(def.module, rule.span),
                    });
                }
                program.trps.push(ir::Trp {
                    name: def.name.clone(),
                    params: lw.params(sig),
                    num_regs: frame_max,
                    rules,
                    source: lw.header(def.module, item.span),
                });
            }
            (ItemKind::Concept(c), Some(Target::Concept(_))) => {
                let mut frame_max = sig.params.len() as u32;
                let mut rules = Vec::new();
                let result = sig.result.map(|t| lw.ty(t));
                for rule in &c.rules {
                    let mut f = Frame::new(def.module, sig, lw.param_types(sig));
                    let mut cond = lw.cond(&mut f, &rule.body);
                    let value = lw.operand(&mut f, &rule.value, &mut cond.ops, result);
                    frame_max = frame_max.max(f.next);
                    let regs = f.finish(&mut cond);
                    rules.push(ConceptRule {
                        value,
                        cond,
                        regs,
                        source: lw.source(def.module, rule.span),
                    });
                }
                program.concepts.push(ir::Concept {
                    name: def.name.clone(),
                    params: lw.params(sig),
                    result: lw.ty(sig.result.unwrap_or(CheckedType::Real)),
                    num_regs: frame_max,
                    rules,
                    source: lw.header(def.module, item.span),
                });
            }
            (ItemKind::Pred(p), Some(Target::Pred(_))) => {
                let PredBody::Clauses { clauses, .. } = &p.body else {
                    continue;
                };
                let mut out = Vec::new();
                for clause in clauses {
                    out.push(lw.clause(def.module, sig, clause));
                }
                program.preds.push(ir::Pred {
                    name: def.name.clone(),
                    params: sig
                        .params
                        .iter()
                        .map(|p| PredParam {
                            name: p.name.clone(),
                            mode: if p.mode == Mode::Out {
                                PredMode::Out
                            } else {
                                PredMode::In
                            },
                            ty: lw.ty(p.ty),
                        })
                        .collect(),
                    result: sig.result.map(|t| lw.ty(t)),
                    clauses: out,
                    source: lw.header(def.module, item.span),
                });
            }
            _ => {}
        }
    }
    program.memoize();
    program
}

/// `text` with every run of whitespace collapsed to one space, trimmed.
fn one_line(text: &str) -> String {
    // Most rules are one line with single spaces already: a byte scan instead of the
    // Unicode-aware split (it was a tenth of lowering's instructions on 10,000 rules).
    let b = text.as_bytes();
    let plain = text.is_ascii()
        && b.first() != Some(&b' ')
        && b.last() != Some(&b' ')
        && !b.windows(2).any(|w| w == b"  ")
        && !b.iter().any(|&c| c != b' ' && c.is_ascii_whitespace());
    if plain {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len());
    for word in text.split_whitespace() {
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(word);
    }
    out
}

fn bump(n: &mut u32) -> u32 {
    let v = *n;
    *n += 1;
    v
}

/// Registers of one rule or clause.
struct Frame<'a> {
    module: ModuleId,
    /// Variables by name, borrowed from the syntax tree (no allocation per variable).
    vars: HashMap<&'a str, Reg, FastHash>,
    next: u32,
    /// The type of each register so far (`None`: lowering could not tell).
    types: Vec<Option<ir::RegType>>,
}

impl<'a> Frame<'a> {
    fn new(module: ModuleId, sig: &'a DefSignature, params: Vec<ir::RegType>) -> Self {
        let vars = sig
            .params
            .iter()
            .enumerate()
            .map(|(i, p)| (p.name.as_str(), Reg(i as u32)))
            .collect();
        Frame {
            module,
            vars,
            next: sig.params.len() as u32,
            types: params.into_iter().map(Some).collect(),
        }
    }

    fn fresh(&mut self, ty: Option<ir::RegType>) -> Reg {
        let r = Reg(self.next);
        self.next += 1;
        self.types.push(ty);
        r
    }

    fn reg_ty(&self, r: Reg) -> Option<ir::RegType> {
        self.types.get(r.0 as usize).copied().flatten()
    }

    /// The type of what an operand reads.
    fn operand_ty(&self, o: &Operand) -> Option<ir::RegType> {
        match o {
            Operand::Reg(r) => self.reg_ty(*r),
            Operand::Const(v) => Some(v.ty()),
        }
    }

    /// The registers' types; a register without one makes `cond` fail (see the module docs).
    fn finish(&self, cond: &mut Cond) -> Vec<ir::RegType> {
        if self.types.iter().any(Option::is_none) {
            cond.ops.push(fail_op());
        }
        self.types
            .iter()
            .map(|t| t.unwrap_or(ir::RegType::Bool))
            .collect()
    }
}

struct Lowerer<'a> {
    loaded: &'a Loaded,
    symbols: &'a Symbols,
    res: &'a Resolutions,
    files: &'a SourceFiles,
    targets: HashMap<DefId, Target, FastHash>,
}

/// A condition that never holds (for names lowering cannot place; the checker prevents them).
fn fail_op() -> Op {
    Op::Compare {
        lhs: Operand::Const(Value::Bool(true)),
        op: CmpOp::Eq,
        rhs: Operand::Const(Value::Bool(false)),
    }
}

impl<'a> Lowerer<'a> {
    fn ty(&self, t: CheckedType) -> ir::RegType {
        match t {
            CheckedType::State => ir::RegType::State,
            CheckedType::Landmark => ir::RegType::Landmark,
            CheckedType::Pose => ir::RegType::Pose,
            CheckedType::Point => ir::RegType::Point,
            CheckedType::Meters => ir::RegType::Meters,
            CheckedType::Radians => ir::RegType::Radians,
            CheckedType::Real | CheckedType::Error => ir::RegType::Real,
            CheckedType::Bool => ir::RegType::Bool,
            CheckedType::Action => ir::RegType::Action,
            CheckedType::Enum(d) => match self.targets.get(&d) {
                Some(Target::Enum(e)) => ir::RegType::Enum(*e),
                _ => ir::RegType::LandmarkKind,
            },
        }
    }

    fn param_types(&self, sig: &DefSignature) -> Vec<ir::RegType> {
        sig.params.iter().map(|p| self.ty(p.ty)).collect()
    }

    /// The type of a value written as `t` (a number's unit is its type).
    fn term_ty(&self, f: &Frame<'a>, t: &Term, read_as: &Operand) -> Option<ir::RegType> {
        match t {
            Term::Number { unit, .. } => Some(match unit {
                Some(Unit::M) => ir::RegType::Meters,
                Some(Unit::Rad | Unit::Deg) => ir::RegType::Radians,
                None => ir::RegType::Real,
            }),
            _ => f.operand_ty(read_as),
        }
    }

    fn params(&self, sig: &DefSignature) -> Vec<ir::Param> {
        sig.params
            .iter()
            .map(|p| ir::Param {
                name: p.name.clone(),
                ty: self.ty(p.ty),
            })
            .collect()
    }

    /// The rule's text on one line, and where it starts.
    fn source(&self, module: ModuleId, span: Span) -> ir::Source {
        let m = &self.loaded.modules[module];
        let text = self.files.source(m.file).get(span.range()).unwrap_or("");
        ir::Source {
            file: self.files.name(m.file).to_string(),
            line: self.files.line_col(m.file, span.start as usize).0 as u32,
            text: one_line(text),
        }
    }

    /// A definition's header: its text up to the opening brace.
    fn header(&self, module: ModuleId, item: Span) -> ir::Source {
        let m = &self.loaded.modules[module];
        let full = self.files.source(m.file).get(item.range()).unwrap_or("");
        let cut = full.find('{').unwrap_or(full.len());
        let head = Span::new(item.start as usize, item.start as usize + cut);
        self.source(module, head)
    }

    fn cond(&self, f: &mut Frame<'a>, body: &'a [Literal]) -> Cond {
        let mut ops = Vec::new();
        for lit in body {
            self.literal(f, lit, &mut ops);
        }
        Cond { ops }
    }

    fn literal(&self, f: &mut Frame<'a>, lit: &'a Literal, ops: &mut Vec<Op>) {
        match lit {
            Literal::Call { name, args, .. } => {
                let Some(def) = self.res.def(f.module, name) else {
                    ops.push(fail_op());
                    return;
                };
                let outs = self.call(f, def, args, ops, false);
                debug_assert!(outs.is_none());
            }
            Literal::Compare { lhs, op, rhs, .. } => {
                if *op == CmpOp::Eq {
                    for (var, other) in [(lhs, rhs), (rhs, lhs)] {
                        if let Term::Var(v) = var {
                            if !f.vars.contains_key(v.name.as_str()) {
                                let src = self.operand(f, other, ops, None);
                                let dst = f.fresh(self.term_ty(f, other, &src));
                                f.vars.insert(&v.name, dst);
                                ops.push(Op::Move { dst, src });
                                return;
                            }
                        }
                    }
                }
                let l = self.operand(f, lhs, ops, None);
                let want = self.term_ty(f, lhs, &l);
                let r = self.operand(f, rhs, ops, want);
                ops.push(Op::Compare {
                    lhs: l,
                    op: *op,
                    rhs: r,
                });
            }
            Literal::Not { body, .. } => {
                let saved = f.vars.clone();
                let inner = self.cond(f, body);
                f.vars = saved;
                ops.push(Op::Not(inner));
            }
        }
    }

    /// Emit a call; returns the register of its result when `want_result`.
    fn call(
        &self,
        f: &mut Frame<'a>,
        def: DefId,
        args: &'a [Term],
        ops: &mut Vec<Op>,
        want_result: bool,
    ) -> Option<Reg> {
        let sig = self.symbols.sig(def);
        let mut inputs = Vec::new();
        let mut out_terms: Vec<(&Term, ir::RegType)> = Vec::new();
        for (a, p) in args.iter().zip(&sig.params) {
            if p.mode == Mode::Out {
                out_terms.push((a, self.ty(p.ty)));
            } else {
                inputs.push(self.operand(f, a, ops, Some(self.ty(p.ty))));
            }
        }
        // Outputs go to fresh registers; binding a variable that is already bound becomes a test.
        let mut outputs = Vec::new();
        // Constants and calls in output positions are compared after the call.
        let mut tests: Vec<(Reg, &Term)> = Vec::new();
        for &(t, ty) in &out_terms {
            let r = f.fresh(Some(ty));
            outputs.push(r);
            match t {
                Term::Var(v) if !f.vars.contains_key(v.name.as_str()) => {
                    f.vars.insert(&v.name, r);
                }
                Term::Wildcard { .. } => {}
                other => tests.push((r, other)),
            }
        }
        let result = match sig.result {
            Some(t) if want_result => {
                let r = f.fresh(Some(self.ty(t)));
                outputs.push(r);
                Some(r)
            }
            _ => None,
        };
        match self.targets.get(&def) {
            Some(Target::Builtin(Builtin::Landmark)) => match (inputs.first(), outputs.first()) {
                (Some(&state), Some(&out)) => ops.push(Op::ForEachLandmark { state, out }),
                _ => ops.push(fail_op()),
            },
            Some(Target::Builtin(b)) => ops.push(Op::CallBuiltin {
                builtin: *b,
                inputs,
                outputs,
            }),
            Some(Target::Pred(p)) => ops.push(Op::CallPred {
                pred: *p,
                inputs,
                outputs,
            }),
            Some(Target::Concept(c)) => match result {
                Some(out) => ops.push(Op::EvalConcept {
                    concept: *c,
                    args: inputs,
                    out,
                }),
                None => ops.push(fail_op()),
            },
            Some(Target::Trp(t)) => match result {
                Some(out) => ops.push(Op::EvalTrp {
                    trp: *t,
                    args: inputs,
                    out,
                }),
                None => ops.push(fail_op()),
            },
            _ => ops.push(fail_op()),
        }
        for (r, expected) in tests {
            let rhs = self.operand(f, expected, ops, f.reg_ty(r));
            ops.push(Op::Compare {
                lhs: Operand::Reg(r),
                op: CmpOp::Eq,
                rhs,
            });
        }
        result
    }

    /// A term that is read: a register or a constant (calls are emitted first). `expected`
    /// types a register the term cannot (an unbound variable, which checking rejects).
    fn operand(
        &self,
        f: &mut Frame<'a>,
        t: &'a Term,
        ops: &mut Vec<Op>,
        expected: Option<ir::RegType>,
    ) -> Operand {
        match t {
            Term::Var(v) => match f.vars.get(v.name.as_str()) {
                Some(r) => Operand::Reg(*r),
                None => {
                    let r = f.fresh(expected);
                    f.vars.insert(&v.name, r);
                    Operand::Reg(r)
                }
            },
            Term::Wildcard { .. } => Operand::Reg(f.fresh(expected)),
            Term::Number { .. } | Term::Symbol(_) => Operand::Const(self.constant(f.module, t)),
            Term::Call { name, args, .. } => match self.res.def(f.module, name) {
                Some(def) => match self.call(f, def, args, ops, true) {
                    Some(r) => Operand::Reg(r),
                    None => Operand::Reg(f.fresh(expected)),
                },
                None => {
                    ops.push(fail_op());
                    Operand::Reg(f.fresh(expected))
                }
            },
        }
    }

    fn constant(&self, module: ModuleId, t: &Term) -> Value {
        match t {
            Term::Number { value, unit, .. } => Value::Num(match unit {
                Some(Unit::Deg) => value.to_radians(),
                _ => *value,
            }),
            Term::Symbol(s) => match self.res.of(module, s) {
                Some(Res::Action(a)) => Value::Action(a),
                Some(Res::Bool(b)) => Value::Bool(b),
                Some(Res::Variant(e, i)) => match self.targets.get(&e) {
                    Some(Target::Enum(id)) => Value::Enum(*id, i),
                    // The nav enum `LandmarkKind`: by name, so the order in nav.trp is free.
                    _ => self.symbols.variants[e.index()]
                        .get(i as usize)
                        .and_then(|(name, _)| LandmarkKind::from_name(name))
                        .map_or(Value::Bool(false), Value::Kind),
                },
                _ => Value::Bool(false),
            },
            _ => Value::Bool(false),
        }
    }

    fn action(
        &self,
        f: &mut Frame<'a>,
        action: &'a ActionRef,
        own: &DefSignature,
        cond: &mut Cond,
    ) -> ActionTarget {
        match self.res.of(f.module, &action.name) {
            Some(Res::Action(a)) => ActionTarget::Primitive(a),
            Some(Res::Def(def)) => {
                let Some(Target::Trp(trp)) = self.targets.get(&def).copied() else {
                    return ActionTarget::Primitive(trp_runtime::Action::Stop);
                };
                let callee = self.symbols.sig(def);
                let args = match &action.args {
                    Some(args) => args
                        .iter()
                        .enumerate()
                        .map(|(i, a)| {
                            let want = callee.params.get(i).map(|p| self.ty(p.ty));
                            self.operand(f, a, &mut cond.ops, want)
                        })
                        .collect(),
                    None => (0..own.params.len() as u32)
                        .map(|i| Operand::Reg(Reg(i)))
                        .collect(),
                };
                ActionTarget::Trp { trp, args }
            }
            _ => ActionTarget::Primitive(trp_runtime::Action::Stop),
        }
    }

    fn clause(
        &self,
        module: ModuleId,
        sig: &'a DefSignature,
        clause: &'a trp_grammar::ast::Clause,
    ) -> PredClause {
        let mut f = Frame {
            module,
            vars: HashMap::default(),
            next: 0,
            types: Vec::new(),
        };
        let mut inputs = Vec::new();
        let mut prologue = Vec::new();
        for (arg, p) in clause.args.iter().zip(&sig.params) {
            if p.mode == Mode::Out {
                continue;
            }
            let r = f.fresh(Some(self.ty(p.ty)));
            inputs.push(r);
            match arg {
                Term::Var(v) => match f.vars.get(v.name.as_str()) {
                    Some(&prev) => prologue.push(Op::Compare {
                        lhs: Operand::Reg(r),
                        op: CmpOp::Eq,
                        rhs: Operand::Reg(prev),
                    }),
                    None => {
                        f.vars.insert(&v.name, r);
                    }
                },
                Term::Wildcard { .. } => {}
                other => {
                    let c = self.constant(module, other);
                    prologue.push(Op::Compare {
                        lhs: Operand::Reg(r),
                        op: CmpOp::Eq,
                        rhs: Operand::Const(c),
                    });
                }
            }
        }
        let mut body = self.cond(&mut f, &clause.body);
        prologue.append(&mut body.ops);
        let mut ops = prologue;
        let mut outputs = Vec::new();
        for (arg, p) in clause.args.iter().zip(&sig.params) {
            if p.mode == Mode::Out {
                let want = Some(self.ty(p.ty));
                outputs.push(self.operand(&mut f, arg, &mut ops, want));
            }
        }
        if let Some(r) = &clause.result {
            let want = sig.result.map(|t| self.ty(t));
            outputs.push(self.operand(&mut f, r, &mut ops, want));
        }
        let mut body = Cond { ops };
        let regs = f.finish(&mut body);
        PredClause {
            num_regs: f.next,
            inputs,
            body,
            outputs,
            regs,
            source: self.source(module, clause.span),
        }
    }
}

#[cfg(test)]
mod one_line_tests {
    use super::one_line;
    use proptest::prelude::*;

    proptest! {
        /// The fast path gives what the general one gives.
        #[test]
        fn one_line_is_the_words_joined_by_single_spaces(
            text in "[a-z :(),.\t\n\u{a0}\u{e9}]{0,40}",
        ) {
            let words: Vec<&str> = text.split_whitespace().collect();
            prop_assert_eq!(one_line(&text), words.join(" "));
        }
    }
}
