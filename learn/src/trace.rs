//! Readers and streaming writers of the two JSON Lines trace formats: raw traces
//! ([`RawRecord`], what the robot sensed) and high-level traces ([`TraceRecord`], State +
//! action). The formats are documented in the book (`reference/traces.md`).
//!
//! * Writers serialise one record per line and flush after each, so a crash leaves at most a
//!   truncated last line. Non-finite numbers are written as `null`; in a raw trace's `ranges`
//!   and `sonar` a `null` reads back as an invalid reading (no return).
//! * Readers are iterators of `Result<(line, record), TraceError>`. A bad record is reported
//!   with file, line and field (`run.jsonl:12: field 'scan.ranges[17]': expected a number, ...`)
//!   and the caller decides to stop or to skip it ([`TraceError::is_bad_record`]); I/O errors
//!   end the stream. Blank lines are ignored; a line longer than the cap is reported, never
//!   held in memory.

use crate::input::{self, Line, LineReader, DEFAULT_MAX_LINE};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::fs::File;
use std::io::{self, BufRead, BufWriter, Write};
use std::marker::PhantomData;
use std::path::Path;
use trp_runtime::trace::{Odom, RawRecord, TraceRecord};
use trp_runtime::{Action, Point, Pose, Scan, State};

/// An error met while reading a trace or a log.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// One record is bad; the rest of the input may be fine.
    #[error("{file}:{line}: {}{message}", field.as_ref().map(|f| format!("field '{f}': ")).unwrap_or_default())]
    BadRecord {
        file: String,
        line: u64,
        /// The path of the offending field, e.g. `scan.ranges[17]`.
        field: Option<String>,
        message: String,
    },
    /// The input cannot be read further (missing file, I/O error, damaged compression).
    #[error("{file}: {message}")]
    Io { file: String, message: String },
    /// The input is a trace of the other kind (a high-level trace where a raw one is read, or
    /// the reverse), seen at its first record; reading stops.
    #[error("{file}:{line}: {message}")]
    WrongKind {
        file: String,
        line: u64,
        message: String,
    },
}

impl TraceError {
    /// Whether this error concerns one record only, so that reading may go on past it.
    pub fn is_bad_record(&self) -> bool {
        matches!(self, Self::BadRecord { .. })
    }

    pub(crate) fn io(file: &str, e: &io::Error) -> Self {
        Self::Io {
            file: file.to_string(),
            message: input::describe_read_error(e),
        }
    }
}

/// Why one line does not hold a valid record.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    pub field: Option<String>,
    pub message: String,
}

impl FieldError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: Some(field.into()),
            message: message.into(),
        }
    }
}

/// A record type of a JSON Lines trace: how one line is parsed and checked.
pub trait JsonlRecord: Sized {
    fn parse_line(line: &str) -> Result<Self, FieldError>;

    /// Called when the first record of an input does not parse: if the line is a record of
    /// another kind of trace, say so (the whole input is then of that kind, not one bad line).
    fn other_kind(_line: &str) -> Option<String> {
        None
    }
}

/// Whether `line` is a JSON object with each of `with` and none of `without` as keys.
fn has_keys(line: &str, with: &[&str], without: &[&str]) -> bool {
    let Ok(serde_json::Value::Object(map)) = serde_json::from_str::<serde_json::Value>(line) else {
        return false;
    };
    with.iter().all(|k| map.contains_key(*k)) && !without.iter().any(|k| map.contains_key(*k))
}

/// Parse JSON into `T`, naming the failing field's path.
fn parse_json<T: DeserializeOwned>(line: &str) -> Result<T, FieldError> {
    let mut de = serde_json::Deserializer::from_str(line);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let at = inner.column().saturating_sub(1);
        let rest = line.get(at..).unwrap_or("");
        let message = if inner.is_eof() {
            "the record ends early (truncated line?)".to_string()
        } else if ["NaN", "Infinity", "-Infinity", "inf", "nan"]
            .iter()
            .any(|w| rest.starts_with(w))
        {
            format!(
                "expected a number, found {:?}: JSON has no NaN or infinity; \
                 write null for a reading with no return (column {})",
                rest.split([',', ']', '}']).next().unwrap_or(rest),
                inner.column()
            )
        } else {
            // serde's "expected f64" reads better as "expected a number" to a robot engineer.
            let text = inner.to_string();
            let text = text
                .split(" at line ")
                .next()
                .unwrap_or(&text)
                .replace("expected f64", "expected a number");
            format!("{text} (column {})", inner.column())
        };
        FieldError {
            field: (path != "." && !path.is_empty()).then_some(path),
            message,
        }
    })?;
    de.end().map_err(|e| FieldError {
        field: None,
        message: format!(
            "trailing characters after the record (column {})",
            e.column()
        ),
    })?;
    Ok(value)
}

