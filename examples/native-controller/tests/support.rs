//! Shared by the equivalence tests: the interpreter for a program and a comparison of one tick.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use trp_compiler::interp::{Fault, Interpreter};
use trp_compiler::{compile_files, compile_source, MessageFormat};
use trp_runtime::{Controller, Decision, Landmark, LandmarkKind, Point, Pose, State};

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The interpreter ticking `trp` of the program in `path` (relative to the repository).
pub fn interpreter_for_file(path: &str, trp: &str) -> Interpreter {
    let c = compile_files(&[repo().join(path)]);
    assert!(!c.has_errors(), "{}", c.render(false, MessageFormat::Human));
    let program = Arc::new(c.program.expect("program"));
    let top = program.trp_by_name(trp).expect("trp");
    Interpreter::new(program, top).expect("interpreter")
}

/// The interpreter ticking `trp` of a program given as text (imports only `nav`).
pub fn interpreter_for_source(text: &str, trp: &str) -> Interpreter {
    let c = compile_source("random.trp", text);
    assert!(
        !c.has_errors(),
        "{text}\n{}",
        c.render(false, MessageFormat::Human)
    );
    let program = Arc::new(c.program.expect("program"));
    let top = program.trp_by_name(trp).expect("trp");
    Interpreter::new(program, top).expect("interpreter")
}

/// Tick both on `s`; the two decisions (action, chain, no_rule) must be equal, and so must
/// whether the tick gave up on the step budget.
pub fn same_tick(
    interp: &mut Interpreter,
    native: &mut dyn Controller,
    native_gave_up: &dyn Fn(&dyn Controller) -> bool,
    a: &mut Decision,
    b: &mut Decision,
    s: &State,
) -> Result<(), String> {
    interp.tick_into(s, a);
    native.tick_into(s, b);
    let interp_gave_up = matches!(interp.fault(), Some(Fault::TooManySteps));
    if interp.fault().is_some() && !interp_gave_up {
        return Err(format!("the interpreter faulted: {:?}", interp.fault()));
    }
    if a != b || interp_gave_up != native_gave_up(native) {
        return Err(format!(
            "interpreter {a:?} (gave up: {interp_gave_up}) != compiled {b:?} on {s:?}"
        ));
    }
    Ok(())
}

/// A small deterministic stream of hard states, for tests without proptest: empty, NaN and
/// infinite fields, a NaN goal, many landmarks.
pub fn awkward_states() -> Vec<State> {
    let lm = |dist: f64, angle: f64, kind: LandmarkKind| Landmark {
        dist,
        angle,
        attr: 1.0,
        kind,
    };
    let base = State {
        robot: Pose::default(),
        rear: false,
        goal: Some(Point { x: 3.0, y: 1.0 }),
        landmarks: vec![],
    };
    let mut out = vec![State::default(), base.clone()];
    let mut s = base.clone();
    s.landmarks = vec![
        lm(f64::NAN, 0.0, LandmarkKind::Wall),
        lm(0.3, f64::NAN, LandmarkKind::Corner),
        lm(f64::INFINITY, -1.6, LandmarkKind::Left),
        lm(0.2, -1.6, LandmarkKind::Right),
    ];
    out.push(s.clone());
    s.goal = Some(Point {
        x: f64::NAN,
        y: 0.0,
    });
    out.push(s.clone());
    s.robot.theta = f64::INFINITY;
    s.rear = true;
    out.push(s);
    let mut many = base;
    many.landmarks = (0..100_000)
        .map(|i| {
            let f = i as f64;
            lm(
                0.5 + (f * 0.37) % 7.0,
                (f * 0.11) % 6.0 - 3.0,
                LandmarkKind::ALL[i % 6],
            )
        })
        .collect();
    out.push(many);
    out
}
