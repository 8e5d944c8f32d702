//! Loading a program for the commands that run one (`tick`, `sim`, `eval`, `learn --traces`):
//! compile it with its diagnostics on stderr, and find a TRP by name, naming the others when
//! it is not there.

use anyhow::bail;
use std::io::IsTerminal;
use std::path::Path;
use trp_compiler::ir::{Program, TrpId};
use trp_compiler::MessageFormat;

/// Compile `path`, printing its diagnostics on stderr. `Ok(None)`: it has errors (already
/// shown; the command exits 1).
pub fn compile(path: &Path) -> anyhow::Result<Option<Program>> {
    let compilation = trp_compiler::compile_files(&[path.to_path_buf()]);
    let color = std::io::stderr().is_terminal();
    eprint!("{}", compilation.render(color, MessageFormat::Human));
    if compilation.has_errors() {
        return Ok(None);
    }
    match compilation.program {
        Some(program) => Ok(Some(program)),
        None => bail!("{}: the compiler produced no program", path.display()),
    }
}

/// The TRP `name` of `program` (read from `path`), or an error listing the TRPs it has.
pub fn find_trp(program: &Program, path: &Path, name: &str) -> anyhow::Result<TrpId> {
    match program.trp_by_name(name) {
        Some(id) => Ok(id),
        None => {
            let names: Vec<&str> = program.trps.iter().map(|t| t.name.as_str()).collect();
            bail!(
                "{}: no TRP named `{name}` (the program has: {})",
                path.display(),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )
        }
    }
}
