//! trp-compiler: from syntax trees to a checked decision IR, with diagnostics.
//!
//! The front end (module loading, name resolution, type/unit/mode checking, lints, lowering)
//! turns parsed modules into one [`ir::Program`]; the [`interp`] module runs that IR as a
//! `trp_runtime::Controller`.
//!
//! The pipeline, one module per step: [`load`] (files and `use`) → [`symbols`] (definitions,
//! scopes, imports, signatures) → [`types`] (names, arity, types, units in bodies) → [`modes`]
//! (binding order) → [`hierarchy`] (TRP cycles, recursion) → [`learn`] (learning bias) →
//! [`grammar_check`] (`grammar` blocks) →
//! [`lints`] (warnings) → [`lower`] (IR, only without errors) → [`depth`] (nesting within
//! the interpreter's limit). The core is pure: all reading
//! goes through a [`FileLoader`], so [`compile_source`] with a [`MemoryLoader`] does no I/O.
//!
//! ```
//! use trp_compiler::{compile_source, MessageFormat};
//!
//! let c = compile_source(
//!     "wander.trp",
//!     "use nav::{State, closest_obst};\n\
//!      trp wander(S: State) -> Action {\n\
//!          turn_left :- closest_obst(S, _, _, A), A <= -1.51.\n\
//!          go_fwd.\n\
//!      }\n",
//! );
//! assert!(c.program.is_none());
//! let text = c.render(false, MessageFormat::Human);
//! assert!(text.contains("error[E0112]"));
//! assert!(text.contains("--> wander.trp:3:"));
//! assert!(text.contains("write `-1.51 rad` or `-86.5 deg`"));
//! ```

pub mod backend;
pub mod bias;
pub mod build_api;
pub mod codes;
pub mod depth;
pub mod diagnostics;
pub mod diff;
pub mod grammar_check;
mod graph;
pub mod hierarchy;
pub mod interp;
pub mod ir;
pub mod learn;
pub mod lints;
pub mod load;
pub mod lower;
pub mod modes;
pub mod nav_decls;
pub mod semantics;
mod shown;
mod suggest;
pub mod symbols;
pub mod types;

pub use build_api::Build;
pub use diagnostics::{
    render, visible_text, Diagnostic, Label, MessageFormat, Severity, SourceFiles,
};
pub use load::{FileLoader, FsLoader, MemoryLoader};

use std::path::PathBuf;

/// The result of compiling: every file read, every diagnostic (in source order per file), and
/// the IR when there were no errors.
#[derive(Debug, Clone)]
pub struct Compilation {
    pub files: SourceFiles,
    /// How many `.trp` files were checked: modules read (roots and imports, not `nav`) and
    /// roots that could not be read.
    pub checked_modules: usize,
    pub diagnostics: Vec<Diagnostic>,
    /// Errors and warnings found but not kept (past [`MAX_DIAGNOSTICS_PER_FILE`] in a file).
    pub hidden: (usize, usize),
    pub program: Option<ir::Program>,
    /// Everything checking found: trees, definitions, resolutions, types, biases (see
    /// [`semantics`]). Kept whether or not there were errors.
    pub semantics: semantics::Semantics,
}

impl Compilation {
    /// Every error found, shown or hidden (the "too many diagnostics" note is not counted).
    pub fn error_count(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.is_error() && d.code != codes::TOO_MANY_DIAGNOSTICS)
            .count()
            + self.hidden.0
    }

    /// Every warning found, shown or hidden.
    pub fn warning_count(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| !d.is_error() && d.code != codes::TOO_MANY_DIAGNOSTICS)
            .count()
            + self.hidden.1
    }

    pub fn has_errors(&self) -> bool {
        self.error_count() > 0
    }

    /// The diagnostics rendered (see [`render`]).
    pub fn render(&self, color: bool, format: MessageFormat) -> String {
        render(&self.diagnostics, &self.files, color, format)
    }
}

/// Compile files from disk.
pub fn compile_files(paths: &[PathBuf]) -> Compilation {
    let roots: Vec<load::Root<'_>> = paths.iter().map(|p| load::Root::Path(p)).collect();
    compile_roots(roots, &FsLoader)
}

/// Compile files through a loader (roots and their imports are read from it).
pub fn compile_paths_with(paths: &[PathBuf], loader: &dyn FileLoader) -> Compilation {
    let roots: Vec<load::Root<'_>> = paths.iter().map(|p| load::Root::Path(p)).collect();
    compile_roots(roots, loader)
}

