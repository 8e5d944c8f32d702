//! `trp tick`: compile a program, tick one TRP on given states, and print each decision with
//! the chain of rules that fired (one JSON object per line), so a user can see exactly why the
//! robot would do what it does.
//!
//! `--states` reads JSON Lines of bare states or of high-level trace records
//! (`{"t":..,"state":{..},"action":..}`); for records it also says whether the decision agrees
//! with the recorded action and prints the agreement on stderr at the end.

use anyhow::{bail, Context};
use serde::Serialize;
use std::io::{BufRead, BufReader, IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::Program;
use trp_compiler::MessageFormat;
use trp_learn::trace::{FieldError, JsonlReader, JsonlRecord};
use trp_runtime::trace::TraceRecord;
use trp_runtime::{Action, Controller, State};

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["state", "states", "ir"])))]
pub struct Args {
    /// The .trp file that defines (or imports) the TRP.
    pub program: PathBuf,
    /// The TRP to tick.
    #[arg(long = "trp", value_name = "NAME")]
    pub trp: String,
    /// One state as JSON (`-` for stdin).
    #[arg(long, value_name = "FILE.json")]
    pub state: Option<PathBuf>,
    /// States as JSON Lines, bare or as trace records (`-` for stdin).
    #[arg(long, value_name = "FILE.jsonl")]
    pub states: Option<PathBuf>,
    /// Print the decision IR the program compiles to (rules as ops) instead of ticking.
    #[arg(long)]
    pub ir: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(program) = compile(&args.program)? else {
        return Ok(ExitCode::from(1));
    };
    let Some(top) = program.trp_by_name(&args.trp) else {
        let names: Vec<&str> = program.trps.iter().map(|t| t.name.as_str()).collect();
        bail!(
            "{}: no TRP named `{}` (the program has: {})",
            args.program.display(),
            args.trp,
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        );
    };
    if args.ir {
        print!("{program}");
        return Ok(ExitCode::SUCCESS);
    }
    let mut interp = Interpreter::new(Arc::new(program), top)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());

    if let Some(path) = &args.state {
        let (name, text) = read_all(path)?;
        let state = parse_state(&text).map_err(|e| anyhow::anyhow!("{}", located(&name, e)))?;
        print_decision(&mut out, &mut interp, 0, &state, None)?;
    } else if let Some(path) = &args.states {
        let (name, input) = open(path)?;
        let mut agreement = Agreement::default();
        for (index, item) in JsonlReader::<_, TickInput>::new(input, name).enumerate() {
            let (_, record) = item?;
            let (state, recorded) = match record {
                TickInput::State(s) => (s, None),
                TickInput::Record(r) => (r.state, Some(r.action)),
            };
            let decided = print_decision(&mut out, &mut interp, index, &state, recorded)?;
            agreement.count(recorded, decided);
        }
        out.flush()?;
        if let Some(summary) = agreement.summary() {
            eprintln!("{summary}");
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// One line of input: a bare state or a trace record.
enum TickInput {
    State(State),
    Record(TraceRecord),
}

impl JsonlRecord for TickInput {
    fn parse_line(line: &str) -> Result<Self, FieldError> {
        // A trace record is the object with a `state` field; anything else must be a state.
        let is_record = serde_json::from_str::<serde_json::Value>(line)
            .ok()
            .is_some_and(|v| v.get("state").is_some());
        if is_record {
            TraceRecord::parse_line(line).map(TickInput::Record)
        } else {
            parse_state(line)
                .map(TickInput::State)
                .map_err(FieldError::from)
        }
    }
}

/// Why a text is not a valid state: the failing field's path (`landmarks[2].dist`), serde's
/// message, and where (1-based line and column of the text).
struct StateError {
    field: Option<String>,
    message: String,
    line: usize,
    column: usize,
}

impl From<StateError> for FieldError {
    /// For one JSON Lines record: the reader adds file and line, so only the column is kept.
    fn from(e: StateError) -> Self {
        FieldError {
            field: e.field,
            message: format!("{} (column {})", e.message, e.column),
        }
    }
}

fn parse_state(text: &str) -> Result<State, StateError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let state: State = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let text = inner.to_string();
        // serde_json appends " at line L column C"; we say where ourselves.
        let message = text.split(" at line ").next().unwrap_or(&text);
        StateError {
            field: (path != "." && !path.is_empty()).then_some(path),
            message: message.replace("expected f64", "expected a number"),
            line: inner.line(),
            column: inner.column(),
        }
    })?;
    de.end().map_err(|e| StateError {
        field: None,
        message: "trailing characters after the state".to_string(),
        line: e.line(),
        column: e.column(),
    })?;
    Ok(state)
}

/// `file:line:column: field 'f': message`, for a state read from a whole file.
fn located(file: &str, e: StateError) -> String {
    let field = e
        .field
        .map(|f| format!("field '{f}': "))
        .unwrap_or_default();
    format!("{file}:{}:{}: {field}{}", e.line, e.column, e.message)
}

/// One fired rule, as printed.
#[derive(Serialize)]
struct FiredRule<'a> {
    trp: &'a str,
    rule: u32,
    file: &'a str,
    line: u32,
    text: &'a str,
}

