//! Build script: marks the tests that need the real data as ignored when it is missing
//! outside CI (see build-support/real_data.rs); and compiles the demo's goto hierarchy
//! (examples/nav/goto.trp, the file `trp demo` embeds) to Rust with `trp_compiler::Build`, so
//! `trp demo` can time the compiled tick beside the interpreter's without building a crate.

include!("../build-support/real_data.rs");

fn main() -> Result<(), trp_compiler::build_api::BuildError> {
    detect_real_data();
    // The examples are checked by CI and the tests; here errors only.
    trp_compiler::Build::new()
        .file("../examples/nav/goto.trp")
        .warnings(false)
        .compile()?;
    Ok(())
}
