//! The backend bench's workload (`benches/backend.rs`: one goto tick on the 64 seeded states
//! of 30 landmarks) as a plain program, for what criterion cannot give on a loaded machine:
//!
//! * `native_ticks count compiled|interpreted TICKS` runs `TICKS` ticks, to count
//!   instructions (load does not move them) with only the tick loop collected:
//!
//!   ```text
//!   valgrind --tool=callgrind --toggle-collect='*native_ticks::run*' \
//!       target/release/examples/native_ticks count compiled 100000
//!   ```
//!
//! * `native_ticks probe [BATCHES]` times short batches (640 compiled ticks, 64 interpreted,
//!   each far shorter than a time slice, alternating) and prints the 10th percentile and the
//!   median of the batch means for both and their ratio: another process taking the core
//!   inflates some batches, not the low percentiles.

use native_controller::goto;
use std::hint::black_box;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;
use trp_compiler::interp::Interpreter;
use trp_runtime::{Controller, Decision, State};

#[path = "../benches/support/tick_states.rs"]
mod tick_states;

#[inline(never)]
fn run_compiled(native: &mut goto::Native, states: &[State], ticks: usize, out: &mut Decision) {
    let mut i = 0;
    for _ in 0..ticks {
        i = if i + 1 >= states.len() { 0 } else { i + 1 };
        if let Some(s) = states.get(i) {
            native.tick_into(black_box(s), out);
        }
        black_box(out.action);
    }
}

#[inline(never)]
fn run_interpreted(interp: &mut Interpreter, states: &[State], ticks: usize, out: &mut Decision) {
    let mut i = 0;
    for _ in 0..ticks {
        i = if i + 1 >= states.len() { 0 } else { i + 1 };
        if let Some(s) = states.get(i) {
            interp.tick_into(black_box(s), out);
        }
        black_box(out.action);
    }
}

fn interpreter() -> Result<Interpreter, String> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../nav/goto.trp");
    let c = trp_compiler::compile_files(&[path]);
    let program = c.program.ok_or("examples/nav/goto.trp does not compile")?;
    let top = program
        .trp_by_name("goto")
        .ok_or("examples/nav/goto.trp has no TRP goto")?;
    Interpreter::new(Arc::new(program), top).map_err(|e| e.to_string())
}

/// The `q`-quantile of `xs` (sorted here).
fn quantile(xs: &mut [f64], q: f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let at = ((xs.len() as f64 - 1.0) * q).round() as usize;
    xs.get(at).copied().unwrap_or(f64::NAN)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let usage =
        "usage: native_ticks count compiled|interpreted TICKS | native_ticks probe [BATCHES]";
    let states = tick_states::states();
    let Some(native) = goto::Native::new("goto") else {
        eprintln!("the compiled program has no TRP goto");
        return ExitCode::FAILURE;
    };
    let mut native = native;
    let mut interp = match interpreter() {
        Ok(i) => i,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut out = native.new_decision();
    match (
        args.get(1).map(String::as_str),
        args.get(2).map(String::as_str),
    ) {
        (Some("count"), Some(which)) => {
            let Some(Ok(ticks)) = args.get(3).map(|t| t.parse::<usize>()) else {
                eprintln!("{usage}");
                return ExitCode::from(2);
            };
            match which {
                "compiled" => run_compiled(&mut native, &states, ticks, &mut out),
                "interpreted" => run_interpreted(&mut interp, &states, ticks, &mut out),
                _ => {
                    eprintln!("{usage}");
                    return ExitCode::from(2);
                }
            }
        }
        (Some("probe"), batches) => {
            let Ok(batches) = batches.unwrap_or("3000").parse::<usize>() else {
                eprintln!("{usage}");
                return ExitCode::from(2);
            };
            let (nc, ni) = (640, 64);
            let (mut tc, mut ti) = (Vec::new(), Vec::new());
            for _ in 0..batches {
                let t = Instant::now();
                run_compiled(&mut native, &states, nc, &mut out);
                tc.push(t.elapsed().as_secs_f64() * 1e9 / nc as f64);
                let t = Instant::now();
                run_interpreted(&mut interp, &states, ni, &mut out);
                ti.push(t.elapsed().as_secs_f64() * 1e9 / ni as f64);
            }
            let (c10, i10) = (quantile(&mut tc, 0.1), quantile(&mut ti, 0.1));
            let (c50, i50) = (quantile(&mut tc, 0.5), quantile(&mut ti, 0.5));
            println!(
                "compiled p10 {c10:.1} ns p50 {c50:.1} ns; interpreted p10 {i10:.1} ns p50 {i50:.1} ns; ratio p10 {:.1}x p50 {:.1}x",
                i10 / c10,
                i50 / c50
            );
        }
        _ => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
