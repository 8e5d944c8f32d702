//! Every IR register of the example programs has a static type that agrees with every op that
//! reads or writes it (the random programs are in lowering_props.rs and random_programs.rs).

#[path = "support/typed.rs"]
mod typed;

use std::path::PathBuf;

#[test]
fn every_register_of_the_examples_is_typed() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav");
    let mut total = 0;
    for name in ["wander", "orient", "leave_trap", "follow", "goto"] {
        let c = trp_compiler::compile_files(&[dir.join(format!("{name}.trp"))]);
        let program = c.program.expect("the example compiles");
        total += typed::assert_every_register_typed(&program, name);
    }
    assert!(total > 50, "only {total} registers in the examples");
}

#[test]
fn a_mistyped_register_is_caught() {
    use trp_compiler::ir::{Op, RegType};
    let c = trp_compiler::compile_files(&[
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav/wander.trp")
    ]);
    let mut program = c.program.expect("wander compiles");
    // Find a rule that writes a register and change that register's type.
    let rule = program
        .trps
        .iter_mut()
        .flat_map(|t| t.rules.iter_mut())
        .find(|r| r.cond.ops.iter().any(|op| !op.writes().is_empty()))
        .expect("a rule that binds something");
    let reg = rule
        .cond
        .ops
        .iter()
        .find_map(|op: &Op| op.writes().first().copied())
        .expect("a written register");
    let slot = &mut rule.regs[reg.0 as usize];
    *slot = if *slot == RegType::Bool {
        RegType::Pose
    } else {
        RegType::Bool
    };
    let errors = program.check_types().expect_err("the wrong type is found");
    assert!(errors[0].to_string().contains("output"), "{errors:?}");
}

#[test]
fn the_alternate_listing_shows_register_types() {
    let c = trp_compiler::compile_files(&[
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav/wander.trp")
    ]);
    let program = c.program.expect("wander compiles");
    let plain = program.to_string();
    let typed = format!("{program:#}");
    assert!(!plain.contains("[r0 State"), "{plain}");
    assert!(
        typed.contains("rule 0 go_fwd  (line 18)  [r0 State, r1 Zone]"),
        "{typed}"
    );
    // Apart from the types, the listings agree line by line.
    let stripped: Vec<&str> = typed
        .lines()
        .map(|l| l.split("  [r0").next().unwrap_or(l))
        .collect();
    assert_eq!(stripped, plain.lines().collect::<Vec<_>>());
}
