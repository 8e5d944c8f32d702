//! The main loop of a standalone native controller, the program `trp build` makes: read laser
//! scans on standard input, extract landmarks with the runtime, tick a compiled TRP, write one
//! JSON line per scan with the action (and, with `--explain`, the chain of fired rules),
//! flushing each line so a robot's driver sees it at once.
//!
//! The input is told apart by content, at its first non-blank line: a raw trace (JSON Lines,
//! one `RawRecord` a line, `null` for a reading with no return) when it starts with `{`, else
//! CARMEN lines ([`carmen`]). Each scan is decided as soon as its line is read (no look-ahead:
//! a controller cannot wait for the next scan). The state is built as `trp abstract` builds
//! it, so `trp tick` on the abstracted trace gives the same actions: landmarks by
//! [`trp_runtime::tracker::Tracker::perceive`] with the default parameters, `rear` by
//! [`trp_runtime::tracker::rear_obstacle`], the goal from the record or `--goal`.
//!
//! A line that is not a scan is reported on standard error with its line number and field
//! and skipped (no output line; each output line names its input line), and the controller
//! then exits with 1. The crate is a library so that the generated `main` is a few lines and this loop is
//! compiled and tested with the workspace.

pub mod carmen;
pub mod raw;

use serde::Serialize;
use std::io::{BufRead, Write};
use std::process::ExitCode;
use trp_runtime::landmarks::LandmarkParams;
use trp_runtime::tracker::{rear_obstacle, Tracker};
use trp_runtime::{Action, Controller, Point, Pose, Scan, State};

/// Longest input line read, bytes (a CARMEN scan of 1,000 beams is about 10 kB).
pub const MAX_LINE: usize = 16 << 20;

/// An obstacle behind nearer than this sets `rear`, metres (as `trp abstract`'s default).
pub const REAR_DISTANCE: f64 = 0.55;

/// What the generated module tells about its program, for naming fired rules.
pub struct Program<'a> {
    /// TRP names by index (`TRP_NAMES`).
    pub trp_names: &'a [&'a str],
    /// Per TRP, per rule: its text, file and line (`RULES`).
    pub rules: &'a [&'a [(&'a str, &'a str, u32)]],
}

/// Command-line options of the controller.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// Write the chain of fired rules on each line.
    pub explain: bool,
    /// The goal, overriding the records' (CARMEN logs have none).
    pub goal: Option<Point>,
}

/// What one scan line holds.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanRecord {
    pub t: f64,
    pub pose: Pose,
    pub scan: Scan,
    pub sonar: Option<Vec<f64>>,
    pub goal: Option<Point>,
}

/// Why a line was skipped: its field (a path such as `scan.ranges[3]`) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct LineError {
    pub field: Option<String>,
    pub message: String,
}

impl LineError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        LineError {
            field: Some(field.into()),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for LineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.field {
            Some(field) => write!(f, "field '{field}': {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// The input's format, decided at its first non-blank line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Raw,
    Carmen,
}

/// One output line.
#[derive(Serialize)]
struct Out<'a> {
    /// The input line of the scan (1-based).
    line: u64,
    t: f64,
    action: Action,
    no_rule: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    chain: Option<Vec<Fired<'a>>>,
}

#[derive(Serialize)]
struct Fired<'a> {
    trp: &'a str,
    rule: u32,
    file: &'a str,
    line: u32,
    text: &'a str,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Summary {
    pub decided: u64,
    pub skipped: u64,
}

/// Why a run stopped early.
#[derive(Debug)]
pub enum RunError {
    /// Reading standard input failed.
    Read(std::io::Error),
    /// Writing standard output failed (a closed pipe among others).
    Write(std::io::Error),
}

