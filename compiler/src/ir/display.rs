//! A readable listing of the IR (`impl Display for Program`), for debugging lowering and for
//! golden tests: one line per definition, rule and op, registers as `r0`, `r1`, ..., each body
//! line ending with its registers' types in the alternate form (`{:#}`). Built on the one
//! traversal ([`super::visit`]).
//!
//! ```text
//! trp 0 wander(S: State), 5 regs  (examples/nav/wander.trp:17)
//!   rule 1 turn_left  (line 20)  [r0 State, r1 Zone, r2 Landmark, r3 Meters, r4 Radians]
//!     memo 1 -> r1
//!     r1 = Zone::obstacle
//! ```

use super::visit::{self, Body, Def, Visitor};
use super::*;
use std::fmt::{self, Display, Formatter, Write};

impl Display for Program {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let p = Printer { program: self };
        for (i, e) in self.enums.iter().enumerate() {
            writeln!(f, "enum {i} {} {{ {} }}", e.name, e.variants.join(", "))?;
        }
        for (i, slot) in self.memo_slots.iter().enumerate() {
            writeln!(f, "memo {i} = {}", p.memo_call(&slot.call))?;
        }
        let mut listing = Listing {
            p,
            out: String::new(),
            indent: 4,
            types: f.alternate(),
        };
        visit::walk(self, &mut listing);
        f.write_str(&listing.out)
    }
}

/// The listing as a visitor of the one traversal: a definition's header before its first
/// body, a line per body, a line per op, `not` blocks indented.
struct Listing<'p> {
    p: Printer<'p>,
    out: String,
    indent: usize,
    /// `{:#}`: end each body line with its registers' types.
    types: bool,
}

impl Listing<'_> {
    fn header(&mut self, d: Def<'_>) -> fmt::Result {
        let p = &self.p;
        match d {
            Def::Concept(concept, def) => writeln!(
                self.out,
                "concept {} {}({}) -> {}, {} regs  ({}:{})",
                concept.0,
                def.name,
                p.params(&def.params),
                p.ty(def.result),
                def.num_regs,
                def.source.file,
                def.source.line
            ),
            Def::Pred(pred, def) => {
                let params: Vec<String> = def
                    .params
                    .iter()
                    .map(|q| {
                        let mode = if q.mode == PredMode::Out { '-' } else { '+' };
                        format!("{mode}{}: {}", q.name, p.ty(q.ty))
                    })
                    .collect();
                let result = def
                    .result
                    .map(|t| format!(" -> {}", p.ty(t)))
                    .unwrap_or_default();
                writeln!(
                    self.out,
                    "pred {} {}({}){result}  ({}:{})",
                    pred.0,
                    def.name,
                    params.join(", "),
                    def.source.file,
                    def.source.line
                )
            }
            Def::Trp(trp, def) => writeln!(
                self.out,
                "trp {} {}({}), {} regs  ({}:{})",
                trp.0,
                def.name,
                p.params(&def.params),
                def.num_regs,
                def.source.file,
                def.source.line
            ),
        }
    }

    fn body_line(&mut self, b: &Body<'_>) -> fmt::Result {
        let p = &self.p;
        let types = if self.types {
            p.reg_types(b.regs())
        } else {
            String::new()
        };
        match b {
            Body::ConceptRule { index, rule, .. } => writeln!(
                self.out,
                "  rule {index} => {}  (line {}){types}",
                p.operand(&rule.value),
                rule.source.line
            ),
            Body::Clause { index, clause, .. } => writeln!(
                self.out,
                "  clause {index}, {} regs: in {} out {}  (line {}){types}",
                clause.num_regs,
                p.regs(&clause.inputs),
                p.operands(&clause.outputs),
                clause.source.line
            ),
            Body::TrpRule { index, rule, .. } => {
                let what = match &rule.kind {
                    RuleKind::Goal => "goal".to_string(),
                    RuleKind::Action(ActionTarget::Primitive(a)) => a.name().to_string(),
                    RuleKind::Action(ActionTarget::Trp { trp, args }) => {
                        format!("{}({})", p.trp_name(*trp), p.operands(args))
                    }
                };
                writeln!(
                    self.out,
                    "  rule {index} {what}  (line {}){types}",
                    rule.source.line
                )
            }
        }
    }
}

impl Visitor for Listing<'_> {
    fn enter_def(&mut self, d: Def<'_>) {
        // Writing to a String cannot fail.
        let _ = self.header(d);
    }

    fn enter_body(&mut self, b: &Body<'_>) {
        let _ = self.body_line(b);
        self.indent = 4;
    }

    fn op(&mut self, _b: &Body<'_>, _index: usize, op: &Op) {
        let pad = " ".repeat(self.indent);
        let line = match op {
            Op::Not(_) => "not {".to_string(),
            _ => self.p.op(op),
        };
        let _ = writeln!(self.out, "{pad}{line}");
    }

    fn enter_not(&mut self) {
        self.indent += 2;
    }

    fn leave_not(&mut self) {
        self.indent = self.indent.saturating_sub(2);
        let pad = " ".repeat(self.indent);
        let _ = writeln!(self.out, "{pad}}}");
    }
}

struct Printer<'p> {
    program: &'p Program,
}

