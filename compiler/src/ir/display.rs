//! A readable listing of the IR (`impl Display for Program`), for debugging lowering and for
//! golden tests: one line per definition, rule and op, registers as `r0`, `r1`, ...
//!
//! ```text
//! trp 0 wander(S: State), 5 regs  (examples/nav/wander.trp:17)
//!   rule 1 turn_left  (line 20)
//!     memo 1 -> r1
//!     r1 = Zone::obstacle
//! ```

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
        for (i, c) in self.concepts.iter().enumerate() {
            let header = format!("concept {i} {}({})", c.name, p.params(&c.params));
            writeln!(
                f,
                "{header} -> {}, {} regs  ({}:{})",
                p.ty(c.result),
                c.num_regs,
                c.source.file,
                c.source.line
            )?;
            for (j, rule) in c.rules.iter().enumerate() {
                writeln!(
                    f,
                    "  rule {j} => {}  (line {})",
                    p.operand(&rule.value),
                    rule.source.line
                )?;
                p.cond(f, &rule.cond, 4)?;
            }
        }
        for (i, pred) in self.preds.iter().enumerate() {
            let params: Vec<String> = pred
                .params
                .iter()
                .map(|q| {
                    let mode = if q.mode == PredMode::Out { '-' } else { '+' };
                    format!("{mode}{}: {}", q.name, p.ty(q.ty))
                })
                .collect();
            let result = pred
                .result
                .map(|t| format!(" -> {}", p.ty(t)))
                .unwrap_or_default();
            writeln!(
                f,
                "pred {i} {}({}){result}  ({}:{})",
                pred.name,
                params.join(", "),
                pred.source.file,
                pred.source.line
            )?;
            for (j, clause) in pred.clauses.iter().enumerate() {
                writeln!(
                    f,
                    "  clause {j}, {} regs: in {} out {}  (line {})",
                    clause.num_regs,
                    p.regs(&clause.inputs),
                    p.operands(&clause.outputs),
                    clause.source.line
                )?;
                p.cond(f, &clause.body, 4)?;
            }
        }
        for (i, t) in self.trps.iter().enumerate() {
            writeln!(
                f,
                "trp {i} {}({}), {} regs  ({}:{})",
                t.name,
                p.params(&t.params),
                t.num_regs,
                t.source.file,
                t.source.line
            )?;
            for (j, rule) in t.rules.iter().enumerate() {
                let what = match &rule.kind {
                    RuleKind::Goal => "goal".to_string(),
                    RuleKind::Action(ActionTarget::Primitive(a)) => a.name().to_string(),
                    RuleKind::Action(ActionTarget::Trp { trp, args }) => {
                        format!("{}({})", p.trp_name(*trp), p.operands(args))
                    }
                };
                writeln!(f, "  rule {j} {what}  (line {})", rule.source.line)?;
                p.cond(f, &rule.cond, 4)?;
            }
        }
        Ok(())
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

    fn ty(&self, t: Type) -> String {
        match t {
            Type::Enum(id) => self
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

    fn cond(&self, f: &mut Formatter<'_>, cond: &Cond, indent: usize) -> fmt::Result {
        for op in &cond.ops {
            let pad = " ".repeat(indent);
            let mut line = String::new();
            match op {
                Op::CallBuiltin {
                    builtin,
                    inputs,
                    outputs,
                } => {
                    write!(line, "{}({})", builtin.name(), self.operands(inputs))?;
                    if !outputs.is_empty() {
                        write!(line, " -> {}", self.regs(outputs))?;
                    }
                }
                Op::ForEachLandmark { state, out } => {
                    write!(line, "for r{} in landmarks({})", out.0, self.operand(state))?;
                }
                Op::CallPred {
                    pred,
                    inputs,
                    outputs,
                } => {
                    write!(
                        line,
                        "for solution of {}({})",
                        self.pred_name(*pred),
                        self.operands(inputs)
                    )?;
                    if !outputs.is_empty() {
                        write!(line, " -> {}", self.regs(outputs))?;
                    }
                }
                Op::EvalConcept { concept, args, out } => {
                    let name = self.concept_name(*concept);
                    write!(line, "r{} <- {name}({})", out.0, self.operands(args))?;
                }
                Op::EvalTrp { trp, args, out } => {
                    let name = self.trp_name(*trp);
                    write!(line, "r{} <- trp {name}({})", out.0, self.operands(args))?;
                }
                Op::Compare { lhs, op, rhs } => {
                    write!(
                        line,
                        "{} {} {}",
                        self.operand(lhs),
                        op.symbol(),
                        self.operand(rhs)
                    )?;
                }
                Op::Move { dst, src } => write!(line, "r{} <- {}", dst.0, self.operand(src))?,
                Op::Not(inner) => {
                    writeln!(f, "{pad}not {{")?;
                    self.cond(f, inner, indent + 2)?;
                    writeln!(f, "{pad}}}")?;
                    continue;
                }
                Op::Memo { slot, outputs } => {
                    write!(line, "memo {} -> {}", slot.0, self.regs(outputs))?
                }
            }
            writeln!(f, "{pad}{line}")?;
        }
        Ok(())
    }
}