/// Read scans from `input` until its end, deciding each with `controller`; bad lines are
/// reported to `errors` and skipped.
pub fn run(
    controller: &mut dyn Controller,
    program: &Program<'_>,
    options: &Options,
    input: &mut dyn BufRead,
    output: &mut dyn Write,
    errors: &mut dyn Write,
) -> Result<Summary, RunError> {
    let params = LandmarkParams::default();
    let mut tracker = Tracker::default();
    let mut carmen = carmen::Stream::default();
    let mut format = None;
    let mut state = State::default();
    let mut decision = controller.new_decision();
    let mut buf = Vec::new();
    let mut line_no = 0u64;
    let mut summary = Summary::default();
    loop {
        buf.clear();
        let n = read_line(input, &mut buf).map_err(RunError::Read)?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let record = match parse_line(&buf, line_no, &mut format, &mut carmen) {
            Ok(Some(r)) => r,
            Ok(None) => continue,
            Err(e) => {
                summary.skipped += 1;
                // Standard error going away must not stop the controller.
                let _ = writeln!(errors, "<stdin>:{line_no}: skipped: {e}");
                continue;
            }
        };
        tracker.perceive(
            record.t,
            record.pose,
            &record.scan,
            &params,
            &mut state.landmarks,
        );
        state.robot = record.pose;
        state.rear = rear_obstacle(&record.scan, record.sonar.as_deref(), REAR_DISTANCE);
        state.goal = options.goal.or(record.goal);
        controller.tick_into(&state, &mut decision);
        let chain = options.explain.then(|| {
            decision
                .chain
                .iter()
                .map(|f| {
                    let rule = program
                        .rules
                        .get(f.trp as usize)
                        .and_then(|r| r.get(f.rule as usize));
                    Fired {
                        trp: program
                            .trp_names
                            .get(f.trp as usize)
                            .copied()
                            .unwrap_or("<unknown>"),
                        rule: f.rule,
                        file: rule.map_or("", |r| r.1),
                        line: rule.map_or(0, |r| r.2),
                        text: rule.map_or("", |r| r.0),
                    }
                })
                .collect()
        });
        let out = Out {
            line: line_no,
            t: record.t,
            action: decision.action,
            no_rule: decision.no_rule,
            chain,
        };
        serde_json::to_writer(&mut *output, &out)
            .map_err(|e| RunError::Write(std::io::Error::other(e)))?;
        output.write_all(b"\n").map_err(RunError::Write)?;
        output.flush().map_err(RunError::Write)?;
        summary.decided += 1;
    }
    Ok(summary)
}

/// One line into a scan record: `None` for a blank line or a line that holds no scan (CARMEN
/// `ODOM`, `PARAM`, comments).
fn parse_line(
    bytes: &[u8],
    line_no: u64,
    format: &mut Option<Format>,
    carmen: &mut carmen::Stream,
) -> Result<Option<ScanRecord>, LineError> {
    let bytes = if line_no == 1 {
        bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes)
    } else {
        bytes
    };
    if bytes.len() >= MAX_LINE && !bytes.ends_with(b"\n") {
        return Err(LineError {
            field: None,
            message: format!("longer than {MAX_LINE} bytes; the rest of the line is skipped"),
        });
    }
    let text = std::str::from_utf8(bytes).map_err(|e| LineError {
        field: None,
        message: format!("not UTF-8 text (byte {})", e.valid_up_to() + 1),
    })?;
    let text = text.trim();
    if text.is_empty() {
        return Ok(None);
    }
    let f = *format.get_or_insert(if text.starts_with('{') {
        Format::Raw
    } else {
        Format::Carmen
    });
    match f {
        Format::Raw => raw::parse(text).map(Some),
        Format::Carmen => carmen.line(text),
    }
}