fn finite(field: &str, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(FieldError::new(field, "expected a finite number"))
    }
}

/// A number for a message: as written in the usual range, in scientific notation past it
/// (`1e300`, not 301 digits).
pub fn number_text(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Bearings are radians; a full turn either way is the most any angle of a scan or a landmark
/// can mean. Past it (`1e300`) the number is not an angle, and its precision is gone.
const MAX_ANGLE: f64 = 2.0 * std::f64::consts::PI;

/// A scan's bearings must be angles: `angle_min` within a turn, a nonzero increment (beams at
/// one bearing are no scan), and all beams together within one turn.
fn check_scan_angles(scan: &ScanWire) -> Result<(), FieldError> {
    if scan.angle_min.abs() > MAX_ANGLE {
        return Err(FieldError::new(
            "scan.angle_min",
            format!(
                "{} is not a bearing in radians (at most a full turn, 2π ≈ 6.283, either way)",
                number_text(scan.angle_min)
            ),
        ));
    }
    let beams = scan.ranges.len();
    if beams >= 2 && scan.angle_increment == 0.0 {
        return Err(FieldError::new(
            "scan.angle_increment",
            format!("is 0: all {beams} beams would point the same way"),
        ));
    }
    let span = scan.angle_increment.abs() * beams.saturating_sub(1) as f64;
    if scan.angle_increment.abs() > MAX_ANGLE || span > MAX_ANGLE + 1e-6 {
        return Err(FieldError::new(
            "scan.angle_increment",
            format!(
                "{} rad between beams makes {beams} beams span {} rad, more than a full \
                 turn (2π ≈ 6.283)",
                number_text(scan.angle_increment),
                number_text(span)
            ),
        ));
    }
    Ok(())
}

/// Checks the numbers of a state that serde cannot: finite coordinates, landmark distances and
/// extents that are not negative, bearings within a turn. `prefix` is the state's field path
/// (`"state."` in a trace record, empty for a bare state), for the error's field.
pub fn check_state(state: &State, prefix: &str) -> Result<(), FieldError> {
    let at = |field: String| format!("{prefix}{field}");
    finite(&at("robot.x".into()), state.robot.x)?;
    finite(&at("robot.y".into()), state.robot.y)?;
    finite(&at("robot.theta".into()), state.robot.theta)?;
    if let Some(goal) = &state.goal {
        finite(&at("goal.x".into()), goal.x)?;
        finite(&at("goal.y".into()), goal.y)?;
    }
    for (i, l) in state.landmarks.iter().enumerate() {
        for (name, v) in [("dist", l.dist), ("attr", l.attr)] {
            let field = at(format!("landmarks[{i}].{name}"));
            finite(&field, v)?;
            if v < 0.0 {
                return Err(FieldError::new(
                    field,
                    format!(
                        "{} is negative; distances and extents are metres, at least 0",
                        number_text(v)
                    ),
                ));
            }
        }
        let field = at(format!("landmarks[{i}].angle"));
        finite(&field, l.angle)?;
        if l.angle.abs() > MAX_ANGLE {
            return Err(FieldError::new(
                field,
                format!(
                    "{} is not a bearing in radians (at most a full turn, 2π ≈ 6.283, either way)",
                    number_text(l.angle)
                ),
            ));
        }
    }
    Ok(())
}

/// The wire form of a raw record: like [`RawRecord`] but `null` is allowed for a reading.
#[derive(Deserialize)]
struct RawWire {
    t: f64,
    pose: Pose,
    odom: Odom,
    scan: ScanWire,
    #[serde(default)]
    sonar: Option<Vec<Option<f64>>>,
    #[serde(default)]
    goal: Option<Point>,
    #[serde(default)]
    action: Option<Action>,
}

#[derive(Deserialize)]
struct ScanWire {
    angle_min: f64,
    angle_increment: f64,
    range_min: f64,
    range_max: f64,
    ranges: Vec<Option<f64>>,
}

impl JsonlRecord for RawRecord {
    fn parse_line(line: &str) -> Result<Self, FieldError> {
        let w: RawWire = parse_json(line)?;
        finite("t", w.t)?;
        finite("pose.x", w.pose.x)?;
        finite("pose.y", w.pose.y)?;
        finite("pose.theta", w.pose.theta)?;
        finite("odom.v", w.odom.v)?;
        finite("odom.w", w.odom.w)?;
        finite("scan.angle_min", w.scan.angle_min)?;
        finite("scan.angle_increment", w.scan.angle_increment)?;
        finite("scan.range_min", w.scan.range_min)?;
        finite("scan.range_max", w.scan.range_max)?;
        if w.scan.range_max <= w.scan.range_min {
            return Err(FieldError::new(
                "scan.range_max",
                format!(
                    "must be greater than scan.range_min ({} <= {})",
                    w.scan.range_max, w.scan.range_min
                ),
            ));
        }
        check_scan_angles(&w.scan)?;
        if let Some(goal) = &w.goal {
            finite("goal.x", goal.x)?;
            finite("goal.y", goal.y)?;
        }
        let no_return = |r: Option<f64>| r.unwrap_or(f64::NAN);
        Ok(RawRecord {
            t: w.t,
            pose: w.pose,
            odom: w.odom,
            scan: Scan {
                angle_min: w.scan.angle_min,
                angle_increment: w.scan.angle_increment,
                range_min: w.scan.range_min,
                range_max: w.scan.range_max,
                ranges: w.scan.ranges.into_iter().map(no_return).collect(),
            },
            sonar: w
                .sonar
                .map(|s| s.into_iter().map(no_return).collect::<Vec<_>>()),
            goal: w.goal,
            action: w.action,
        })
    }

    fn other_kind(line: &str) -> Option<String> {
        has_keys(line, &["state"], &["pose", "scan"]).then(|| {
            "this is a high-level trace (records with `state`), already abstracted; a raw trace \
             has `pose`, `odom` and `scan` in each record"
                .to_string()
        })
    }
}

impl JsonlRecord for TraceRecord {
    fn parse_line(line: &str) -> Result<Self, FieldError> {
        let r: TraceRecord = parse_json(line)?;
        finite("t", r.t)?;
        check_state(&r.state, "state.")?;
        Ok(r)
    }

    fn other_kind(line: &str) -> Option<String> {
        has_keys(line, &["pose", "scan"], &["state"]).then(|| {
            "this is a raw trace (records with `pose` and `scan`), not a high-level one; \
             `trp abstract` turns it into one"
                .to_string()
        })
    }
}

/// Reads records of type `T`, one per line; see the module docs.
pub struct JsonlReader<R, T> {
    lines: LineReader<R>,
    file: String,
    line: u64,
    buf: Vec<u8>,
    finished: bool,
    /// Whether a non-blank line was read (the first one is checked for the wrong kind).
    seen_record: bool,
    _record: PhantomData<fn() -> T>,
}

pub type RawTraceReader<R> = JsonlReader<R, RawRecord>;
pub type TraceReader<R> = JsonlReader<R, TraceRecord>;

impl<R: BufRead, T: JsonlRecord> JsonlReader<R, T> {
    /// Read from `input`; `file` names it in error messages.
    pub fn new(input: R, file: impl Into<String>) -> Self {
        Self::with_max_line(input, file, DEFAULT_MAX_LINE)
    }

    pub fn with_max_line(input: R, file: impl Into<String>, max_line: usize) -> Self {
        Self {
            lines: LineReader::new(input, max_line),
            file: file.into(),
            line: 0,
            buf: Vec::new(),
            finished: false,
            seen_record: false,
            _record: PhantomData,
        }
    }

    fn bad(&self, err: FieldError) -> TraceError {
        TraceError::BadRecord {
            file: self.file.clone(),
            line: self.line,
            field: err.field,
            message: err.message,
        }
    }

    /// The bad record `err` of a line of `kind`, noting a truncated last line.
    fn unterminated(&self, kind: Line, mut err: FieldError) -> TraceError {
        if kind == Line::Unterminated {
            err.message = format!(
                "truncated last line (no newline at the end of the file; \
                 was the writer interrupted?): {}",
                err.message
            );
        }
        self.bad(err)
    }
}

impl<R: BufRead, T: JsonlRecord> Iterator for JsonlReader<R, T> {
    type Item = Result<(u64, T), TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.finished {
            let kind = match self.lines.read_line(&mut self.buf) {
                Ok(Some(kind)) => kind,
                Ok(None) => {
                    self.finished = true;
                    return None;
                }
                Err(e) => {
                    self.finished = true;
                    return Some(Err(TraceError::io(&self.file, &e)));
                }
            };
            self.line += 1;
            if let Line::TooLong(len) = kind {
                return Some(Err(self.bad(FieldError {
                    field: None,
                    message: format!("line of {len} bytes is longer than the limit; skipped"),
                })));
            }
            let text = match std::str::from_utf8(&self.buf) {
                Ok(text) => text,
                Err(e) => {
                    let at = e.valid_up_to() + 1;
                    return Some(Err(self.bad(FieldError {
                        field: None,
                        message: format!("not valid UTF-8 (byte {at} of the line)"),
                    })));
                }
            };
            if text.trim().is_empty() {
                continue;
            }
            // The reader drops a byte order mark at the start of the file; one further on
            // (files joined with `cat`) would read as "expected value (column 1)".
            if text.starts_with('\u{FEFF}') {
                self.seen_record = true;
                return Some(Err(self.bad(FieldError {
                    field: None,
                    message: "the line starts with a byte order mark (U+FEFF), which belongs \
                              only at the start of a file (were files joined?); skipped"
                        .to_string(),
                })));
            }
            let first = !std::mem::replace(&mut self.seen_record, true);
            return Some(match T::parse_line(text) {
                Ok(record) => Ok((self.line, record)),
                Err(err) if first => match T::other_kind(text) {
                    Some(message) => {
                        self.finished = true;
                        Err(TraceError::WrongKind {
                            file: self.file.clone(),
                            line: self.line,
                            message,
                        })
                    }
                    None => Err(self.unterminated(kind, err)),
                },
                Err(err) => Err(self.unterminated(kind, err)),
            });
        }
        None
    }
}

