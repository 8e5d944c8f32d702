//! Module loading: from root files to every module they `use`, parsed, with load diagnostics.
//!
//! `use a::b::{x};` in `dir/f.trp` reads `dir/a/b.trp`; `use nav::...` is the standard library,
//! embedded from `nav.trp`. All reading goes through a [`FileLoader`], so the rest of the
//! compiler is pure and tests can use in-memory files. Missing or unreadable files, invalid
//! UTF-8 and cycles of `use` are diagnostics at the `use` that caused them.

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId, SourceFiles};
use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};
use trp_grammar::ast::{ItemKind, Module, Span};

/// The embedded standard library.
pub const NAV_SOURCE: &str = include_str!("nav.trp");

/// The name under which the standard library is imported and shown.
pub const NAV_MODULE: &str = "nav";

/// Where source files come from.
pub trait FileLoader {
    /// The bytes of the file at `path`, or why they cannot be had.
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>>;
}

/// Reads from the file system.
#[derive(Debug, Clone, Copy, Default)]
pub struct FsLoader;

/// Largest source file read (a `.trp` program is kilobytes; this bounds memory and time on a
/// wrong path such as a log file).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

impl FileLoader for FsLoader {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        let meta = std::fs::metadata(path)?;
        if meta.is_dir() {
            return Err(std::io::Error::other("is a directory, not a .trp file"));
        }
        // Devices and pipes (`/dev/zero`, a FIFO) could be read forever.
        if !meta.is_file() {
            return Err(std::io::Error::other("not a regular file"));
        }
        if meta.len() > MAX_FILE_BYTES {
            return Err(std::io::Error::other(format!(
                "{} bytes is too large for a .trp file (limit {MAX_FILE_BYTES})",
                meta.len()
            )));
        }
        std::fs::read(path)
    }
}

/// In-memory files, for tests and tools that hold sources already.
#[derive(Debug, Clone, Default)]
pub struct MemoryLoader {
    files: HashMap<PathBuf, Vec<u8>>,
}

impl MemoryLoader {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn with(mut self, path: impl Into<PathBuf>, text: impl Into<Vec<u8>>) -> Self {
        self.insert(path, text);
        self
    }

    pub fn insert(&mut self, path: impl Into<PathBuf>, text: impl Into<Vec<u8>>) {
        self.files.insert(normalize(&path.into()), text.into());
    }
}

impl FileLoader for MemoryLoader {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        self.files
            .get(&normalize(path))
            .cloned()
            .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound))
    }
}

/// Index of a module in [`Loaded::modules`].
pub type ModuleId = usize;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModuleKind {
    /// Named by the user (command line or `compile_source`): its TRPs and concepts are entry
    /// points.
    Root,
    /// Reached through `use`.
    Imported,
    /// The embedded standard library.
    Nav,
}

/// One parsed module.
#[derive(Debug, Clone)]
pub struct LoadedModule {
    pub file: FileId,
    pub path: PathBuf,
    pub kind: ModuleKind,
    pub ast: Module,
    /// Spans of the syntax errors in this file: items overlapping them are not checked further,
    /// so one typo does not give a cascade of errors.
    pub syntax_errors: Vec<Span>,
    /// For each item index that is a `use`, the module it names (`None`: it failed to load).
    pub imports: HashMap<usize, Option<ModuleId>>,
    /// In a file with syntax errors, the names after `enum`/`pred`/`concept`/`trp` in the
    /// text: a definition the parser had to drop may be among them, so unknown-name errors
    /// for these names would only cascade from the syntax error.
    pub maybe_lost_names: Vec<String>,
}

impl LoadedModule {
    /// Does this item (by span) contain a syntax error?
    pub fn item_is_broken(&self, span: Span) -> bool {
        self.syntax_errors
            .iter()
            .any(|e| e.start < span.end.max(span.start + 1) && span.start <= e.start)
    }
}

/// Every module of a program.
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    pub modules: Vec<LoadedModule>,
    /// Root files that could not be read (missing, a directory, not UTF-8): counted as
    /// checked files in summaries, since they were named and judged.
    pub unreadable_roots: usize,
}

/// A root given to [`load`]: a path to read, a name with its text already in hand, or a name
/// with its text and that text's parse (an editor that re-parsed only what an edit touched).
pub enum Root<'a> {
    Path(&'a Path),
    Source {
        name: &'a str,
        text: &'a str,
    },
    /// `parsed` must be what `trp_grammar::parse(&text)` gives; it is used as that.
    Parsed {
        name: &'a str,
        text: String,
        parsed: Box<trp_grammar::Parsed>,
    },
}