/// Read one line (with its `\n`) into `buf`, at most [`MAX_LINE`] bytes; the rest of a longer
/// line is read and dropped. 0 at the end of the input.
fn read_line(input: &mut dyn BufRead, buf: &mut Vec<u8>) -> std::io::Result<usize> {
    let mut total = 0;
    loop {
        let chunk = match input.fill_buf() {
            Ok(c) => c,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if chunk.is_empty() {
            return Ok(total);
        }
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        let room = MAX_LINE.saturating_sub(buf.len());
        buf.extend_from_slice(&chunk[..take.min(room)]);
        input.consume(take);
        total += take;
        if done {
            return Ok(total);
        }
    }
}

/// Parse the controller's command line (`--explain`, `--goal X,Y`, `--help`).
pub fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Option<Options>, String> {
    let mut options = Options::default();
    let mut args = args.into_iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--explain" => options.explain = true,
            "--goal" => {
                let v = args.next().ok_or("--goal needs a value X,Y (metres)")?;
                options.goal = Some(parse_goal(&v)?);
            }
            "-h" | "--help" => return Ok(None),
            _ => match a.strip_prefix("--goal=") {
                Some(v) => options.goal = Some(parse_goal(v)?),
                None => return Err(format!("unexpected argument {a:?}; see --help")),
            },
        }
    }
    Ok(Some(options))
}

fn parse_goal(v: &str) -> Result<Point, String> {
    let bad = || format!("--goal {v:?}: expected X,Y in metres, e.g. --goal 5,0");
    let (x, y) = v.split_once(',').ok_or_else(bad)?;
    let x: f64 = x.trim().parse().map_err(|_| bad())?;
    let y: f64 = y.trim().parse().map_err(|_| bad())?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(bad());
    }
    Ok(Point { x, y })
}

