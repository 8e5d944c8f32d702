//! `trp diff OLD.trp NEW.trp`: what changed between two programs, in structure (the checked
//! trees, not their text: see `trp_compiler::diff`) and, with `--states`, in behaviour on
//! recorded states. Output for a terminal (coloured on a tty, plain when piped or with
//! `NO_COLOR`), `--format markdown` for a review comment, `--format json` (schema in
//! `book/src/reference/diff.schema.json`). Exit 0 same, 1 different, 2 error, as diff(1).
//!
//! Given seven arguments it is git's external diff driver (`path old-file old-hex old-mode
//! new-file new-hex new-mode`): it then exits 0 whatever it found, since git stops at a
//! driver that fails, and a side that does not check is shown as a plain text diff.

use anstyle::{AnsiColor, Style};
use anyhow::{bail, Context};
use serde::Serialize;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::diff::behaviour::{Behaviour, Comparison, Fired};
use trp_compiler::diff::{self, Change, Detail, Diff, ItemDiff, Side, Status};
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::Program;
use trp_compiler::load::ModuleKind;
use trp_compiler::MessageFormat;
use trp_grammar::ast::{ItemKind, Module};
use trp_runtime::Action;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Lines for a terminal, coloured when it is one.
    Terminal,
    /// Markdown for a review comment.
    Markdown,
    /// One JSON object (schema in the book's reference).
    Json,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Color {
    Auto,
    Always,
    Never,
}

#[derive(clap::Args)]
pub struct Args {
    /// OLD.trp NEW.trp; or the seven arguments git passes a diff driver
    /// (`git config diff.trp.command "trp diff"` with `*.trp diff=trp` in .gitattributes).
    #[arg(required = true, num_args = 2..=7, value_name = "OLD.trp NEW.trp")]
    pub files: Vec<PathBuf>,
    /// How to print the differences.
    #[arg(long, value_enum, default_value_t = Format::Terminal)]
    pub format: Format,
    /// Colour the terminal output (auto: when standard output is a terminal and NO_COLOR is
    /// unset).
    #[arg(long, value_enum, default_value_t = Color::Auto)]
    pub color: Color,
    /// High-level traces (.jsonl, plain or gzip): tick both programs on every recorded state
    /// and say where they choose differently.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub states: Vec<PathBuf>,
    /// The TRP to compare on the states, by its new name (default: the new file's only TRP).
    #[arg(long = "trp", value_name = "NAME", requires = "states")]
    pub trp: Option<String>,
    /// How many differing states to show.
    #[arg(long, default_value_t = 3, value_name = "N", requires = "states")]
    pub examples: usize,
    /// Write a `trp render`-style SVG picture of each example state into DIR
    /// (`example-1.svg`, ...).
    #[arg(long, value_name = "DIR", requires = "states")]
    pub render: Option<PathBuf>,
}

/// One side, checked.
struct Loaded {
    /// As shown: the path given (or git's path for both sides).
    name: String,
    text: String,
    module: Module,
    program: Option<Program>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match run_checked(&args) {
        Ok(code) => Ok(code),
        // A closed pipe is main's to handle (exit 141, nothing printed).
        Err(e) if crate::output::is_stdout_broken_pipe(&e) => Err(e),
        Err(e) => {
            eprintln!("error: {e:#}");
            Ok(ExitCode::from(if args.files.len() == 7 { 0 } else { 2 }))
        }
    }
}

