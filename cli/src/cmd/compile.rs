//! `trp compile PROGRAM --emit rust|ir|dot|svg [-o OUT]`: the program through the back end.
//!
//! `rust` is the generated controller module (as `trp_compiler::Build` writes it for
//! `include!`), `ir` the decision IR listing with register types, `dot` and `svg` the TRP
//! hierarchy in the manner of the paper's Fig. 1: `dot` as Graphviz text, `svg` drawn by trp
//! itself (no Graphviz needed). Diagnostics go to stderr; a program with errors exits 1 and
//! writes nothing.

use crate::output::Output;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use trp_compiler::backend::{self, graph::Hierarchy, SourceFile};
use trp_compiler::MessageFormat;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    /// The Rust controller module (for `include!`).
    Rust,
    /// The decision IR, with register types.
    Ir,
    /// The TRP hierarchy as Graphviz dot.
    Dot,
    /// The TRP hierarchy drawn as SVG (as the paper's Fig. 1).
    Svg,
}

#[derive(clap::Args)]
pub struct Args {
    /// The .trp program (its `use`d modules are read relative to it).
    #[arg(value_name = "PROGRAM.trp")]
    pub program: PathBuf,
    /// What to write.
    #[arg(long, value_enum)]
    pub emit: Emit,
    /// For --emit dot and svg: draw only the hierarchy below this TRP (default: every TRP).
    #[arg(long, value_name = "NAME")]
    pub trp: Option<String>,
    /// Where to write (`-` for standard output).
    #[arg(short, long, value_name = "OUT", default_value = "-")]
    pub output: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    crate::output::refuse_same_file(&args.output, "--output", &[("PROGRAM", &args.program)])?;
    let compilation = trp_compiler::compile_files(std::slice::from_ref(&args.program));
    let color = std::io::stderr().is_terminal();
    eprint!("{}", compilation.render(color, MessageFormat::Human));
    let program = match compilation.program {
        Some(p) if !compilation.has_errors() => p,
        _ => return Ok(ExitCode::from(1)),
    };
    let text = match args.emit {
        Emit::Rust => {
            // The header names every file read (not the embedded nav) with its hash.
            let files = &compilation.files;
            let sources: Vec<SourceFile> = (0..files.len())
                .filter(|&id| !files.name(id).starts_with('<'))
                .map(|id| SourceFile::new(files.name(id), files.source(id)))
                .collect();
            backend::rust(&program, &sources)
                .map_err(|e| anyhow::anyhow!("{}: {e}", args.program.display()))?
        }
        Emit::Ir => format!("{program:#}"),
        Emit::Dot | Emit::Svg => {
            let roots = match &args.trp {
                Some(name) => vec![super::program::find_trp(&program, &args.program, name)?],
                None => Vec::new(),
            };
            let hierarchy = Hierarchy::of(&program, &roots);
            if args.emit == Emit::Dot {
                hierarchy.dot()
            } else {
                hierarchy.svg()
            }
        }
    };
    let mut out = Output::create(&args.output)?;
    out.write_all(text.as_bytes())?;
    out.commit()?;
    Ok(ExitCode::SUCCESS)
}
