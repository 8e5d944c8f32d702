//! The typing half of the IR's contract: every register a body uses has a static type
//! ([`Rule::regs`] and the like), and every op reads and writes values of the types its callee
//! declares. Built on the one traversal ([`super::visit`]); lowering's output passes it (the
//! tests hold it to that, on the examples and on random checked programs), so a code generator
//! can declare each register as a typed local variable.

use super::visit::{self, Body, Visitor};
use super::*;

impl Program {
    /// Check that every register used is typed and every op agrees with those types; all
    /// breaches found.
    pub fn check_types(&self) -> Result<(), Vec<IrError>> {
        let mut t = Typer {
            program: self,
            errors: Vec::new(),
            at: String::new(),
        };
        visit::walk(self, &mut t);
        if t.errors.is_empty() {
            Ok(())
        } else {
            Err(t.errors)
        }
    }
}

struct Typer<'p> {
    program: &'p Program,
    errors: Vec<IrError>,
    at: String,
}

/// Numbers of any unit agree with a unitless constant; otherwise types must be equal.
fn agree(want: RegType, got: RegType) -> bool {
    want == got
        || (want.is_numeric() && got == RegType::Real)
        || (got.is_numeric() && want == RegType::Real)
}

impl Typer<'_> {
    fn error(&mut self, message: String) {
        self.errors.push(IrError {
            at: self.at.clone(),
            message,
        });
    }

    fn reg(&mut self, b: &Body<'_>, r: Reg) -> Option<RegType> {
        let t = b.regs().get(r.0 as usize).copied();
        if t.is_none() {
            self.error(format!("register {} has no type", r.0));
        }
        t
    }

    fn operand(&mut self, b: &Body<'_>, o: &Operand) -> Option<RegType> {
        match o {
            Operand::Reg(r) => self.reg(b, *r),
            Operand::Const(v) => Some(v.ty()),
        }
    }

    fn expect(&mut self, what: &str, want: RegType, got: RegType) {
        if !agree(want, got) {
            self.error(format!("{what} is {got:?} where {want:?} is due"));
        }
    }
}

impl Visitor for Typer<'_> {
    fn enter_body(&mut self, b: &Body<'_>) {
        self.at = b.place();
        if b.regs().len() > b.frame_size() as usize {
            self.error(format!(
                "{} register types for a frame of {}",
                b.regs().len(),
                b.frame_size()
            ));
        }
        let params: &[Param] = match b {
            Body::TrpRule { def, .. } => &def.params,
            Body::ConceptRule { def, .. } => &def.params,
            Body::Clause { .. } => &[],
        };
        for (i, p) in params.iter().enumerate() {
            if let Some(t) = self.reg(b, Reg(i as u32)) {
                self.expect(&format!("parameter `{}`", p.name), p.ty, t);
            }
        }
        if let Body::Clause { def, clause, .. } = b {
            let ins = def.params.iter().filter(|q| q.mode == PredMode::In);
            for (r, q) in clause.inputs.iter().zip(ins) {
                if let Some(t) = self.reg(b, *r) {
                    self.expect(&format!("input `{}`", q.name), q.ty, t);
                }
            }
        }
    }

    fn op(&mut self, b: &Body<'_>, index: usize, op: &Op) {
        let place = b.place();
        self.at = format!("{place}, op {index}");
        let Some(types) = self.program.op_types(op) else {
            return; // a dangling index: the structural check (validate) reports it
        };
        let reads: Vec<Option<RegType>> = op.reads().map(|o| self.operand(b, o)).collect();
        let writes: Vec<Option<RegType>> = op.writes().iter().map(|r| self.reg(b, *r)).collect();
        for (i, (want, got)) in types.reads.iter().zip(&reads).enumerate() {
            if let (Some(w), Some(g)) = (want, got) {
                self.expect(&format!("input {i}"), *w, *g);
            }
        }
        for (i, (want, got)) in types.writes.iter().zip(&writes).enumerate() {
            if let Some(g) = got {
                self.expect(&format!("output {i}"), *want, *g);
            }
        }
        match (op, reads.as_slice(), writes.as_slice()) {
            (Op::Compare { op: cmp, .. }, [Some(l), Some(r)], _) => {
                if !agree(*l, *r) {
                    self.error(format!("compares {l:?} with {r:?}"));
                } else if !(matches!(cmp, CmpOp::Eq | CmpOp::Ne)
                    || (l.is_numeric() && r.is_numeric()))
                {
                    self.error(format!("orders values of type {l:?}"));
                }
            }
            (Op::Move { .. }, [Some(src)], [Some(dst)]) => {
                self.expect("the moved value", *dst, *src)
            }
            _ => {}
        }
        self.at = place;
    }

    fn leave_body(&mut self, b: &Body<'_>) {
        self.at = format!("{}, after", b.place());
        let after: Vec<Option<RegType>> =
            b.reads_after().iter().map(|o| self.operand(b, o)).collect();
        let want: Vec<RegType> = match b {
            Body::TrpRule { rule, .. } => match &rule.kind {
                RuleKind::Action(ActionTarget::Trp { trp, .. }) => self
                    .program
                    .trp(*trp)
                    .map(|t| t.params.iter().map(|p| p.ty).collect())
                    .unwrap_or_default(),
                _ => Vec::new(),
            },
            Body::ConceptRule { def, .. } => vec![def.result],
            Body::Clause { def, .. } => def
                .params
                .iter()
                .filter(|q| q.mode == PredMode::Out)
                .map(|q| q.ty)
                .chain(def.result)
                .collect(),
        };
        for (i, (w, g)) in want.iter().zip(&after).enumerate() {
            if let Some(g) = g {
                self.expect(&format!("value {i}"), *w, *g);
            }
        }
    }
}