fn run_checked(args: &Args) -> anyhow::Result<ExitCode> {
    let git = match args.files.len() {
        2 => None,
        7 => Some(args.files[0].display().to_string()),
        n => bail!(
            "trp diff takes OLD.trp NEW.trp (or the seven arguments of a git diff driver), \
             not {n} paths"
        ),
    };
    let (old_path, new_path) = match git {
        Some(_) => (&args.files[1], &args.files[4]),
        None => (&args.files[0], &args.files[1]),
    };
    let label = |p: &Path, side: &str| match &git {
        Some(name) => format!("{side}/{name}"),
        None => p.display().to_string(),
    };
    let old = load(old_path, label(old_path, "a"), git.is_some());
    let new = load(new_path, label(new_path, "b"), git.is_some());
    let (old, new) = match (old, new) {
        (Ok(o), Ok(n)) => (o, n),
        (o, n) => {
            if git.is_some() {
                return text_fallback(old_path, new_path, git.as_deref().unwrap_or(""));
            }
            let _ = (o, n);
            return Ok(ExitCode::from(2));
        }
    };
    let structural = diff::diff(
        Side {
            module: &old.module,
            text: &old.text,
        },
        Side {
            module: &new.module,
            text: &new.text,
        },
    );
    let behaviour = if args.states.is_empty() {
        None
    } else {
        Some(behaviour(args, &old, &new, &structural)?)
    };
    let color = match args.color {
        Color::Always => true,
        Color::Never => false,
        Color::Auto => {
            anstream::AutoStream::choice(&std::io::stdout()) != anstream::ColorChoice::Never
        }
    };
    let text = match args.format {
        Format::Terminal => {
            let styled = terminal(&old.name, &new.name, &structural, behaviour.as_ref());
            if color {
                styled
            } else {
                anstream::adapter::strip_str(&styled).to_string()
            }
        }
        Format::Markdown => markdown(&old.name, &new.name, &structural, behaviour.as_ref()),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&Report {
                old: &old.name,
                new: &new.name,
                same: structural.is_empty(),
                items: &structural.items,
                behaviour: behaviour.as_ref(),
            })?;
            s.push('\n');
            s
        }
    };
    crate::output::print(text)?;
    if let (Some(dir), Some(b)) = (&args.render, &behaviour) {
        render(dir, b)?;
    }
    let same = structural.is_empty() && behaviour.as_ref().is_none_or(|b| b.differ == 0);
    Ok(if same || git.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The JSON output.
#[derive(Serialize)]
struct Report<'a> {
    old: &'a str,
    new: &'a str,
    same: bool,
    items: &'a [ItemDiff],
    #[serde(skip_serializing_if = "Option::is_none")]
    behaviour: Option<&'a Behaviour>,
}

/// Compile one side; its diagnostics go to stderr. `Err` when it has errors (already shown).
/// Git's `/dev/null` (a file added or deleted) is the empty program.
fn load(path: &Path, name: String, git: bool) -> Result<Loaded, ()> {
    if git && path == Path::new("/dev/null") {
        return Ok(Loaded {
            name,
            text: String::new(),
            module: trp_grammar::parse("").module,
            program: None,
        });
    }
    let compilation = trp_compiler::compile_files(&[path.to_path_buf()]);
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    if compilation.has_errors() || git {
        // In git's driver, warnings would repeat on every `git log -p`; errors are shown.
        if compilation.has_errors() {
            eprint!("{}", compilation.render(color, MessageFormat::Human));
        }
    } else {
        eprint!("{}", compilation.render(color, MessageFormat::Human));
    }
    if compilation.has_errors() {
        eprintln!(
            "error: {}: {} error{}; trp diff compares checked programs",
            path.display(),
            compilation.error_count(),
            if compilation.error_count() == 1 {
                ""
            } else {
                "s"
            }
        );
        return Err(());
    }
    let root = compilation
        .semantics
        .loaded
        .modules
        .iter()
        .find(|m| m.kind == ModuleKind::Root);
    let Some(root) = root else {
        eprintln!("error: {}: nothing was read", path.display());
        return Err(());
    };
    Ok(Loaded {
        name,
        text: compilation.files.source(root.file).to_string(),
        module: root.ast.clone(),
        program: compilation.program,
    })
}

