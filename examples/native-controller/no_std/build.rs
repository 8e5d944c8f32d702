//! Build script: examples/nav/goto.trp to `$OUT_DIR/goto.rs`.

fn main() -> Result<(), trp_compiler::build_api::BuildError> {
    trp_compiler::Build::new()
        .file("../../nav/goto.trp")
        .compile()?;
    Ok(())
}
