//! Diagnostics: what the checker says about a program, and how it is shown.
//!
//! A [`Diagnostic`] has a code (see [`crate::codes`]), a severity, a message, an optional
//! primary label (file + span + message), secondary labels, notes and an optional help line.
//! [`SourceFiles`] stores every file the compiler read, so diagnostics can be rendered like
//! rustc's (codespan-reporting, ASCII borders) or as one JSON object per line for tools.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::{Files, SimpleFiles};
use codespan_reporting::term;
use codespan_reporting::term::termcolor::{Buffer, WriteColor};
use serde::Serialize;
use trp_grammar::ast::Span;

/// Index of a file in [`SourceFiles`].
pub type FileId = usize;

/// Every source file the compiler read, by [`FileId`].
#[derive(Debug, Clone)]
pub struct SourceFiles {
    files: SimpleFiles<String, String>,
    count: usize,
}

impl Default for SourceFiles {
    fn default() -> Self {
        SourceFiles {
            files: SimpleFiles::new(),
            count: 0,
        }
    }
}

impl SourceFiles {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a file; `name` is what diagnostics print (a path as given, or `<nav>`).
    pub fn add(&mut self, name: impl Into<String>, source: impl Into<String>) -> FileId {
        self.count += 1;
        self.files.add(name.into(), source.into())
    }

    pub fn len(&self) -> usize {
        self.count
    }

    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    pub fn name(&self, file: FileId) -> &str {
        self.files
            .get(file)
            .map(|f| f.name().as_str())
            .unwrap_or("<unknown>")
    }

    pub fn source(&self, file: FileId) -> &str {
        self.files
            .get(file)
            .map(|f| f.source().as_str())
            .unwrap_or("")
    }

    /// 1-based line and column (in characters) of a byte offset; offsets past the end or
    /// inside a character are clamped so that no span can make this fail.
    pub fn line_col(&self, file: FileId, byte: usize) -> (usize, usize) {
        let byte = clamp_to_boundary(self.source(file), byte);
        match self.files.location(file, byte) {
            Ok(loc) => (loc.line_number, loc.column_number),
            Err(_) => (1, 1),
        }
    }

    fn inner(&self) -> &SimpleFiles<String, String> {
        &self.files
    }
}

/// The largest char boundary `<= byte` inside `source`.
fn clamp_to_boundary(source: &str, byte: usize) -> usize {
    let mut b = byte.min(source.len());
    while b > 0 && !source.is_char_boundary(b) {
        b -= 1;
    }
    b
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Warning,
    Error,
}

/// A place in a file with a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Label {
    pub file: FileId,
    pub span: Span,
    pub message: String,
}

impl Label {
    pub fn new(file: FileId, span: Span, message: impl Into<String>) -> Self {
        Label {
            file,
            span,
            message: message.into(),
        }
    }
}

/// One finding of the compiler.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// `E0102`, `W0005`, ... (see [`crate::codes::CODES`]).
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    /// Where it is; `None` for problems without a place (a file named on the command line
    /// that cannot be read).
    pub primary: Option<Label>,
    pub secondary: Vec<Label>,
    pub notes: Vec<String>,
    /// A suggested fix, shown as `= help: ...`.
    pub help: Option<String>,
    /// A machine-applicable edit for the help, for editors and `--message-format json`.
    pub fix: Option<Fix>,
}

/// Replace the text at `span` of `file` with `replacement`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fix {
    pub file: FileId,
    pub span: Span,
    pub replacement: String,
}

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(code, Severity::Error, message)
    }

    pub fn warning(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(code, Severity::Warning, message)
    }

    fn new(code: &'static str, severity: Severity, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            notes: Vec::new(),
            help: None,
            fix: None,
        }
    }

    pub fn at(mut self, file: FileId, span: Span, message: impl Into<String>) -> Self {
        self.primary = Some(Label::new(file, span, message));
        self
    }

    pub fn label(mut self, file: FileId, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label::new(file, span, message));
        self
    }

    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Attach a machine-applicable edit.
    pub fn fix(mut self, file: FileId, span: Span, replacement: impl Into<String>) -> Self {
        self.fix = Some(Fix {
            file,
            span,
            replacement: replacement.into(),
        });
        self
    }

    pub fn help_opt(mut self, help: Option<String>) -> Self {
        if help.is_some() {
            self.help = help;
        }
        self
    }

    /// A syntax error of the grammar crate (codes E0001..E0099) in `file`.
    pub fn from_syntax(e: &trp_grammar::SyntaxError, file: FileId) -> Self {
        // The message already says what was expected; the label only points.
        let mut d = Diagnostic::error(e.code, e.message.clone()).at(file, e.span, "");
        for (span, note) in &e.labels {
            d = d.label(file, *span, note.clone());
        }
        d.help = e.help.clone();
        d
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// How [`render`] shows diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MessageFormat {
    /// rustc-like text with source snippets.
    #[default]
    Human,
    /// One JSON object per diagnostic per line.
    Json,
}