/// In git's driver, when a side does not check: a unified diff of the text, so `git diff`
/// still shows something.
fn text_fallback(old: &Path, new: &Path, name: &str) -> anyhow::Result<ExitCode> {
    let read = |p: &Path| -> anyhow::Result<String> {
        let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
        Ok(String::from_utf8_lossy(&bytes).into_owned())
    };
    let (a, b) = (read(old)?, read(new)?);
    let diff = similar::TextDiff::from_lines(&a, &b);
    let text = diff
        .unified_diff()
        .header(&format!("a/{name}"), &format!("b/{name}"))
        .to_string();
    crate::output::print(format!(
        "trp diff: a side does not check (see above); the text differs:\n{text}"
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// Tick both programs on every state of `--states`.
fn behaviour(args: &Args, old: &Loaded, new: &Loaded, d: &Diff) -> anyhow::Result<Behaviour> {
    let (Some(op), Some(np)) = (&old.program, &new.program) else {
        bail!("--states needs two programs that compile");
    };
    let new_name = match &args.trp {
        Some(n) => n.clone(),
        None => {
            let trps: Vec<&str> = new
                .module
                .items
                .iter()
                .filter_map(|i| match &i.kind {
                    ItemKind::Trp(t) => Some(t.name.name.as_str()),
                    _ => None,
                })
                .collect();
            match trps.as_slice() {
                [one] => one.to_string(),
                [] => bail!("{}: declares no TRP to tick; name one with --trp", new.name),
                many => bail!(
                    "{}: declares {} TRPs ({}); name the one to compare with --trp",
                    new.name,
                    many.len(),
                    many.join(", ")
                ),
            }
        }
    };
    // Its old name: the one the diff renamed to it, or the same.
    let old_name = d
        .renamed
        .iter()
        .find(|(_, n)| **n == new_name)
        .map_or(new_name.clone(), |(o, _)| o.clone());
    let top = |p: &Program, l: &Loaded, name: &str| -> anyhow::Result<Interpreter> {
        let id = super::program::find_trp(p, Path::new(&l.name), name)?;
        Ok(Interpreter::new(Arc::new(p.clone()), id)?)
    };
    let mut cmp = Comparison::new(
        top(op, old, &old_name)?,
        top(np, new, &new_name)?,
        args.examples,
    );
    for path in &args.states {
        let name = path.display().to_string();
        if !std::fs::metadata(path)
            .with_context(|| format!("cannot open {name}"))?
            .is_file()
        {
            bail!("cannot open {name}: not a regular file");
        }
        for item in trp_learn::trace::read_trace(path)? {
            let (line, rec) = item.map_err(|e| anyhow::anyhow!("{}", stops_here(e)))?;
            cmp.observe(&rec.state, rec.t, || format!("{name}:{line}"));
        }
    }
    let b = cmp.finish();
    if b.states == 0 {
        bail!("--states: the files hold no records");
    }
    if let Some(f) = &b.first_fault {
        eprintln!(
            "warning: {} old and {} new ticks faulted and answered `stop` (first: {f})",
            b.old_faults, b.new_faults
        );
    }
    Ok(b)
}

/// A bad record ends the run (the reader's "skipped" is for readers that go on).
fn stops_here(e: trp_learn::trace::TraceError) -> String {
    let text = e.to_string();
    match text.strip_suffix("; skipped") {
        Some(t) => format!("{t}; trp diff stops at the first bad record"),
        None => text,
    }
}

fn render(dir: &Path, b: &Behaviour) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for (k, e) in b.examples.iter().enumerate() {
        let frame = trp_sim::draw::Frame {
            t: e.t,
            pose: e.state.robot,
            scan: Vec::new(),
            landmarks: e.state.landmarks.clone(),
            goal: e.state.goal,
            // The picture's action is the new program's; the old one's is in the caption
            // of the report.
            action: Some(e.new_action),
        };
        let svg = trp_sim::draw::draw_tick(e.index as usize, &frame);
        let path = dir.join(format!("example-{}.svg", k + 1));
        crate::output::write_file(&path, svg)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Terminal

const ADDED: Style = AnsiColor::Green.on_default();
const REMOVED: Style = AnsiColor::Red.on_default();
const CHANGED: Style = AnsiColor::Yellow.on_default();
const HEADING: Style = Style::new().bold();
const DIM: Style = Style::new().dimmed();

fn paint(style: Style, text: &str) -> String {
    format!("{style}{text}{style:#}")
}

fn terminal(old: &str, new: &str, d: &Diff, b: Option<&Behaviour>) -> String {
    let mut out = String::new();
    if d.is_empty() {
        let _ = writeln!(out, "{old} and {new}: no structural difference");
    } else {
        let n = d.items.len();
        let _ = writeln!(
            out,
            "{old} → {new}: {n} item{} differ{}",
            if n == 1 { "" } else { "s" },
            if n == 1 { "s" } else { "" }
        );
    }
    for item in &d.items {
        out.push('\n');
        let kw = item.kind.keyword();
        let place = match (item.old_line, item.new_line) {
            (Some(a), Some(b)) => format!("{old}:{a} → {new}:{b}"),
            (Some(a), None) => format!("{old}:{a}"),
            (None, Some(b)) => format!("{new}:{b}"),
            (None, None) => String::new(),
        };
        match item.status {
            Status::Added => {
                let _ = writeln!(
                    out,
                    "{} {}",
                    paint(ADDED.bold(), &format!("+ {kw} {}", item.name)),
                    paint(DIM, &format!("({place})"))
                );
            }
            Status::Removed => {
                let _ = writeln!(
                    out,
                    "{} {}",
                    paint(REMOVED.bold(), &format!("- {kw} {}", item.name)),
                    paint(DIM, &format!("({place})"))
                );
            }
            Status::Renamed => {
                let _ = writeln!(
                    out,
                    "{} {}",
                    paint(
                        CHANGED.bold(),
                        &format!(
                            "~ {kw} {} renamed to {} (same body)",
                            item.old_name.as_deref().unwrap_or("?"),
                            item.name
                        )
                    ),
                    paint(DIM, &format!("({place})"))
                );
            }
            Status::Changed => {
                let _ = writeln!(
                    out,
                    "{} {}",
                    paint(HEADING, &format!("~ {kw} {}", item.name)),
                    paint(DIM, &format!("({place})"))
                );
            }
        }
        if let Some(text) = &item.text {
            let style = if item.status == Status::Added {
                ADDED
            } else {
                REMOVED
            };
            for l in text.lines() {
                let _ = writeln!(out, "    {}", paint(style, l));
            }
        }
        for c in &item.changes {
            change_terminal(&mut out, c);
        }
    }
    if let Some(b) = b {
        out.push('\n');
        behaviour_terminal(&mut out, b);
    }
    out
}

fn change_terminal(out: &mut String, c: &Change) {
    let line = |out: &mut String, style: Style, head: &str, rest: &str| {
        if rest.is_empty() {
            let _ = writeln!(out, "  {}", paint(style, head));
        } else {
            let _ = writeln!(out, "  {} {rest}", paint(style, head));
        }
    };
    match c {
        Change::Signature { old, new } => {
            line(out, CHANGED, "signature", "");
            let _ = writeln!(out, "      {}", paint(REMOVED, old));
            let _ = writeln!(out, "    → {}", paint(ADDED, new));
        }
        Change::VariantAdded { name } => line(out, ADDED, "+ variant", name),
        Change::VariantRemoved { name } => line(out, REMOVED, "- variant", name),
        Change::VariantRenamed { old, new } => {
            line(out, CHANGED, "variant renamed", &format!("{old} → {new}"))
        }
        Change::ImportAdded { name } => line(out, ADDED, "+ import", name),
        Change::ImportRemoved { name } => line(out, REMOVED, "- import", name),
        Change::RuleAdded { rule } => line(
            out,
            ADDED,
            &format!("+ rule {}:", rule.index),
            &paint(ADDED, &rule.text),
        ),
        Change::RuleRemoved { rule } => line(
            out,
            REMOVED,
            &format!("- rule {}:", rule.index),
            &paint(REMOVED, &rule.text),
        ),
        Change::RuleMoved {
            old,
            new,
            overtaken,
            can_change_decisions,
        } => {
            line(
                out,
                CHANGED,
                &format!("↕ rule {} moved to {}:", old.index, new.index),
                &new.text,
            );
            let _ = writeln!(
                out,
                "      {}",
                move_effect(*can_change_decisions, overtaken, false)
            );
        }
        Change::RuleChanged { old, new, details } => {
            let at = if old.index == new.index {
                format!("~ rule {}", new.index)
            } else {
                format!("~ rule {} (now {})", old.index, new.index)
            };
            line(out, CHANGED, &at, "");
            let _ = writeln!(out, "      {}", paint(REMOVED, &old.text));
            let _ = writeln!(out, "    → {}", paint(ADDED, &new.text));
            for d in details {
                let _ = writeln!(out, "      {}", detail_text(d, false));
            }
        }
        Change::EntryAdded { text } => line(out, ADDED, "+", text),
        Change::EntryRemoved { text } => line(out, REMOVED, "-", text),
        Change::EntryChanged { old, new } => {
            line(out, CHANGED, "~", &format!("{old}  →  {new}"));
        }
    }
}

/// Program text: as code in Markdown, as it is on a terminal.
fn code(s: &str, md: bool) -> String {
    if md {
        format!("`{s}`")
    } else {
        s.to_string()
    }
}

fn detail_text(d: &Detail, md: bool) -> String {
    match d {
        Detail::Head { old, new } => {
            format!("head: {}  →  {}", code(old, md), code(new, md))
        }
        Detail::Threshold {
            old,
            new,
            old_quantity,
            new_quantity,
            ..
        } => format!(
            "threshold {} → {}:  {}  →  {}",
            old_quantity,
            new_quantity,
            code(old, md),
            code(new, md)
        ),
        Detail::LiteralChanged { old, new } => {
            format!("literal: {}  →  {}", code(old, md), code(new, md))
        }
        Detail::LiteralAdded { text } => format!("+ literal {}", code(text, md)),
        Detail::LiteralRemoved { text } => format!("- literal {}", code(text, md)),
        Detail::LiteralsReordered { old, new } => format!(
            "literals reordered (which solution is found first may change): {}  →  {}",
            code(old, md),
            code(new, md)
        ),
    }
}

/// What a move can change: order matters in a first-match list.
fn move_effect(can_change: bool, overtaken: &[diff::Overtaken], md: bool) -> String {
    if overtaken.is_empty() {
        return "order matters (first match wins), but no rule kept on both sides changed \
                places with it"
            .to_string();
    }
    let mut parts = Vec::new();
    for o in overtaken {
        let effect = if o.old_choice == o.new_choice {
            format!(
                "both choose {}, so nothing changes",
                code(&o.old_choice, md)
            )
        } else {
            format!(
                "old chose {}, new chooses {}",
                code(&o.old_choice, md),
                code(&o.new_choice, md)
            )
        };
        parts.push(format!(
            "on states where both it and rule {} (now {}) `{}` apply: {effect}",
            o.old_index, o.new_index, o.text
        ));
    }
    let lead = if can_change {
        "order matters (first match wins)"
    } else {
        "order matters (first match wins), yet no decision changes"
    };
    format!("{lead}; {}", parts.join("; "))
}

fn fired_text(chain: &[Fired], md: bool) -> String {
    if chain.is_empty() {
        return "no rule".to_string();
    }
    chain
        .iter()
        .map(|f| format!("{} rule {} {}", f.trp, f.index, code(&f.text, md)))
        .collect::<Vec<_>>()
        .join(" → ")
}

/// The actions that occur on either side, in `Action::ALL` order.
fn actions_in(b: &Behaviour) -> (Vec<Action>, Vec<Action>) {
    let rows: BTreeSet<Action> = b.table.iter().map(|c| c.old).collect();
    let cols: BTreeSet<Action> = b.table.iter().map(|c| c.new).collect();
    let order = |s: &BTreeSet<Action>| -> Vec<Action> {
        Action::ALL
            .iter()
            .copied()
            .filter(|a| s.contains(a))
            .collect()
    };
    (order(&rows), order(&cols))
}

fn percent(n: u64, of: u64) -> f64 {
    if of == 0 {
        0.0
    } else {
        100.0 * n as f64 / of as f64
    }
}

fn behaviour_terminal(out: &mut String, b: &Behaviour) {
    let trp = if b.old_trp == b.new_trp {
        b.new_trp.clone()
    } else {
        format!("{} → {}", b.old_trp, b.new_trp)
    };
    let _ = writeln!(
        out,
        "{}",
        paint(
            HEADING,
            &format!(
                "behaviour of {trp} on {} states: {} differ ({:.1}%)",
                b.states,
                b.differ,
                percent(b.differ, b.states)
            )
        )
    );
    let (rows, cols) = actions_in(b);
    let _ = write!(out, "  {:<12}", "old \\ new");
    for c in &cols {
        let _ = write!(out, " {:>11}", c.name());
    }
    out.push('\n');
    for r in &rows {
        let _ = write!(out, "  {:<12}", r.name());
        for c in &cols {
            let n = b.agreement.get(*r, *c);
            let cell = format!(" {n:>11}");
            if n > 0 && r != c {
                out.push_str(&paint(CHANGED, &cell));
            } else {
                out.push_str(&cell);
            }
        }
        out.push('\n');
    }
    if !b.responsible.is_empty() {
        let _ = writeln!(out, "  responsible rules (old → new), most states first:");
        for r in &b.responsible {
            let _ = writeln!(
                out,
                "    {:>6} states  {} → {}",
                r.states,
                r.old_action.name(),
                r.new_action.name()
            );
            let _ = writeln!(
                out,
                "        old: {}",
                paint(REMOVED, &fired_text(&r.old, false))
            );
            let _ = writeln!(
                out,
                "        new: {}",
                paint(ADDED, &fired_text(&r.new, false))
            );
        }
    }
    if !b.examples.is_empty() {
        let _ = writeln!(out, "  examples:");
        for (k, e) in b.examples.iter().enumerate() {
            let _ = writeln!(
                out,
                "    {}. state {} ({}, t = {} s, {} landmarks): {} → {}",
                k + 1,
                e.index,
                e.source,
                trp_grammar::print_number(e.t),
                e.state.landmarks.len(),
                e.old_action.name(),
                e.new_action.name()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Markdown

fn markdown(old: &str, new: &str, d: &Diff, b: Option<&Behaviour>) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "### `trp diff` `{old}` → `{new}`\n");
    if d.is_empty() {
        let _ = writeln!(out, "No structural difference.");
    }
    for item in &d.items {
        let kw = item.kind.keyword();
        let place = match (item.old_line, item.new_line) {
            (Some(a), Some(b)) => format!(" (line {a} → {b})"),
            (Some(a), None) => format!(" (old line {a})"),
            (None, Some(b)) => format!(" (new line {b})"),
            (None, None) => String::new(),
        };
        let title = match item.status {
            Status::Added => format!("**Added** {kw} `{}`{place}", item.name),
            Status::Removed => format!("**Removed** {kw} `{}`{place}", item.name),
            Status::Renamed => format!(
                "**Renamed** {kw} `{}` → `{}` (same body){place}",
                item.old_name.as_deref().unwrap_or("?"),
                item.name
            ),
            Status::Changed => format!("**Changed** {kw} `{}`{place}", item.name),
        };
        let _ = writeln!(out, "{title}\n");
        if let Some(text) = &item.text {
            let _ = writeln!(out, "```trp\n{text}```\n");
        }
        for c in &item.changes {
            let _ = writeln!(out, "- {}", change_markdown(c));
        }
        if !item.changes.is_empty() {
            out.push('\n');
        }
    }
    if let Some(b) = b {
        behaviour_markdown(&mut out, b);
    }
    out
}

fn change_markdown(c: &Change) -> String {
    match c {
        Change::Signature { old, new } => format!("signature: `{old}` → `{new}`"),
        Change::VariantAdded { name } => format!("added variant `{name}`"),
        Change::VariantRemoved { name } => format!("removed variant `{name}`"),
        Change::VariantRenamed { old, new } => format!("renamed variant `{old}` → `{new}`"),
        Change::ImportAdded { name } => format!("imports `{name}`"),
        Change::ImportRemoved { name } => format!("no longer imports `{name}`"),
        Change::RuleAdded { rule } => format!("added rule {}: `{}`", rule.index, rule.text),
        Change::RuleRemoved { rule } => format!("removed rule {}: `{}`", rule.index, rule.text),
        Change::RuleMoved {
            old,
            new,
            overtaken,
            can_change_decisions,
        } => format!(
            "moved rule {} → {}: `{}`; {}",
            old.index,
            new.index,
            new.text,
            move_effect(*can_change_decisions, overtaken, true)
        ),
        Change::RuleChanged { old, new, details } => {
            let mut s = if old.index == new.index {
                format!(
                    "changed rule {}: `{}` → `{}`",
                    new.index, old.text, new.text
                )
            } else {
                format!(
                    "changed rule {} (now {}): `{}` → `{}`",
                    old.index, new.index, old.text, new.text
                )
            };
            for d in details {
                let _ = write!(s, "\n  - {}", detail_text(d, true));
            }
            s
        }
        Change::EntryAdded { text } => format!("added `{text}`"),
        Change::EntryRemoved { text } => format!("removed `{text}`"),
        Change::EntryChanged { old, new } => format!("`{old}` → `{new}`"),
    }
}

fn behaviour_markdown(out: &mut String, b: &Behaviour) {
    let _ = writeln!(
        out,
        "#### Behaviour of `{}` on {} states: {} differ ({:.1}%)\n",
        b.new_trp,
        b.states,
        b.differ,
        percent(b.differ, b.states)
    );
    let (rows, cols) = actions_in(b);
    let _ = write!(out, "| old \\ new |");
    for c in &cols {
        let _ = write!(out, " {} |", c.name());
    }
    let _ = write!(out, "\n| --- |");
    for _ in &cols {
        out.push_str(" ---: |");
    }
    out.push('\n');
    for r in &rows {
        let _ = write!(out, "| {} |", r.name());
        for c in &cols {
            let n = b.agreement.get(*r, *c);
            if n > 0 && r != c {
                let _ = write!(out, " **{n}** |");
            } else {
                let _ = write!(out, " {n} |");
            }
        }
        out.push('\n');
    }
    if !b.responsible.is_empty() {
        let _ = writeln!(out, "\nResponsible rules, most states first:\n");
        for r in &b.responsible {
            let _ = writeln!(
                out,
                "- {} states, `{}` → `{}`: old {}; new {}",
                r.states,
                r.old_action.name(),
                r.new_action.name(),
                fired_text(&r.old, true),
                fired_text(&r.new, true)
            );
        }
    }
    if !b.examples.is_empty() {
        let _ = writeln!(out, "\nExamples:\n");
        for (k, e) in b.examples.iter().enumerate() {
            let _ = writeln!(
                out,
                "{}. state {} (`{}`, t = {} s): `{}` → `{}`",
                k + 1,
                e.index,
                e.source,
                trp_grammar::print_number(e.t),
                e.old_action.name(),
                e.new_action.name()
            );
        }
    }
}
