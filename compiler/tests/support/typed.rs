//! Shared by the IR typing tests: every register of a lowered program has a static type.

use trp_compiler::ir::visit::{self, Body, Visitor};
use trp_compiler::ir::{CmpOp, Op, Operand, Program, Value};

/// Counts the registers each body uses and finds the ones without a type, and the
/// always-failing test lowering emits when it cannot resolve or type something.
#[derive(Default)]
struct Census {
    registers: usize,
    untyped: Vec<String>,
    fallbacks: Vec<String>,
}

impl Visitor for Census {
    fn enter_body(&mut self, b: &Body<'_>) {
        self.registers += b.regs().len();
        for r in b.bound_on_entry() {
            self.reg(b, r.0, "bound on entry");
        }
        for o in b.reads_after() {
            if let Operand::Reg(r) = o {
                self.reg(b, r.0, "read after the condition");
            }
        }
    }

    fn op(&mut self, b: &Body<'_>, index: usize, op: &Op) {
        for o in op.reads() {
            if let Operand::Reg(r) = o {
                self.reg(b, r.0, &format!("read by op {index}"));
            }
        }
        for r in op.writes() {
            self.reg(b, r.0, &format!("written by op {index}"));
        }
        if matches!(
            op,
            Op::Compare {
                lhs: Operand::Const(Value::Bool(true)),
                op: CmpOp::Eq,
                rhs: Operand::Const(Value::Bool(false)),
            }
        ) {
            self.fallbacks.push(format!("{}, op {index}", b.place()));
        }
    }
}

impl Census {
    fn reg(&mut self, b: &Body<'_>, r: u32, how: &str) {
        if b.regs().get(r as usize).is_none() {
            self.untyped.push(format!("{}: r{r} ({how})", b.place()));
        }
    }
}

/// Assert that every register `program` uses is typed and the types agree with every op;
/// returns how many registers there are.
pub fn assert_every_register_typed(program: &Program, what: &str) -> usize {
    let mut census = Census::default();
    visit::walk(program, &mut census);
    assert!(
        census.untyped.is_empty(),
        "{what}: untyped registers {:?}\n{program}",
        census.untyped
    );
    assert!(
        census.fallbacks.is_empty(),
        "{what}: lowering fell back to a failing test at {:?}\n{program}",
        census.fallbacks
    );
    assert_eq!(program.check_types(), Ok(()), "{what}:\n{program}");
    census.registers
}