/// Load the roots and, transitively, every module they `use`.
pub fn load(
    roots: Vec<Root<'_>>,
    loader: &dyn FileLoader,
    files: &mut SourceFiles,
    diags: &mut Vec<Diagnostic>,
) -> Loaded {
    let mut loaded = Loaded::default();
    let mut by_path: HashMap<PathBuf, ModuleId> = HashMap::new();
    let nav = add_module(
        &mut loaded,
        files,
        diags,
        PathBuf::from("<nav>"),
        NAV_SOURCE.to_string(),
        None,
        ModuleKind::Nav,
    );
    let mut queue: Vec<ModuleId> = Vec::new();
    for root in roots {
        let (path, text, parsed) = match root {
            Root::Path(path) => {
                let key = normalize(path);
                if let Some(&id) = by_path.get(&key) {
                    loaded.modules[id].kind = ModuleKind::Root;
                    continue;
                }
                match read_source(loader, path) {
                    Ok(text) => (key, text, None),
                    Err(why) => {
                        let mut d = Diagnostic::error(
                            why.code,
                            format!("cannot read `{}`: {}", path.display(), why.message),
                        );
                        if let Some((text, span, detail)) = why.bad_text {
                            let file = files.add(path.display().to_string(), text);
                            d = d.at(file, span, detail);
                        } else {
                            d = d.note(
                                "give the path of a `.trp` file, e.g. `examples/nav/wander.trp`",
                            );
                        }
                        diags.push(d);
                        loaded.unreadable_roots += 1;
                        continue;
                    }
                }
            }
            Root::Source { name, text } => (normalize(Path::new(name)), text.to_string(), None),
            Root::Parsed { name, text, parsed } => {
                (normalize(Path::new(name)), text, Some(*parsed))
            }
        };
        let id = add_module(
            &mut loaded,
            files,
            diags,
            path.clone(),
            text,
            parsed,
            ModuleKind::Root,
        );
        let m = &loaded.modules[id];
        if m.ast.items.is_empty() && m.syntax_errors.is_empty() {
            diags.push(
                Diagnostic::error(
                    codes::EMPTY_MODULE,
                    format!("`{}` is empty: it defines nothing", path.display()),
                )
                .at(m.file, Span::new(0, 0), "no items in this file")
                .note("an empty file is usually a truncated write or the wrong path"),
            );
        }
        by_path.insert(path, id);
        queue.push(id);
    }
    while let Some(id) = queue.pop() {
        let uses: Vec<(usize, Vec<String>, Span)> = loaded.modules[id]
            .ast
            .items
            .iter()
            .enumerate()
            .filter_map(|(index, item)| match &item.kind {
                ItemKind::Use(u) if !u.path.is_empty() => Some((
                    index,
                    u.path.iter().map(|p| p.name.clone()).collect(),
                    u.path.iter().fold(u.path[0].span, |s, p| s.to(p.span)),
                )),
                _ => None,
            })
            .collect();
        let file = loaded.modules[id].file;
        let dir = loaded.modules[id]
            .path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        for (index, segments, span) in uses {
            if segments.len() == 1 && segments[0] == NAV_MODULE {
                loaded.modules[id].imports.insert(index, Some(nav));
                continue;
            }
            let mut target = dir.clone();
            for s in &segments {
                target.push(s);
            }
            target.set_extension("trp");
            let target = normalize(&target);
            if let Some(&known) = by_path.get(&target) {
                loaded.modules[id].imports.insert(index, Some(known));
                continue;
            }
            match read_source(loader, &target) {
                Ok(text) => {
                    let new = add_module(
                        &mut loaded,
                        files,
                        diags,
                        target.clone(),
                        text,
                        None,
                        ModuleKind::Imported,
                    );
                    by_path.insert(target, new);
                    loaded.modules[id].imports.insert(index, Some(new));
                    queue.push(new);
                }
                Err(why) => {
                    let what = if why.code == codes::MODULE_NOT_FOUND {
                        format!("module `{}` not found", segments.join("::"))
                    } else {
                        format!("cannot read module `{}`", segments.join("::"))
                    };
                    let mut d = Diagnostic::error(why.code, what).at(
                        file,
                        span,
                        format!("`{}`: {}", target.display(), why.message),
                    );
                    if let Some((text, bad, detail)) = why.bad_text {
                        let bad_file = files.add(target.display().to_string(), text);
                        d = d.label(bad_file, bad, detail);
                    }
                    diags.push(d.note(format!(
                        "`use {}` reads `{}` relative to this file; `nav` is the standard library",
                        segments.join("::"),
                        target.display()
                    )));
                    loaded.modules[id].imports.insert(index, None);
                }
            }
        }
    }
    report_cycles(&loaded, diags);
    loaded
}

struct ReadError {
    code: &'static str,
    message: String,
    /// Invalid UTF-8: the text (lossily decoded) and the span of the first bad byte, so the
    /// diagnostic can show where.
    bad_text: Option<(String, Span, String)>,
}

fn read_source(loader: &dyn FileLoader, path: &Path) -> Result<String, ReadError> {
    let bytes = loader.read(path).map_err(|e| {
        let missing = e.kind() == std::io::ErrorKind::NotFound;
        ReadError {
            code: if missing {
                codes::MODULE_NOT_FOUND
            } else {
                codes::UNREADABLE_FILE
            },
            message: if missing {
                "no such file".to_string()
            } else {
                e.to_string()
            },
            bad_text: None,
        }
    })?;
    match trp_grammar::decode_source(&bytes) {
        Ok(text) => Ok(text.to_string()),
        Err(e) => Err(ReadError {
            code: e.code,
            message: "the file is not valid UTF-8".to_string(),
            bad_text: Some((
                String::from_utf8_lossy(&bytes).into_owned(),
                e.span,
                e.message,
            )),
        }),
    }
}