impl Printer<'_> {
    fn trp_name(&self, id: TrpId) -> String {
        self.program
            .trp(id)
            .map_or_else(|| format!("trp#{}", id.0), |t| t.name.clone())
    }

    fn concept_name(&self, id: ConceptId) -> String {
        self.program
            .concept(id)
            .map_or_else(|| format!("concept#{}", id.0), |c| c.name.clone())
    }

    fn pred_name(&self, id: PredId) -> String {
        self.program
            .pred(id)
            .map_or_else(|| format!("pred#{}", id.0), |p| p.name.clone())
    }

    fn ty(&self, t: RegType) -> String {
        match t {
            RegType::Enum(id) => self
                .program
                .enum_(id)
                .map_or_else(|| format!("enum#{}", id.0), |e| e.name.clone()),
            other => format!("{other:?}"),
        }
    }

    fn params(&self, params: &[Param]) -> String {
        let list: Vec<String> = params
            .iter()
            .map(|q| format!("{}: {}", q.name, self.ty(q.ty)))
            .collect();
        list.join(", ")
    }

    fn value(&self, v: &Value) -> String {
        match v {
            Value::Num(n) => format!("{n}"),
            Value::Bool(b) => format!("{b}"),
            Value::Action(a) => a.name().to_string(),
            Value::Kind(k) => format!("LandmarkKind::{}", k.name()),
            Value::Landmark(l) => {
                format!("landmark({}, {}, {}, {})", l.dist, l.angle, l.attr, l.kind)
            }
            Value::Pose(p) => format!("pose({}, {}, {})", p.x, p.y, p.theta),
            Value::Point(p) => format!("point({}, {})", p.x, p.y),
            Value::State => "state".to_string(),
            Value::Enum(id, variant) => match self.program.enum_(*id) {
                Some(e) => match e.variants.get(*variant as usize) {
                    Some(name) => format!("{}::{name}", e.name),
                    None => format!("{}::#{variant}", e.name),
                },
                None => format!("enum#{}::#{variant}", id.0),
            },
        }
    }

    fn operand(&self, o: &Operand) -> String {
        match o {
            Operand::Reg(r) => format!("r{}", r.0),
            Operand::Const(v) => self.value(v),
        }
    }

    fn operands(&self, os: &[Operand]) -> String {
        let list: Vec<String> = os.iter().map(|o| self.operand(o)).collect();
        list.join(", ")
    }

    fn regs(&self, rs: &[Reg]) -> String {
        let list: Vec<String> = rs.iter().map(|r| format!("r{}", r.0)).collect();
        if list.is_empty() {
            "()".to_string()
        } else {
            list.join(", ")
        }
    }

    fn values(&self, vs: &[Value]) -> String {
        let list: Vec<String> = vs.iter().map(|v| self.value(v)).collect();
        list.join(", ")
    }

    fn memo_call(&self, call: &MemoCall) -> String {
        match call {
            MemoCall::Builtin { builtin, inputs } => {
                format!("{}({})", builtin.name(), self.values(inputs))
            }
            MemoCall::Concept { concept, args } => {
                format!("{}({})", self.concept_name(*concept), self.values(args))
            }
            MemoCall::Trp { trp, args } => {
                format!("trp {}({})", self.trp_name(*trp), self.values(args))
            }
        }
    }

    /// Register types after a body line: `  [r0 State, r1 Zone]`.
    fn reg_types(&self, regs: &[RegType]) -> String {
        if regs.is_empty() {
            return String::new();
        }
        let list: Vec<String> = regs
            .iter()
            .enumerate()
            .map(|(i, t)| format!("r{i} {}", self.ty(*t)))
            .collect();
        format!("  [{}]", list.join(", "))
    }

    /// One op on one line (`not` blocks are opened and closed by the listing).
    fn op(&self, op: &Op) -> String {
        let mut line = String::new();
        // Writing to a String cannot fail.
        let _ = match op {
            Op::CallBuiltin {
                builtin,
                inputs,
                outputs,
            } => write!(line, "{}({})", builtin.name(), self.operands(inputs)).and_then(|()| {
                if outputs.is_empty() {
                    Ok(())
                } else {
                    write!(line, " -> {}", self.regs(outputs))
                }
            }),
            Op::ForEachLandmark { state, out } => {
                write!(line, "for r{} in landmarks({})", out.0, self.operand(state))
            }
            Op::CallPred {
                pred,
                inputs,
                outputs,
            } => write!(
                line,
                "for solution of {}({})",
                self.pred_name(*pred),
                self.operands(inputs)
            )
            .and_then(|()| {
                if outputs.is_empty() {
                    Ok(())
                } else {
                    write!(line, " -> {}", self.regs(outputs))
                }
            }),
            Op::EvalConcept { concept, args, out } => {
                let name = self.concept_name(*concept);
                write!(line, "r{} <- {name}({})", out.0, self.operands(args))
            }
            Op::EvalTrp { trp, args, out } => {
                let name = self.trp_name(*trp);
                write!(line, "r{} <- trp {name}({})", out.0, self.operands(args))
            }
            Op::Compare { lhs, op, rhs } => write!(
                line,
                "{} {} {}",
                self.operand(lhs),
                op.symbol(),
                self.operand(rhs)
            ),
            Op::Move { dst, src } => write!(line, "r{} <- {}", dst.0, self.operand(src)),
            Op::Not(_) => write!(line, "not"),
            Op::Memo { slot, outputs } => {
                write!(line, "memo {} -> {}", slot.0, self.regs(outputs))
            }
        };
        line
    }
}
