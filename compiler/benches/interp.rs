//! Interpreter speed: one tick of each example program of examples/nav on a state with a
//! realistic number of landmarks (20, what a 361-beam scan of an office gives), seeded: `tick`
//! (a fresh `Decision` each time) and `tick_into` (`NAME/into`: one reused, allocation-free).
//! `examples/interp_ticks.rs` runs the same ticks for counting instructions (BENCHMARKS.md).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::path::PathBuf;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_runtime::Controller;

#[path = "support/interp_states.rs"]
mod interp_states;
use interp_states::states;

fn bench_examples(c: &mut Criterion) {
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav");
    let states = states(64);
    let mut group = c.benchmark_group("tick");
    for name in ["wander", "orient", "leave_trap", "follow", "goto"] {
        let compilation = trp_compiler::compile_files(&[examples.join(format!("{name}.trp"))]);
        let Some(program) = compilation.program else {
            panic!("{name}.trp does not compile");
        };
        let Some(top) = program.trp_by_name(name) else {
            panic!("{name}.trp has no TRP {name}");
        };
        let Ok(mut interp) = Interpreter::new(Arc::new(program), top) else {
            panic!("{name} is not tickable");
        };
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                black_box(interp.tick(black_box(&states[i])))
            })
        });
        // The control loop's way: one caller-owned decision, reused, no allocation.
        let mut decision = interp.new_decision();
        group.bench_function(format!("{name}/into"), |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                interp.tick_into(black_box(&states[i]), &mut decision);
                black_box(&decision);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_examples);
criterion_main!(benches);