/// Render diagnostics as text (human, optionally with ANSI colour) or JSON lines.
pub fn render(
    diagnostics: &[Diagnostic],
    files: &SourceFiles,
    color: bool,
    format: MessageFormat,
) -> String {
    match format {
        MessageFormat::Human => render_human(diagnostics, files, color),
        MessageFormat::Json => diagnostics
            .iter()
            .map(|d| {
                let mut line =
                    serde_json::to_string(&to_json(d, files)).unwrap_or_else(|_| String::new());
                line.push('\n');
                line
            })
            .collect(),
    }
}

/// Whether `c` must not reach a terminal raw: C0 controls (but tab and newline), DEL, C1
/// controls and bidirectional controls. A raw ESC in a snippet could recolour or clear the
/// terminal, a bidi control reorder what is shown.
fn is_unsafe(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t') || trp_grammar::lexer::is_bidi(c)
}

/// `source` with every unsafe character replaced by a visible one of the same length in
/// bytes, so every span stays valid: `?` for each byte of a control character, U+FFFD (three
/// bytes, like every bidi control) for a bidi control. A CR before LF is a line ending, kept.
fn visible_source(source: &str) -> String {
    let mut out = String::with_capacity(source.len());
    let mut chars = source.chars().peekable();
    while let Some(c) = chars.next() {
        let line_ending = c == '\r' && chars.peek() == Some(&'\n');
        if line_ending || !is_unsafe(c) {
            out.push(c);
        } else if c.len_utf8() == '\u{FFFD}'.len_utf8() {
            out.push('\u{FFFD}');
        } else {
            out.extend(std::iter::repeat_n('?', c.len_utf8()));
        }
    }
    out
}