fn add_module(
    loaded: &mut Loaded,
    files: &mut SourceFiles,
    diags: &mut Vec<Diagnostic>,
    path: PathBuf,
    text: String,
    parsed: Option<trp_grammar::Parsed>,
    kind: ModuleKind,
) -> ModuleId {
    let parsed = parsed.unwrap_or_else(|| trp_grammar::parse(&text));
    let file = files.add(path.display().to_string(), text);
    let mut syntax_errors = Vec::new();
    for e in &parsed.errors {
        syntax_errors.push(e.span);
        diags.push(Diagnostic::from_syntax(e, file));
    }
    let maybe_lost_names = if syntax_errors.is_empty() {
        Vec::new()
    } else {
        defined_names_in_text(files.source(file))
    };
    loaded.modules.push(LoadedModule {
        file,
        path,
        kind,
        ast: parsed.module,
        syntax_errors,
        imports: HashMap::new(),
        maybe_lost_names,
    });
    loaded.modules.len() - 1
}

/// Names that follow a defining keyword anywhere in `text` (a cheap scan, no parsing).
fn defined_names_in_text(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for kw in ["enum ", "pred ", "concept ", "trp "] {
        for (at, _) in text.match_indices(kw) {
            let before_ok = text[..at]
                .chars()
                .next_back()
                .is_none_or(|c| !c.is_alphanumeric() && c != '_');
            let name: String = text[at + kw.len()..]
                .trim_start()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if before_ok && !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// Lexical normalisation (`a/./b/../c` is `a/c`), so one file is loaded once however named.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                // `..` after `..` (or at the start) stays: `../../a` is not `a`.
                let up = matches!(
                    out.components().next_back(),
                    None | Some(Component::ParentDir)
                );
                if up || !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other),
        }
    }
    out
}

/// Report each cycle of `use` once, at the `use` that closes it, with a label at every edge.
fn report_cycles(loaded: &Loaded, diags: &mut Vec<Diagnostic>) {
    // Edges in item order, so the report is deterministic.
    let edges: Vec<Vec<(ModuleId, usize)>> = loaded
        .modules
        .iter()
        .map(|m| {
            let mut e: Vec<(ModuleId, usize)> = m
                .imports
                .iter()
                .filter_map(|(&item, &t)| t.map(|t| (t, item)))
                .collect();
            e.sort_by_key(|&(_, item)| item);
            e
        })
        .collect();
    let graph = crate::graph::Graph {
        succ: edges
            .iter()
            .map(|e| e.iter().map(|&(t, _)| t).collect())
            .collect(),
    };
    for cycle in graph.cycles() {
        // cycle: [m0, m1, ..., mk] with edges m_i -> m_{i+1} and mk -> m0.
        let mut labels = Vec::new();
        for (i, &from) in cycle.iter().enumerate() {
            let to = cycle[(i + 1) % cycle.len()];
            if let Some(&(_, item)) = edges[from].iter().find(|&&(t, _)| t == to) {
                let m = &loaded.modules[from];
                if let Some(it) = m.ast.items.get(item) {
                    labels.push((
                        m.file,
                        it.span,
                        loaded.modules[to].path.display().to_string(),
                    ));
                }
            }
        }
        let Some((file, span, to)) = labels.first().cloned() else {
            continue;
        };
        let names: Vec<String> = cycle
            .iter()
            .chain(cycle.first())
            .map(|&m| format!("`{}`", loaded.modules[m].path.display()))
            .collect();
        let mut d = Diagnostic::error(codes::IMPORT_CYCLE, "cycle of `use` between modules").at(
            file,
            span,
            format!("imports `{to}`"),
        );
        for (file, span, to) in labels.into_iter().skip(1) {
            d = d.label(file, span, format!("which imports `{to}`"));
        }
        diags.push(
            d.note(format!("the cycle: {}", names.join(" -> ")))
                .help("move the shared definitions into a module that both can import"),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defining_keywords_are_found_in_text() {
        let names = defined_names_in_text("concept front_zone(S: State\n xtrp no\ntrp  w(");
        assert_eq!(names, ["front_zone", "w"]);
    }

    #[test]
    fn normalize_keeps_leading_parents() {
        assert_eq!(
            normalize(Path::new("../../nav/goto.trp")),
            PathBuf::from("../../nav/goto.trp")
        );
        assert_eq!(normalize(Path::new("a/../../b")), PathBuf::from("../b"));
    }

    #[test]
    fn normalize_removes_dots() {
        assert_eq!(
            normalize(Path::new("a/./b/../c.trp")),
            PathBuf::from("a/c.trp")
        );
        assert_eq!(normalize(Path::new("../x.trp")), PathBuf::from("../x.trp"));
    }
}