#[derive(Serialize)]
struct DecisionLine<'a> {
    index: usize,
    action: Action,
    chain: Vec<FiredRule<'a>>,
    no_rule: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    recorded: Option<Action>,
    #[serde(skip_serializing_if = "Option::is_none")]
    agrees: Option<bool>,
}

/// Tick once and print the decision (with whether it agrees with `recorded`, if given);
/// returns the decided action.
fn print_decision(
    out: &mut impl Write,
    interp: &mut Interpreter,
    index: usize,
    state: &State,
    recorded: Option<Action>,
) -> anyhow::Result<Action> {
    let decision = interp.tick(state);
    let program = interp.program();
    let chain = decision
        .chain
        .iter()
        .filter_map(|f| {
            let (trp, rule) = program.fired(*f)?;
            Some(FiredRule {
                trp: &trp.name,
                rule: f.rule,
                file: &rule.source.file,
                line: rule.source.line,
                text: &rule.source.text,
            })
        })
        .collect();
    let agrees = recorded.map(|r| r == decision.action);
    let line = DecisionLine {
        index,
        action: decision.action,
        chain,
        no_rule: decision.no_rule,
        fault: interp.fault().map(|f| f.to_string()),
        recorded,
        agrees,
    };
    serde_json::to_writer(&mut *out, &line)?;
    writeln!(out)?;
    Ok(decision.action)
}

/// How the decisions compare with the recorded actions: a confusion table, recorded action by
/// decided action, indexed in the order of [`Action::ALL`].
#[derive(Default)]
struct Agreement {
    table: [[u64; Action::ALL.len()]; Action::ALL.len()],
}

fn action_index(a: Action) -> usize {
    Action::ALL.iter().position(|&b| b == a).unwrap_or(0)
}

impl Agreement {
    fn count(&mut self, recorded: Option<Action>, decided: Action) {
        if let Some(r) = recorded {
            if let Some(cell) = self
                .table
                .get_mut(action_index(r))
                .and_then(|row| row.get_mut(action_index(decided)))
            {
                *cell += 1;
            }
        }
    }

    /// The overall agreement, then one line per recorded action with what was decided instead.
    fn summary(&self) -> Option<String> {
        let compared: u64 = self.table.iter().flatten().sum();
        if compared == 0 {
            return None;
        }
        let diagonal = |i: usize, row: &[u64]| row.get(i).copied().unwrap_or(0);
        let agreed: u64 = self
            .table
            .iter()
            .enumerate()
            .map(|(i, row)| diagonal(i, row))
            .sum();
        let percent = |n: u64, of: u64| 100.0 * n as f64 / of as f64;
        let mut out = format!(
            "agreement: {agreed}/{compared} ({:.1}%) decisions match the recorded actions",
            percent(agreed, compared)
        );
        for (i, row) in self.table.iter().enumerate() {
            let total: u64 = row.iter().sum();
            if total == 0 {
                continue;
            }
            let others: Vec<String> = row
                .iter()
                .enumerate()
                .filter(|&(j, &n)| j != i && n > 0)
                .filter_map(|(j, n)| Action::ALL.get(j).map(|a| format!("{a} {n}")))
                .collect();
            out.push_str(&format!(
                "\n  recorded {:<11} {total:>6}: {:5.1}% agree{}",
                Action::ALL.get(i).map_or("?", |a| a.name()),
                percent(diagonal(i, row), total),
                if others.is_empty() {
                    String::new()
                } else {
                    format!(" (decided instead: {})", others.join(", "))
                }
            ));
        }
        Some(out)
    }
}

fn display_name(path: &Path) -> String {
    if path == Path::new("-") {
        "<stdin>".to_string()
    } else {
        path.display().to_string()
    }
}

fn open(path: &Path) -> anyhow::Result<(String, Box<dyn BufRead>)> {
    let name = display_name(path);
    if path == Path::new("-") {
        return Ok((name, Box::new(BufReader::new(std::io::stdin()))));
    }
    let file = std::fs::File::open(path).with_context(|| format!("cannot open {name}"))?;
    Ok((name, Box::new(BufReader::new(file))))
}

/// Read a whole (small) input: one state.
fn read_all(path: &Path) -> anyhow::Result<(String, String)> {
    let (name, input) = open(path)?;
    let mut text = String::new();
    input
        .take(MAX_STATE_BYTES + 1)
        .read_to_string(&mut text)
        .with_context(|| format!("cannot read {name} (is it UTF-8 text?)"))?;
    if text.len() as u64 > MAX_STATE_BYTES {
        bail!(
            "{name}: larger than {} MiB; one state is far smaller (use --states for a trace)",
            MAX_STATE_BYTES >> 20
        );
    }
    Ok((name, text))
}

/// The most `--state` reads: a state with thousands of landmarks is well under a megabyte.
const MAX_STATE_BYTES: u64 = 16 << 20;

/// Check and lower the program, printing its diagnostics on stderr; `None` when it has
/// errors (the caller exits 1).
fn compile(path: &Path) -> anyhow::Result<Option<Program>> {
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
