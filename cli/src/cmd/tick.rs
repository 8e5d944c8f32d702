//! `trp tick`: compile a program, tick one TRP on given states, and print each decision with
//! the chain of rules that fired (one JSON object per line), so a user can see exactly why the
//! robot would do what it does.
//!
//! `--states` reads JSON Lines of bare states or of high-level trace records
//! (`{"t":..,"state":{..},"action":..}`); for records it also says whether the decision agrees
//! with the recorded action and prints the agreement on stderr at the end.

use super::program::{compile, find_trp};
use anyhow::{bail, Context};
use serde::Serialize;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_learn::trace::{FieldError, JsonlReader, JsonlRecord, TraceError};
use trp_runtime::agreement::Agreement;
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
    let top = find_trp(&program, &args.program, &args.trp)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.ir {
        write!(out, "{program}")
            .and_then(|()| out.flush())
            .map_err(stdout_error)?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut interp = Interpreter::new(Arc::new(program), top)?;
    let mut faults = Faults::default();

    if let Some(path) = &args.state {
        let (name, text) = read_all(path)?;
        let state = parse_whole_state(&name, &text)?;
        print_decision(&mut out, &mut interp, 0, &state, None, &mut faults)?;
    } else if let Some(path) = &args.states {
        let (name, input) = open(path)?;
        let mut agreement = Agreement::default();
        let mut states = 0usize;
        for (index, item) in JsonlReader::<_, TickInput>::new(input, name.clone()).enumerate() {
            states += 1;
            let (_, record) = match item {
                Ok(r) => r,
                Err(e) => {
                    // Say what was decided before the bad line, then stop.
                    out.flush().map_err(stdout_error)?;
                    bail!("{}", stops_here(e));
                }
            };
            let (state, recorded) = match record {
                TickInput::State(s) => (s, None),
                TickInput::Record(r) => (r.state, Some(r.action)),
            };
            let decided =
                print_decision(&mut out, &mut interp, index, &state, recorded, &mut faults)?;
            if let Some(recorded) = recorded {
                agreement.count(recorded, decided);
            }
        }
        out.flush().map_err(stdout_error)?;
        if states == 0 {
            // As `trp abstract` says of an input without records: nothing ticked is an error.
            let why = if is_empty(path) {
                "the file is empty"
            } else {
                "no states found (only blank lines)"
            };
            bail!("{name}: {why}; expected JSON Lines of states or of high-level trace records");
        }
        if let Some(summary) = agreement.summary() {
            eprintln!("{summary}");
        }
    }
    out.flush().map_err(stdout_error)?;
    if let Some(report) = faults.report() {
        eprintln!("error: {report}");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn stdout_error(e: std::io::Error) -> anyhow::Error {
    // `cannot write standard output: ...`; on a broken pipe `main` exits 141 quietly.
    crate::output::StdoutError(e).into()
}

/// A bad line ends the run: the reader's "skipped" (meant for readers that go on) would be
/// wrong here.
fn stops_here(e: TraceError) -> String {
    match e {
        TraceError::BadRecord {
            file,
            line,
            field,
            message,
        } => {
            let field = field.map(|f| format!("field '{f}': ")).unwrap_or_default();
            let message = message
                .strip_suffix("; skipped")
                .map(|m| format!("{m}; tick stops at the first bad line"))
                .unwrap_or(message);
            format!("{file}:{line}: {field}{message}")
        }
        other => other.to_string(),
    }
}

/// Ticks the interpreter abandoned (see [`trp_compiler::interp::Fault`]): a fault is an error
/// of the run, never only a field in the output.
#[derive(Default)]
struct Faults {
    count: u64,
    ticks: u64,
    first: Option<(usize, String)>,
}

impl Faults {
    fn record(&mut self, index: usize, fault: Option<&str>) {
        self.ticks += 1;
        if let Some(f) = fault {
            self.count += 1;
            self.first.get_or_insert_with(|| (index, f.to_string()));
        }
    }

    fn report(&self) -> Option<String> {
        let (index, fault) = self.first.as_ref()?;
        Some(format!(
            "{} of {} tick{} faulted and answered `stop` (first at index {index}: {fault})",
            self.count,
            self.ticks,
            if self.ticks == 1 { "" } else { "s" }
        ))
    }
}

/// One line of input: a bare state or a trace record.
enum TickInput {
    State(State),
    Record(TraceRecord),
}

impl JsonlRecord for TickInput {
    fn parse_line(line: &str) -> Result<Self, FieldError> {
        let line = line.strip_prefix(BOM).unwrap_or(line);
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

    /// A raw trace or a CARMEN log holds no states yet: say so, and what to run, rather than
    /// report its first field as unknown.
    fn other_kind(line: &str) -> Option<String> {
        const RUN_ABSTRACT: &str =
            "run `trp abstract` first to turn it into a high-level trace of states";
        let line = line.strip_prefix(BOM).unwrap_or(line);
        let format = trp_learn::source::detect(&mut line.as_bytes()).ok()?;
        match format {
            trp_learn::source::Format::Carmen if looks_like_carmen(line) => Some(format!(
                "this is a raw trace (a CARMEN log), not states: {RUN_ABSTRACT}"
            )),
            trp_learn::source::Format::Raw if is_raw_record(line) => Some(format!(
                "this is a raw trace (records with `pose` and `scan`), not states: {RUN_ABSTRACT}"
            )),
            _ => None,
        }
    }
}

/// A CARMEN line starts with a message name in capitals (`FLASER`, `ODOM`, `PARAM`, ...) or
/// is a `#` comment.
fn looks_like_carmen(line: &str) -> bool {
    let word = line.split_whitespace().next().unwrap_or("");
    word.starts_with('#')
        || (word.len() >= 3
            && word
                .bytes()
                .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_')
            && line.split_whitespace().nth(1).is_some())
}

/// A JSON object with the fields of a raw record and no `state`.
fn is_raw_record(line: &str) -> bool {
    matches!(
        serde_json::from_str::<serde_json::Value>(line),
        Ok(serde_json::Value::Object(map))
            if map.contains_key("scan") && map.contains_key("pose") && !map.contains_key("state")
    )
}

/// Whether `path` names an empty regular file (standard input never counts as empty here).
fn is_empty(path: &Path) -> bool {
    path != Path::new("-") && std::fs::metadata(path).is_ok_and(|m| m.len() == 0)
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
        let message = match e.column {
            0 => e.message,
            column => format!("{} (column {column})", e.message),
        };
        FieldError {
            field: e.field,
            message,
        }
    }
}

/// The UTF-8 byte order mark some editors put at the start of a file.
const BOM: char = '\u{feff}';

fn parse_state(text: &str) -> Result<State, StateError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let state: State = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let (line, column) = (inner.line(), inner.column());
        let rest = text
            .lines()
            .nth(line.saturating_sub(1))
            .and_then(|l| l.get(column.saturating_sub(1)..))
            .unwrap_or("");
        let message = if inner.is_eof() {
            "the state ends early (truncated?)".to_string()
        } else if ["NaN", "Infinity", "-Infinity", "inf", "-inf", "nan"]
            .iter()
            .any(|w| rest.starts_with(w))
        {
            format!(
                "expected a number, found {:?}: JSON has no NaN or infinity",
                rest.split([',', ']', '}', ' ']).next().unwrap_or(rest)
            )
        } else {
            let text = inner.to_string();
            // serde_json appends " at line L column C"; we say where ourselves.
            let message = text.split(" at line ").next().unwrap_or(&text);
            message.replace("expected f64", "expected a number")
        };
        StateError {
            field: (path != "." && !path.is_empty()).then_some(path),
            message,
            line,
            column,
        }
    })?;
    de.end().map_err(|e| StateError {
        field: None,
        message: "trailing characters after the state".to_string(),
        line: e.line(),
        column: e.column(),
    })?;
    // Numbers serde accepts but no state can hold (a bearing of 1e300, a distance of -5):
    // the field is named; no column (0), the value is in the message.
    trp_learn::trace::check_state(&state, "").map_err(|e| StateError {
        field: e.field,
        message: e.message,
        line: 1,
        column: 0,
    })?;
    Ok(state)
}