/// Compile one source text named `name`; its `use`d modules are read through `loader`
/// relative to `name`.
pub fn compile_source_with(name: &str, text: &str, loader: &dyn FileLoader) -> Compilation {
    compile_roots(vec![load::Root::Source { name, text }], loader)
}

/// [`compile_source_with`] for a text whose parse the caller has already: `parsed` must be
/// `trp_grammar::parse(&text)` (an editor that re-parsed only the item an edit touched, and
/// checked that the pieces are what a whole parse gives). The result is then the same.
pub fn compile_parsed_with(
    name: &str,
    text: String,
    parsed: trp_grammar::Parsed,
    loader: &dyn FileLoader,
) -> Compilation {
    compile_roots(
        vec![load::Root::Parsed {
            name,
            text,
            parsed: Box::new(parsed),
        }],
        loader,
    )
}

/// Compile one source text that imports nothing but `nav` (any other `use` is reported as
/// not found). Pure.
pub fn compile_source(name: &str, text: &str) -> Compilation {
    compile_source_with(name, text, &MemoryLoader::new())
}

/// Check a module given as data (built with `trp_grammar::build` by a learner, say), named
/// `name`; its `use`d modules are read through `loader` relative to `name`.
///
/// The module is printed with the one printer and that text is what is checked and what the
/// diagnostics point into: a built tree has no text of its own to show, and its nodes have no
/// spans to tell them apart. The tree kept in [`Compilation::semantics`] is the printed text
/// parsed back, structurally equal to `module` (the printer's round-trip guarantee), with
/// real spans.
pub fn check_module_with(
    name: &str,
    module: &trp_grammar::ast::Module,
    loader: &dyn FileLoader,
) -> Compilation {
    let text = trp_grammar::print(module);
    compile_source_with(name, &text, loader)
}

/// [`check_module_with`] for a module that imports nothing but `nav`. Pure.
pub fn check_module(name: &str, module: &trp_grammar::ast::Module) -> Compilation {
    check_module_with(name, module, &MemoryLoader::new())
}

fn compile_roots(roots: Vec<load::Root<'_>>, loader: &dyn FileLoader) -> Compilation {
    let mut files = SourceFiles::new();
    let mut diagnostics = Vec::new();
    let loaded = load::load(roots, loader, &mut files, &mut diagnostics);
    let symbols = symbols::collect(&loaded, &mut diagnostics);
    let mut res = types::check(&loaded, &symbols, &mut diagnostics);
    modes::check(&loaded, &symbols, &res, &mut diagnostics);
    hierarchy::check(&loaded, &symbols, &res, &mut diagnostics);
    let biases = learn::check(&loaded, &symbols, &mut res, &mut diagnostics);
    grammar_check::check(&loaded, &symbols, &mut res, &mut diagnostics);
    let has_errors = diagnostics.iter().any(Diagnostic::is_error);
    // Lints in a file with errors would mostly repeat them in other words.
    let broken_files: std::collections::HashSet<usize> = diagnostics
        .iter()
        .filter(|d| d.is_error())
        .filter_map(|d| d.primary.as_ref().map(|l| l.file))
        .collect();
    let mut findings = Vec::new();
    lints::run(&loaded, &symbols, &res, &mut findings);
    findings.retain(|f| !broken_files.contains(&f.place().0));
    let lints_at = diagnostics.len();
    let mut program = (!has_errors).then(|| lower::lower(&loaded, &symbols, &res, &files));
    // Nesting the interpreter would refuse at run time is an error now (see `depth`).
    if let Some(p) = &program {
        if depth::check(&loaded, &symbols, p, &mut diagnostics) {
            program = None;
        }
    }
    let (diagnostics, hidden) = shown::shown(diagnostics, lints_at, &findings);
    let checked_modules = loaded
        .modules
        .iter()
        .filter(|m| m.kind != load::ModuleKind::Nav)
        .count()
        + loaded.unreadable_roots;
    Compilation {
        files,
        checked_modules,
        diagnostics,
        hidden,
        program,
        semantics: semantics::Semantics::new(loaded, symbols, res, biases),
    }
}

/// Most diagnostics kept per file: past that, one more says how many were left out (a file
/// with thousands of errors is not a program with a typo, and printing them all helps nobody).
pub const MAX_DIAGNOSTICS_PER_FILE: usize = 100;
