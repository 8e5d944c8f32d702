//! `trp fmt`: rewrite `.trp` files in the canonical layout (`trp_grammar::format`).
//!
//! `--check` changes nothing: it prints a unified diff for each file that would change and
//! exits 1 if any would. `-` formats stdin to stdout. A file with syntax errors is reported and
//! left untouched; files are replaced atomically (a temporary file in the same directory, then
//! a rename), so an interrupted run never leaves a half-written file.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use trp_compiler::{Diagnostic, FileLoader, MessageFormat, SourceFiles};

#[derive(clap::Args)]
pub struct Args {
    /// Do not write; print a diff of what would change and exit 1 if anything would.
    #[arg(long)]
    pub check: bool,
    /// The .trp files to format; `-` reads stdin and writes stdout.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// What happened to one input.
enum Outcome {
    Unchanged,
    Changed,
    Failed,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut failed = false;
    let mut would_change = 0usize;
    for path in &args.files {
        let outcome = if path.as_os_str() == "-" {
            format_stdin(args.check)
        } else {
            format_file(path, args.check)
        };
        match outcome {
            Outcome::Unchanged => {}
            Outcome::Changed => would_change += 1,
            Outcome::Failed => failed = true,
        }
    }
    if args.check && would_change > 0 {
        eprintln!(
            "{would_change} file{} would be reformatted; run `trp fmt` on {}",
            if would_change == 1 { "" } else { "s" },
            if would_change == 1 { "it" } else { "them" }
        );
    }
    Ok(if failed || (args.check && would_change > 0) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Decode and format; syntax errors (or invalid UTF-8) are printed and give `None`.
fn formatted(name: &str, bytes: &[u8]) -> Option<(String, String)> {
    let text = match trp_grammar::decode_source(bytes) {
        Ok(t) => t.to_string(),
        Err(e) => {
            let mut files = SourceFiles::new();
            let file = files.add(name, String::from_utf8_lossy(bytes).into_owned());
            report(&files, &[Diagnostic::from_syntax(&e, file)]);
            return None;
        }
    };
    match trp_grammar::format(&text) {
        Ok(_) if trp_grammar::parse(&text).module.items.is_empty() => {
            // As `trp check` says (E0130): formatting an empty file is almost always a
            // mistake (a truncated write, the wrong path), not a success.
            let mut files = SourceFiles::new();
            let file = files.add(name, text);
            let empty = Diagnostic::error(
                trp_compiler::codes::EMPTY_MODULE,
                format!("`{name}` is empty: it defines nothing"),
            )
            .at(
                file,
                trp_grammar::ast::Span::new(0, 0),
                "no items in this file",
            )
            .note("an empty file is usually a truncated write or the wrong path");
            report(&files, &[empty]);
            None
        }
        Ok(out) => Some((text, out)),
        Err(errors) => {
            let mut files = SourceFiles::new();
            let file = files.add(name, text);
            let diags: Vec<Diagnostic> = errors
                .iter()
                .map(|e| Diagnostic::from_syntax(e, file))
                .collect();
            report(&files, &diags);
            eprintln!("{name}: not formatted (syntax errors); the file is unchanged");
            None
        }
    }
}

fn report(files: &SourceFiles, diags: &[Diagnostic]) {
    let text = trp_compiler::render(diags, files, false, MessageFormat::Human);
    let _ = std::io::stderr().write_all(text.as_bytes());
}

fn format_stdin(check: bool) -> Outcome {
    let mut bytes = Vec::new();
    if let Err(e) = std::io::stdin().read_to_end(&mut bytes) {
        eprintln!("error: cannot read stdin: {e}");
        return Outcome::Failed;
    }
    let Some((text, out)) = formatted("<stdin>", &bytes) else {
        return Outcome::Failed;
    };
    if check {
        if text == out {
            return Outcome::Unchanged;
        }
        if !print_diff("<stdin>", &text, &out) {
            return Outcome::Failed;
        }
        return Outcome::Changed;
    }
    if !write_stdout(out.as_bytes()) {
        return Outcome::Failed;
    }
    Outcome::Unchanged
}

fn format_file(path: &Path, check: bool) -> Outcome {
    // Printed in messages: a name with control characters must not control the terminal.
    let name = trp_compiler::visible_text(&path.display().to_string()).into_owned();
    // The checker's loader: refuses directories, devices and oversized files.
    let bytes = match trp_compiler::FsLoader.read(path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return Outcome::Failed;
        }
    };
    let Some((text, out)) = formatted(&name, &bytes) else {
        return Outcome::Failed;
    };
    if text == out {
        return Outcome::Unchanged;
    }
    if check {
        if !print_diff(&name, &text, &out) {
            return Outcome::Failed;
        }
        return Outcome::Changed;
    }
    match write_atomically(path, &out) {
        Ok(()) => {
            eprintln!("formatted {name}");
            Outcome::Unchanged
        }
        Err(e) => {
            // The error names the file already (`cannot write NAME: ...`): once is enough.
            let message = trp_compiler::visible_text(&format!("{e:#}")).into_owned();
            eprintln!("error: {message}; the file is unchanged");
            Outcome::Failed
        }
    }
}

/// Longest time spent finding a minimal diff; past it the diff is coarser, never slower.
const DIFF_TIMEOUT: std::time::Duration = std::time::Duration::from_millis(500);

/// Most changed lines shown; a larger diff is summarised (nobody reads 40 000 lines of diff).
const MAX_DIFF_LINES: usize = 2000;

/// The unified diff of `old` and `new`, in time near-linear in their size (see
/// [`DIFF_TIMEOUT`]), or a one-line summary when more than [`MAX_DIFF_LINES`] lines change.
fn diff_text(name: &str, old: &str, new: &str) -> String {
    let diff = similar::TextDiff::configure()
        .timeout(DIFF_TIMEOUT)
        .diff_lines(old, new);
    let changed = diff
        .ops()
        .iter()
        .map(|op| match op.tag() {
            similar::DiffTag::Equal => 0,
            _ => op.old_range().len().max(op.new_range().len()),
        })
        .sum::<usize>();
    if changed > MAX_DIFF_LINES {
        return format!(
            "--- {name}\n+++ {name} (formatted)\n@@ {changed} lines differ (of {} before \
             formatting, {} after); too many to show: run `trp fmt` on the file to see the \
             result @@\n",
            old.lines().count(),
            new.lines().count()
        );
    }
    diff.unified_diff()
        .context_radius(3)
        .header(name, &format!("{name} (formatted)"))
        .to_string()
}

/// Print the diff on stdout; false (with a message) when stdout cannot be written.
fn print_diff(name: &str, old: &str, new: &str) -> bool {
    write_stdout(diff_text(name, old, new).as_bytes())
}

/// Write all of `bytes` to stdout; false (with a message) when that fails, so the caller
/// exits 1 instead of reporting success with nothing written.
fn write_stdout(bytes: &[u8]) -> bool {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Ok(()) => true,
        Err(e) => {
            eprintln!("error: cannot write standard output: {e}");
            false
        }
    }
}

/// Write next to the file, keep its permissions, then rename over it. A symbolic link is
/// followed, so the link stays a link and its target is what changes; a file with other hard
/// links is rewritten in place once the new text is complete, so every name sees it (see
/// `crate::output`).
fn write_atomically(path: &Path, contents: &str) -> anyhow::Result<()> {
    crate::output::write_file(path, contents)
}