/// A whole `--state` file: a BOM is dropped, an empty file said to be one.
fn parse_whole_state(name: &str, text: &str) -> anyhow::Result<State> {
    let text = text.strip_prefix(BOM).unwrap_or(text);
    if text.trim().is_empty() {
        bail!("{name} is empty: expected a JSON state (one object with robot, rear, goal and landmarks)");
    }
    parse_state(text).map_err(|e| anyhow::anyhow!("{}", located(name, e)))
}

/// `file:line:column: field 'f': message`, for a state read from a whole file.
fn located(file: &str, e: StateError) -> String {
    let field = e
        .field
        .map(|f| format!("field '{f}': "))
        .unwrap_or_default();
    match e.column {
        0 => format!("{file}: {field}{}", e.message),
        column => format!("{file}:{}:{column}: {field}{}", e.line, e.message),
    }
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
    faults: &mut Faults,
) -> anyhow::Result<Action> {
    let decision = interp.tick(state);
    let fault = interp.fault().map(|f| f.to_string());
    faults.record(index, fault.as_deref());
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
        fault,
        recorded,
        agrees,
    };
    serde_json::to_writer(&mut *out, &line).map_err(|e| match e.io_error_kind() {
        Some(_) => stdout_error(e.into()),
        None => e.into(),
    })?;
    writeln!(out).map_err(stdout_error)?;
    Ok(decision.action)
}

fn display_name(path: &Path) -> String {
    if path == Path::new("-") {
        "<stdin>".to_string()
    } else {
        trp_compiler::visible_text(&path.display().to_string()).into_owned()
    }
}

/// Stdin for `-`, else a regular file (plain or gzip): a device such as `/dev/zero` or a pipe
/// could stream forever or block, so they are refused like the other commands do.
fn open(path: &Path) -> anyhow::Result<(String, Box<dyn BufRead>)> {
    let name = display_name(path);
    if path == Path::new("-") {
        return Ok((name, Box::new(BufReader::new(std::io::stdin()))));
    }
    // Before opening: opening a FIFO blocks until someone writes to it.
    let meta = std::fs::metadata(path).map_err(|e| anyhow::anyhow!("cannot open {name}: {e}"))?;
    if !meta.is_file() {
        bail!(
            "cannot open {name}: not a regular file (directories, devices and pipes are not \
             read; use `-` for stdin)"
        );
    }
    let input = trp_learn::input::open(path, None)
        .map_err(|e| anyhow::anyhow!("cannot open {name}: {e}"))?;
    Ok((name, input))
}

/// Read a whole (small) input: one state.
fn read_all(path: &Path) -> anyhow::Result<(String, String)> {
    let (name, input) = open(path)?;
    let mut bytes = Vec::new();
    input
        .take(MAX_STATE_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {name}"))?;
    if bytes.len() as u64 > MAX_STATE_BYTES {
        bail!(
            "{name}: larger than {} MiB; one state is far smaller (use --states for a trace)",
            MAX_STATE_BYTES >> 20
        );
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{name}: not valid UTF-8 (byte {} of the file)",
            e.utf8_error().valid_up_to() + 1
        )
    })?;
    Ok((name, text))
}

/// The most `--state` reads: a state with thousands of landmarks is well under a megabyte.
const MAX_STATE_BYTES: u64 = 16 << 20;