/// `text` (a message, a file name) with the characters that could control a terminal
/// (controls but tab and newline, bidi controls) escaped (`\u{1b}`).
pub fn visible_text(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(is_unsafe) {
        return std::borrow::Cow::Borrowed(text);
    }
    std::borrow::Cow::Owned(
        text.chars()
            .map(|c| {
                if is_unsafe(c) {
                    c.escape_unicode().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect(),
    )
}

/// The files as they may be shown on a terminal (see [`visible_source`]); `None` when every
/// name and source already is.
fn visible_files(files: &SourceFiles) -> Option<SourceFiles> {
    let ids = 0..files.len();
    // (A CRLF file is copied too; its line endings are kept.)
    let unsafe_file = |id: usize| {
        files.name(id).chars().any(is_unsafe) || files.source(id).chars().any(is_unsafe)
    };
    if !ids.clone().any(unsafe_file) {
        return None;
    }
    let mut out = SourceFiles::new();
    for id in ids {
        out.add(
            visible_text(files.name(id)).into_owned(),
            visible_source(files.source(id)),
        );
    }
    Some(out)
}

/// A diagnostic whose texts are safe to print (see [`visible_text`]).
fn visible_diagnostic(d: &Diagnostic) -> Diagnostic {
    let label = |l: &Label| Label {
        message: visible_text(&l.message).into_owned(),
        ..l.clone()
    };
    Diagnostic {
        message: visible_text(&d.message).into_owned(),
        primary: d.primary.as_ref().map(label),
        secondary: d.secondary.iter().map(label).collect(),
        notes: d
            .notes
            .iter()
            .map(|n| visible_text(n).into_owned())
            .collect(),
        help: d.help.as_deref().map(|h| visible_text(h).into_owned()),
        ..d.clone()
    }
}

fn render_human(diagnostics: &[Diagnostic], files: &SourceFiles, color: bool) -> String {
    // Source text, names and messages go to a terminal: nothing in them may control it.
    let safe_files = visible_files(files);
    let files = safe_files.as_ref().unwrap_or(files);
    let mut buffer = if color {
        Buffer::ansi()
    } else {
        Buffer::no_color()
    };
    let config = term::Config {
        chars: term::Chars::ascii(),
        ..term::Config::default()
    };
    for d in diagnostics {
        let d = &visible_diagnostic(d);
        // codespan prints whole source lines: a label on a huge line (a minified or generated
        // file) would print megabytes per diagnostic, so such diagnostics get one plain line.
        if d.primary
            .iter()
            .chain(&d.secondary)
            .any(|l| on_long_line(files, l))
        {
            write_plain(&mut buffer, d, files);
            continue;
        }
        let cs_diag = to_codespan(d, files);
        if term::emit(&mut buffer, &config, files.inner(), &cs_diag).is_err() {
            // A label codespan cannot place: still say what the problem is.
            write_plain(&mut buffer, d, files);
        }
    }
    String::from_utf8_lossy(buffer.as_slice()).into_owned()
}

/// Source lines longer than this are not shown in snippets.
const MAX_SNIPPET_LINE: usize = 500;

fn on_long_line(files: &SourceFiles, label: &Label) -> bool {
    let source = files.source(label.file);
    let at = clamp_to_boundary(source, label.span.start as usize);
    let start = source[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = source[at..].find('\n').map_or(source.len(), |i| at + i);
    end - start > MAX_SNIPPET_LINE
}

fn write_plain(out: &mut impl WriteColor, d: &Diagnostic, files: &SourceFiles) {
    let sev = match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    let _ = writeln!(out, "{sev}[{}]: {}", d.code, d.message);
    if let Some(l) = &d.primary {
        let (line, col) = files.line_col(l.file, l.span.start as usize);
        let _ = writeln!(
            out,
            "  --> {}:{line}:{col}: {} (line too long to show)",
            files.name(l.file),
            l.message
        );
    }
    for l in &d.secondary {
        let (line, col) = files.line_col(l.file, l.span.start as usize);
        let _ = writeln!(
            out,
            "  --> {}:{line}:{col}: {}",
            files.name(l.file),
            l.message
        );
    }
    for n in &d.notes {
        let _ = writeln!(out, "  = note: {n}");
    }
    if let Some(h) = &d.help {
        let _ = writeln!(out, "  = help: {h}");
    }
    let _ = writeln!(out);
}

fn clamp_span(files: &SourceFiles, label: &Label) -> std::ops::Range<usize> {
    let source = files.source(label.file);
    let start = clamp_to_boundary(source, label.span.start as usize);
    let end = clamp_to_boundary(source, label.span.end as usize).max(start);
    start..end
}

fn to_codespan(d: &Diagnostic, files: &SourceFiles) -> cs::Diagnostic<FileId> {
    let severity = match d.severity {
        Severity::Error => cs::Severity::Error,
        Severity::Warning => cs::Severity::Warning,
    };
    let mut labels = Vec::new();
    if let Some(p) = &d.primary {
        labels.push(cs::Label::primary(p.file, clamp_span(files, p)).with_message(&p.message));
    }
    for s in &d.secondary {
        labels.push(cs::Label::secondary(s.file, clamp_span(files, s)).with_message(&s.message));
    }
    let mut notes: Vec<String> = d.notes.iter().map(|n| format!("note: {n}")).collect();
    if let Some(h) = &d.help {
        notes.push(format!("help: {h}"));
    }
    cs::Diagnostic::new(severity)
        .with_code(d.code)
        .with_message(&d.message)
        .with_labels(labels)
        .with_notes(notes)
}

#[derive(Serialize)]
struct JsonLabel<'a> {
    file: &'a str,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
    message: &'a str,
}

#[derive(Serialize)]
struct JsonFix<'a> {
    file: &'a str,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
    replacement: &'a str,
}

#[derive(Serialize)]
struct JsonPos {
    line: usize,
    column: usize,
}

#[derive(Serialize)]
struct JsonDiagnostic<'a> {
    code: &'a str,
    severity: Severity,
    message: &'a str,
    file: Option<&'a str>,
    line: Option<usize>,
    column: Option<usize>,
    end: Option<JsonPos>,
    labels: Vec<JsonLabel<'a>>,
    notes: &'a [String],
    help: Option<&'a str>,
    fix: Option<JsonFix<'a>>,
}

fn json_label<'a>(l: &'a Label, files: &'a SourceFiles) -> JsonLabel<'a> {
    let (line, column) = files.line_col(l.file, l.span.start as usize);
    let (end_line, end_column) = files.line_col(l.file, l.span.end as usize);
    JsonLabel {
        file: files.name(l.file),
        line,
        column,
        end_line,
        end_column,
        message: &l.message,
    }
}

fn to_json<'a>(d: &'a Diagnostic, files: &'a SourceFiles) -> JsonDiagnostic<'a> {
    let primary = d.primary.as_ref().map(|p| json_label(p, files));
    JsonDiagnostic {
        code: d.code,
        severity: d.severity,
        message: &d.message,
        file: primary.as_ref().map(|p| p.file),
        line: primary.as_ref().map(|p| p.line),
        column: primary.as_ref().map(|p| p.column),
        end: primary.as_ref().map(|p| JsonPos {
            line: p.end_line,
            column: p.end_column,
        }),
        labels: d.secondary.iter().map(|l| json_label(l, files)).collect(),
        notes: &d.notes,
        help: d.help.as_deref(),
        fix: d.fix.as_ref().map(|f| {
            let (line, column) = files.line_col(f.file, f.span.start as usize);
            let (end_line, end_column) = files.line_col(f.file, f.span.end as usize);
            JsonFix {
                file: files.name(f.file),
                line,
                column,
                end_line,
                end_column,
                replacement: &f.replacement,
            }
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (SourceFiles, Vec<Diagnostic>) {
        let mut files = SourceFiles::new();
        let f = files.add(
            "w.trp",
            "trp w(S: State) -> Action {\n    go_fwd :- clsest_obst(S).\n}\n",
        );
        let d = Diagnostic::error("E0102", "unknown predicate `clsest_obst`")
            .at(f, Span::new(42, 53), "not defined")
            .help("a predicate with a similar name exists: `closest_obst`");
        (files, vec![d])
    }

    #[test]
    fn human_rendering_names_code_file_line_and_column() {
        let (files, diags) = sample();
        let text = render(&diags, &files, false, MessageFormat::Human);
        assert!(
            text.contains("error[E0102]: unknown predicate `clsest_obst`"),
            "{text}"
        );
        assert!(text.contains("--> w.trp:2:15"), "{text}");
        assert!(
            text.contains("help: a predicate with a similar name"),
            "{text}"
        );
    }

    #[test]
    fn json_rendering_is_one_object_per_line() {
        let (files, diags) = sample();
        let text = render(&diags, &files, false, MessageFormat::Json);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1);
        let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
        assert_eq!(v["code"], "E0102");
        assert_eq!(v["severity"], "error");
        assert_eq!(v["file"], "w.trp");
        assert_eq!(v["line"], 2);
        assert_eq!(v["column"], 15);
        assert_eq!(v["end"]["column"], 26);
    }

    #[test]
    fn control_and_bidi_characters_never_reach_the_terminal_raw() {
        let mut files = SourceFiles::new();
        let src = "trp a(S: State) -> Action { \u{1b}[31m stop. } // \u{202e} x\u{7f}\u{9b}\n";
        let f = files.add("a\u{1b}[2Jb.trp", src);
        let esc = src.find('\u{1b}').unwrap();
        let bidi = src.find('\u{202e}').unwrap();
        let d = Diagnostic::error("E0002", "unexpected character")
            .at(f, Span::new(esc, esc + 1), "here")
            .label(f, Span::new(bidi, bidi + 3), "bidi \u{202e} here");
        let text = render(&[d], &files, false, MessageFormat::Human);
        for c in ['\u{1b}', '\u{202e}', '\u{7f}', '\u{9b}'] {
            assert!(!text.contains(c), "{c:?} in {text}");
        }
        // Same byte length, so the labels still point at the right columns.
        assert!(text.contains("{ ?[31m stop. } // \u{FFFD} x???"), "{text}");
        assert!(text.contains("a\\u{1b}[2Jb.trp:1:29"), "{text}");
        assert!(text.contains("bidi \\u{202e} here"), "{text}");
    }

    #[test]
    fn spans_out_of_range_or_inside_a_character_do_not_break_rendering() {
        let mut files = SourceFiles::new();
        let f = files.add("u.trp", "é");
        let d = Diagnostic::error("E0100", "x").at(f, Span::new(1, 900), "here");
        let text = render(
            std::slice::from_ref(&d),
            &files,
            false,
            MessageFormat::Human,
        );
        assert!(text.contains("error[E0100]"));
        let json = render(&[d], &files, false, MessageFormat::Json);
        assert!(json.contains("\"line\":1"));
    }
}
