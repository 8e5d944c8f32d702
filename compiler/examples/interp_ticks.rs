//! The interpreter bench's workload as a plain program, for counting instructions under
//! valgrind (load on the machine moves wall-clock figures, not instruction counts):
//! `interp_ticks PROGRAM TICKS [into|tick]` compiles `examples/nav/PROGRAM.trp` and runs
//! `TICKS` ticks on the bench's seeded states, through `tick_into` with one reused decision
//! (`into`, the default) or `tick`. Only `run_into`/`run_tick` need be counted:
//!
//! ```text
//! valgrind --tool=callgrind --toggle-collect='*interp_ticks::run_*' \
//!     target/release/examples/interp_ticks goto 10000
//! ```

use std::hint::black_box;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_runtime::{Controller, Decision, State};

#[path = "../benches/support/interp_states.rs"]
mod interp_states;

#[inline(never)]
fn run_into(interp: &mut Interpreter, states: &[State], ticks: usize, decision: &mut Decision) {
    for i in 0..ticks {
        interp.tick_into(black_box(&states[(i + 1) % states.len()]), decision);
        black_box(&*decision);
    }
}

#[inline(never)]
fn run_tick(interp: &mut Interpreter, states: &[State], ticks: usize) {
    for i in 0..ticks {
        black_box(interp.tick(black_box(&states[(i + 1) % states.len()])));
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (Some(name), Some(Ok(ticks))) = (args.get(1), args.get(2).map(|t| t.parse::<usize>()))
    else {
        eprintln!("usage: interp_ticks PROGRAM TICKS [into|tick]");
        return ExitCode::from(2);
    };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/nav")
        .join(format!("{name}.trp"));
    let compilation = trp_compiler::compile_files(&[path]);
    let (Some(program), false) = (
        compilation.program,
        compilation.diagnostics.iter().any(|d| d.is_error()),
    ) else {
        eprintln!("examples/nav/{name}.trp does not compile");
        return ExitCode::FAILURE;
    };
    let Some(top) = program.trp_by_name(name) else {
        eprintln!("examples/nav/{name}.trp has no TRP {name}");
        return ExitCode::FAILURE;
    };
    let mut interp = match Interpreter::new(Arc::new(program), top) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("{name}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let states = interp_states::states(64);
    match args.get(3).map(String::as_str) {
        None | Some("into") => {
            let mut decision = interp.new_decision();
            run_into(&mut interp, &states, ticks, &mut decision);
        }
        Some("tick") => run_tick(&mut interp, &states, ticks),
        Some(other) => {
            eprintln!("unknown mode {other:?}: into or tick");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