/// The controller's `main`: arguments, standard input and output, exit code (0; 1 when a line
/// was skipped or reading failed; 2 for a bad command line; 141 when standard output closed).
pub fn main(controller: &mut dyn Controller, program: &Program<'_>, about: &str) -> ExitCode {
    let options = match parse_args(std::env::args().skip(1)) {
        Ok(Some(o)) => o,
        Ok(None) => {
            println!(
                "{about}\n\n\
                 Reads laser scans on standard input (raw-trace JSON Lines or CARMEN lines) and\n\
                 writes one JSON line per scan: {{\"line\", \"t\", \"action\", \"no_rule\"}}.\n\n\
                 Options:\n  \
                 --explain    add the chain of fired rules (\"chain\") to each line\n  \
                 --goal X,Y   the goal in metres (overrides the records'; CARMEN logs have none)\n  \
                 -h, --help   this text"
            );
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let stderr = std::io::stderr();
    let result = run(
        controller,
        program,
        &options,
        &mut stdin.lock(),
        &mut stdout.lock(),
        &mut stderr.lock(),
    );
    match result {
        Ok(s) if s.skipped == 0 => ExitCode::SUCCESS,
        Ok(s) => {
            eprintln!(
                "error: {} of {} scan lines skipped (see above)",
                s.skipped,
                s.skipped + s.decided
            );
            ExitCode::from(1)
        }
        Err(RunError::Write(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::from(141)
        }
        Err(RunError::Write(e)) => {
            eprintln!("error: cannot write standard output: {e}");
            ExitCode::from(1)
        }
        Err(RunError::Read(e)) => {
            eprintln!("error: cannot read standard input: {e}");
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trp_runtime::Decision;

    /// Turns left when anything is within 1 m, else goes forward.
    struct Near;
    impl Controller for Near {
        fn tick(&mut self, s: &State) -> Decision {
            let mut d = Decision::default();
            self.tick_into(s, &mut d);
            d
        }
        fn tick_into(&mut self, s: &State, out: &mut Decision) {
            let near = s.landmarks.iter().any(|l| l.dist < 1.0);
            out.action = if near {
                Action::TurnLeft
            } else {
                Action::GoFwd
            };
            out.chain.clear();
            out.chain.push(trp_runtime::Firing {
                trp: 0,
                rule: u32::from(near),
            });
            out.no_rule = false;
        }
        fn trp_name(&self, _: u32) -> &str {
            "near"
        }
    }

    const PROGRAM: Program<'static> = Program {
        trp_names: &["near"],
        rules: &[&[
            ("go_fwd.", "near.trp", 1),
            ("turn_left :- x.", "near.trp", 2),
        ]],
    };

    fn drive(input: &str, options: &Options) -> (String, String, Summary) {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let s = run(
            &mut Near,
            &PROGRAM,
            options,
            &mut input.as_bytes(),
            &mut out,
            &mut err,
        )
        .unwrap();
        (
            String::from_utf8(out).unwrap(),
            String::from_utf8(err).unwrap(),
            s,
        )
    }

    fn flaser(ranges: &[f64], t: f64) -> String {
        let r: Vec<String> = ranges.iter().map(|r| r.to_string()).collect();
        format!(
            "FLASER {} {} 0 0 0 0 0 0 {t} host {t}",
            ranges.len(),
            r.join(" ")
        )
    }

    #[test]
    fn carmen_lines_are_decided_one_line_each_and_bad_ones_named() {
        let near = vec![0.5; 181];
        let far = vec![4.0; 181];
        let input = format!(
            "# a comment\nPARAM robot_front_laser_max 81.9\n{}\nODOM 0 0 0 0 0 0 1 h 1\n{}\nFLASER 3 1 2\n",
            flaser(&far, 10.0),
            flaser(&near, 10.5)
        );
        let (out, err, s) = drive(&input, &Options::default());
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 2, "{out}");
        assert!(
            lines[0].starts_with(r#"{"line":3,"t":0.0,"action":"go_fwd""#),
            "{out}"
        );
        assert!(
            lines[1].starts_with(r#"{"line":5,"t":0.5,"action":"turn_left""#),
            "{out}"
        );
        assert_eq!(
            s,
            Summary {
                decided: 2,
                skipped: 1
            }
        );
        assert!(
            err.starts_with("<stdin>:6: skipped: field 'FLASER."),
            "{err}"
        );
    }

    #[test]
    fn raw_json_lines_with_explain_name_the_rules() {
        let rec = r#"{"t":0.5,"pose":{"x":1,"y":2,"theta":0},"odom":{"v":0,"w":0},"scan":{"angle_min":-1.5,"angle_increment":0.1,"range_min":0.02,"range_max":8,"ranges":[0.5,null,0.5,0.5,0.5,0.5,0.5,0.5,0.5,0.5,0.5]},"goal":{"x":3,"y":4}}"#;
        let options = Options {
            explain: true,
            goal: None,
        };
        let (out, err, s) = drive(&format!("\u{feff}{rec}\n\n{{\"t\":1}}\n"), &options);
        assert_eq!(s.decided, 1, "{err}");
        assert!(
            out.contains(r#""chain":[{"trp":"near","rule":1,"file":"near.trp","line":2,"text":"turn_left :- x."}]"#),
            "{out}"
        );
        assert!(
            err.starts_with("<stdin>:3: skipped: missing field `pose`"),
            "{err}"
        );
    }

    #[test]
    fn arguments() {
        let args = |a: &[&str]| parse_args(a.iter().map(|s| s.to_string()));
        assert_eq!(args(&[]), Ok(Some(Options::default())));
        assert_eq!(
            args(&["--explain", "--goal", "5,-1"]),
            Ok(Some(Options {
                explain: true,
                goal: Some(Point { x: 5.0, y: -1.0 })
            }))
        );
        assert_eq!(args(&["--help"]), Ok(None));
        assert!(args(&["--goal", "5"]).unwrap_err().contains("expected X,Y"));
        assert!(args(&["--goal=nan,1"]).is_err());
        assert!(args(&["-x"]).unwrap_err().contains("unexpected argument"));
    }

    #[test]
    fn long_lines_are_cut_and_reading_goes_on() {
        let mut input = vec![b'x'; MAX_LINE + 10];
        input.extend_from_slice(b"\nnext\n");
        let mut r = &input[..];
        let mut buf = Vec::new();
        assert_eq!(read_line(&mut r, &mut buf).unwrap(), MAX_LINE + 11);
        assert_eq!(buf.len(), MAX_LINE);
        buf.clear();
        assert_eq!(read_line(&mut r, &mut buf).unwrap(), 5);
        assert_eq!(buf, b"next\n");
    }
}
