//! The build-script API, in the manner of lalrpop: compile `.trp` files to Rust in `build.rs`.
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), trp_compiler::build_api::BuildError> {
//!     trp_compiler::Build::new().file("controllers/goto.trp").compile()?;
//!     Ok(())
//! }
//! // src/main.rs: mod goto { include!(concat!(env!("OUT_DIR"), "/goto.rs")); }
//! ```
//!
//! Each file becomes `$OUT_DIR/<stem>.rs` (the backend's module, see [`crate::backend`]).
//! Every file read (the root and its imports) is announced with `cargo:rerun-if-changed`, so a
//! changed `.trp` rebuilds; diagnostics are shown through cargo as `cargo:warning=` lines
//! (the rendered snippet with file:line), and errors make [`Build::compile`] fail. This is the
//! one part of the compiler that does I/O, for build scripts only.

use crate::backend::{self, BackendError, SourceFile};
use crate::{compile_files, MessageFormat};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a build could not produce its Rust files.
#[derive(Debug)]
pub enum BuildError {
    /// `OUT_DIR` is not set and no [`Build::out_dir`] was given (not inside a build script).
    NoOutDir,
    /// The program has errors; they were printed through cargo.
    Check { file: PathBuf, errors: usize },
    /// The program checked, but Rust could not be generated from it.
    Backend { file: PathBuf, error: BackendError },
    /// Writing the generated file failed.
    Write {
        file: PathBuf,
        error: std::io::Error,
    },
    /// A path without a file name to name the output after.
    NoFileName(PathBuf),
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BuildError::NoOutDir => f.write_str(
                "OUT_DIR is not set: call trp_compiler::Build from a build script, or set out_dir",
            ),
            BuildError::Check { file, errors } => write!(
                f,
                "{}: {errors} error{} (shown above)",
                file.display(),
                if *errors == 1 { "" } else { "s" }
            ),
            BuildError::Backend { file, error } => write!(f, "{}: {error}", file.display()),
            BuildError::Write { file, error } => {
                write!(f, "cannot write {}: {error}", file.display())
            }
            BuildError::NoFileName(p) => write!(f, "{}: not a file name", p.display()),
        }
    }
}

impl std::error::Error for BuildError {}

/// A set of `.trp` files to compile to Rust.
#[derive(Debug, Clone, Default)]
pub struct Build {
    files: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    cargo: bool,
    warnings: bool,
}

impl Build {
    /// A build that talks to cargo (`cargo:` lines on standard output).
    pub fn new() -> Self {
        Build {
            files: Vec::new(),
            out_dir: None,
            cargo: true,
            warnings: true,
        }
    }

    /// Add a root `.trp` file (relative to the crate, as cargo runs build scripts there).
    pub fn file(&mut self, path: impl AsRef<Path>) -> &mut Self {
        self.files.push(path.as_ref().to_path_buf());
        self
    }

    /// Where to write (default: `$OUT_DIR`).
    pub fn out_dir(&mut self, dir: impl AsRef<Path>) -> &mut Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:` lines (default true; off to use the API outside cargo).
    pub fn cargo_metadata(&mut self, on: bool) -> &mut Self {
        self.cargo = on;
        self
    }

    /// Whether to show lint warnings through cargo (default true; errors are always shown).
    pub fn warnings(&mut self, on: bool) -> &mut Self {
        self.warnings = on;
        self
    }

    /// Compile every file; the paths written, in order.
    pub fn compile(&self) -> Result<Vec<PathBuf>, BuildError> {
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let mut written = Vec::new();
        for file in &self.files {
            written.push(self.compile_one(file, &out_dir)?);
        }
        Ok(written)
    }

    fn compile_one(&self, file: &Path, out_dir: &Path) -> Result<PathBuf, BuildError> {
        let stem = file
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| BuildError::NoFileName(file.to_path_buf()))?;
        let c = compile_files(&[file.to_path_buf()]);
        let mut sources = Vec::new();
        for id in 0..c.files.len() {
            let name = c.files.name(id);
            if name.starts_with('<') {
                continue; // the embedded nav module
            }
            self.cargo_line(&format!("rerun-if-changed={name}"));
            sources.push(SourceFile::new(name, c.files.source(id)));
        }
        if sources.is_empty() {
            // The root could not be read; still rebuild when it appears.
            self.cargo_line(&format!("rerun-if-changed={}", file.display()));
        }
        let shown: Vec<_> = c
            .diagnostics
            .iter()
            .filter(|d| self.warnings || d.is_error())
            .cloned()
            .collect();
        if !shown.is_empty() {
            let text = crate::render(&shown, &c.files, false, MessageFormat::Human);
            for line in text.lines() {
                self.cargo_line(&format!("warning={line}"));
            }
        }
        let program = match (&c.program, c.has_errors()) {
            (Some(p), false) => p,
            _ => {
                return Err(BuildError::Check {
                    file: file.to_path_buf(),
                    errors: c.error_count(),
                })
            }
        };
        let code = backend::rust(program, &sources).map_err(|error| BuildError::Backend {
            file: file.to_path_buf(),
            error,
        })?;
        let out = out_dir.join(format!("{stem}.rs"));
        // Rewrite only when the text changed, so cargo's timestamps do not force rebuilds.
        if std::fs::read_to_string(&out).ok().as_deref() != Some(code.as_str()) {
            std::fs::write(&out, code).map_err(|error| BuildError::Write {
                file: out.clone(),
                error,
            })?;
        }
        Ok(out)
    }

    fn cargo_line(&self, line: &str) {
        if self.cargo {
            let mut stdout = std::io::stdout().lock();
            // A build script whose stdout is closed has nowhere to report; ignore.
            let _ = writeln!(stdout, "cargo:{line}");
        }
    }
}