/// Open a raw trace (plain or gzip) for reading.
pub fn read_raw_trace(path: &Path) -> Result<RawTraceReader<Box<dyn BufRead + Send>>, TraceError> {
    let name = path.display().to_string();
    let input = input::open(path, None).map_err(|e| TraceError::io(&name, &e))?;
    Ok(JsonlReader::new(input, name))
}

/// Open a high-level trace (plain or gzip) for reading.
pub fn read_trace(path: &Path) -> Result<TraceReader<Box<dyn BufRead + Send>>, TraceError> {
    let name = path.display().to_string();
    let input = input::open(path, None).map_err(|e| TraceError::io(&name, &e))?;
    Ok(JsonlReader::new(input, name))
}

/// Writes records of type `T`, one JSON object per line, flushing after each.
pub struct JsonlWriter<W: Write, T> {
    out: W,
    buf: Vec<u8>,
    _record: PhantomData<fn(&T)>,
}

pub type RawTraceWriter<W> = JsonlWriter<W, RawRecord>;
pub type TraceWriter<W> = JsonlWriter<W, TraceRecord>;

impl<W: Write, T: Serialize> JsonlWriter<W, T> {
    pub fn new(out: W) -> Self {
        Self {
            out,
            buf: Vec::new(),
            _record: PhantomData,
        }
    }

