//! Snapshots of the Rust backend's output for the example programs (examples/nav), each
//! with its source above the generated code, so a review reads both together.

use std::path::{Path, PathBuf};
use trp_compiler::backend::{self, SourceFile};
use trp_compiler::{compile_files, MessageFormat};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/nav")
}

/// Generate Rust for one example; the header names the file relative to the examples.
pub fn generate(name: &str) -> (String, String) {
    let path = examples().join(name);
    let c = compile_files(std::slice::from_ref(&path));
    assert!(!c.has_errors(), "{}", c.render(false, MessageFormat::Human));
    let program = c.program.expect("program");
    let text = std::fs::read_to_string(&path).expect("source");
    let code = backend::rust(
        &program,
        &[SourceFile::new(format!("examples/nav/{name}"), &text)],
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"));
    // The rules' comments name each file as it was given to the compiler (here an absolute
    // path into this checkout); the snapshot names them as a user in the repository would.
    let dir = std::fs::canonicalize(examples()).expect("the examples folder");
    let dir = format!("{}/", dir.display());
    (text, code.replace(&dir, "examples/nav/"))
}

#[test]
fn generated_rust_for_the_example_programs() {
    for name in [
        "wander.trp",
        "orient.trp",
        "goto.trp",
        "follow.trp",
        "leave_trap.trp",
    ] {
        let (source, code) = generate(name);
        let shown = format!("{source}\n// ---- generated ----\n\n{code}");
        insta::assert_snapshot!(format!("backend_{}", name.trim_end_matches(".trp")), shown);
    }
}

/// The hierarchy of each example as SVG (`trp compile --emit svg`), source above drawing.
#[test]
fn svg_of_the_example_hierarchies() {
    use trp_compiler::backend::graph::Hierarchy;
    for (name, top) in [
        ("goto.trp", "goto"),
        ("wander.trp", "wander"),
        ("leave_trap.trp", "leave_trap"),
    ] {
        let path = examples().join(name);
        let c = compile_files(std::slice::from_ref(&path));
        let program = c.program.expect("program");
        let root = program.trp_by_name(top).expect("top TRP");
        let svg = Hierarchy::of(&program, &[root]).svg();
        let text = std::fs::read_to_string(&path).expect("source");
        let shown = format!("{text}\n// ---- svg ----\n\n{svg}");
        insta::assert_snapshot!(format!("svg_{}", name.trim_end_matches(".trp")), shown);
    }
}