    /// Write one record as one line and flush it.
    pub fn write(&mut self, record: &T) -> io::Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, record)?;
        self.buf.push(b'\n');
        // One write of the whole line, then a flush: a crash can cut only this line.
        self.out.write_all(&self.buf)?;
        self.out.flush()
    }

    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<T: Serialize> JsonlWriter<BufWriter<File>, T> {
    /// Create (or truncate) the file at `path`.
    pub fn create(path: &Path) -> io::Result<Self> {
        Ok(Self::new(BufWriter::new(File::create(path)?)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(t: f64) -> RawRecord {
        RawRecord {
            t,
            pose: Pose {
                x: 1.0,
                y: 2.0,
                theta: 0.5,
            },
            odom: Odom { v: 0.4, w: -0.1 },
            scan: Scan {
                angle_min: -1.5,
                angle_increment: 0.5,
                range_min: 0.1,
                range_max: 8.0,
                ranges: vec![1.0, 2.5, 3.0, 0.5, 1.25, 7.0, 0.2],
            },
            sonar: Some(vec![0.3, 2.0]),
            goal: Some(Point { x: 4.0, y: -1.0 }),
            action: Some(Action::GoFwd),
        }
    }

    fn read_all<T: JsonlRecord>(text: &[u8]) -> Vec<Result<(u64, T), String>> {
        JsonlReader::<_, T>::new(text, "t.jsonl")
            .map(|r| r.map_err(|e| e.to_string()))
            .collect()
    }

    #[test]
    fn raw_records_round_trip_and_null_is_no_return() {
        let mut w = RawTraceWriter::new(Vec::new());
        w.write(&raw(0.0)).unwrap();
        let mut second = raw(0.1);
        second.scan.ranges[2] = f64::INFINITY;
        w.write(&second).unwrap();
        let bytes = w.into_inner();
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert_eq!(text.lines().count(), 2);
        assert!(
            text.lines().nth(1).unwrap().contains("2.5,null,0.5"),
            "{text}"
        );
        let back = read_all::<RawRecord>(&bytes);
        assert_eq!(back[0], Ok((1, raw(0.0))));
        let (_, rec) = back[1].clone().unwrap();
        assert!(rec.scan.ranges[2].is_nan());
    }

    #[test]
    fn a_bad_field_is_named_with_file_and_line() {
        let good = serde_json::to_string(&raw(0.0)).unwrap();
        let bad = good.replace("[1.0,2.5,3.0", "[1.0,2.5,\"x\"");
        let text = format!("{good}\n{bad}\n{good}\n");
        let got = read_all::<RawRecord>(text.as_bytes());
        assert!(got[0].is_ok() && got[2].is_ok());
        let err = got[1].clone().unwrap_err();
        assert!(
            err.starts_with(
                "t.jsonl:2: field 'scan.ranges[2]': invalid type: string \"x\", expected a number"
            ),
            "{err}"
        );
    }

    #[test]
    fn a_truncated_last_line_is_reported_as_such() {
        let good = serde_json::to_string(&raw(0.0)).unwrap();
        let text = format!("{good}\n{}", &good[..good.len() / 2]);
        let got = read_all::<RawRecord>(text.as_bytes());
        let err = got[1].clone().unwrap_err();
        assert!(err.starts_with("t.jsonl:2: "), "{err}");
        assert!(err.contains("truncated last line"), "{err}");
    }

    #[test]
    fn non_finite_and_inconsistent_values_are_rejected() {
        let good = serde_json::to_string(&raw(0.0)).unwrap();
        let cases = [
            (good.replace("\"t\":0.0", "\"t\":null"), "field 't'"),
            (
                good.replace("\"range_max\":8.0", "\"range_max\":0.05"),
                "field 'scan.range_max'",
            ),
            (good.replace("\"v\":0.4", "\"v\":1e999"), "field 'odom.v'"),
            (good.replace("\"go_fwd\"", "\"fly\""), "field 'action'"),
        ];
        for (line, want) in cases {
            let got = read_all::<RawRecord>(line.as_bytes());
            let err = got[0].clone().unwrap_err();
            assert!(err.contains(want), "{line}\n{err}");
        }
    }

    #[test]
    fn a_trace_of_the_other_kind_is_named_at_its_first_record() {
        let raw_line = serde_json::to_string(&raw(0.0)).unwrap();
        let high_line = r#"{"t":0.0,"state":{"robot":{"x":0.0,"y":0.0,"theta":0.0},"rear":false,"goal":null,"landmarks":[]},"action":"stop"}"#;
        let text = format!("\n{high_line}\n{high_line}\n");
        let got = read_all::<RawRecord>(text.as_bytes());
        assert_eq!(got.len(), 1, "reading stops: {got:?}");
        let err = got[0].clone().unwrap_err();
        assert!(
            err.starts_with(
                "t.jsonl:2: this is a high-level trace (records with `state`), already abstracted"
            ),
            "{err}"
        );
        let text = format!("{raw_line}\n{raw_line}\n");
        let got = read_all::<TraceRecord>(text.as_bytes());
        assert_eq!(got.len(), 1, "reading stops: {got:?}");
        let err = got[0].clone().unwrap_err();
        assert!(err.starts_with("t.jsonl:1: this is a raw trace"), "{err}");
        // Past the first record, a line of the other kind is one bad record among good ones.
        let text = format!("{raw_line}\n{high_line}\n{raw_line}\n");
        let got = read_all::<RawRecord>(text.as_bytes());
        assert_eq!(got.len(), 3);
        assert!(got[1].clone().unwrap_err().contains("missing field `pose`"));
        // A first record that is merely broken is a bad record, and reading goes on.
        let broken = raw_line.replace("\"pose\"", "\"pos\"");
        let got = read_all::<RawRecord>(format!("{broken}\n{raw_line}\n").as_bytes());
        assert_eq!(got.len(), 2);
        assert!(got[1].is_ok());
    }

    #[test]
    fn high_level_records_round_trip() {
        let rec = TraceRecord {
            t: 1.5,
            state: trp_runtime::State {
                robot: Pose::default(),
                rear: true,
                goal: None,
                landmarks: vec![trp_runtime::Landmark {
                    dist: 1.19,
                    angle: -0.465,
                    attr: 3.98,
                    kind: trp_runtime::LandmarkKind::Right,
                }],
            },
            action: Action::TurnLeft,
        };
        let mut w = TraceWriter::new(Vec::new());
        w.write(&rec).unwrap();
        w.write(&rec).unwrap();
        let bytes = w.into_inner();
        let got = read_all::<TraceRecord>(&bytes);
        assert_eq!(got, vec![Ok((1, rec.clone())), Ok((2, rec))]);
    }
}
