//! A reader of CARMEN laser logs (plain or gzip) that gives raw trace records, one per scan.
//!
//! Messages read: `FLASER` and `ROBOTLASER1` (one record each), `ODOM` (motion between scans)
//! and `PARAM robot_front_laser_max` (the no-return range of `FLASER`). Every other message
//! (`NEFF`, `SONAR`, `TRUEPOS`, ...) is ignored. The quirks of the real "-corrected" logs, see
//! `../shared/data/README.md`, are handled so:
//!
//! * **SLAM-corrected poses.** A scan's pose is the corrected pose, so the change between two
//!   scans' poses includes SLAM jumps. The motion between scans k and k+1 is taken instead as
//!   the pose of the last `ODOM` before scan k+1 (the corrected pose k plus raw odometry since)
//!   minus the pose of scan k; with no such `ODOM` (the CSAIL log has none) the pose of scan
//!   k+1 is used. The forward speed `v` is that displacement along scan k's heading over the
//!   time between the scans, the turn rate `w` the wrapped heading change over that time. The
//!   record of scan k carries the motion that followed it (the action being executed while it
//!   was sensed); the last scan repeats the previous motion. The logs' `tv`/`rv` fields are not
//!   used (they are 0 in the CSAIL log).
//! * **Echoed ODOM.** An `ODOM` line right after a scan that repeats the scan's pose (with a
//!   junk timestamp) is skipped.
//! * **Backward timestamps.** Times are the messages' IPC timestamps relative to the first
//!   scan; a scan whose time is not after the previous one's keeps the previous time (the
//!   record stays in order) and its interval reuses the previous motion. Backward `ODOM`
//!   timestamps do not matter: only the order of `ODOM` lines is used.
//! * **Absurd timestamps.** A scan whose time is more than [`MAX_FORWARD_JUMP`] after or
//!   [`MAX_BACKWARD_JUMP`] before the previous scan's (`1e308`, `-1e308`, a corrupted digit)
//!   is held until the next scan decides: if the next scan agrees with the previous one, the
//!   odd one out is a bad record (the motion around it comes from its neighbours); if the next
//!   scan agrees with it, the clock really jumped, and it is kept (a backward jump keeps the
//!   previous time). When the first scan is the odd one out, it is the bad record. So one bad
//!   time costs one record, never the labels of the rest of the log.
//! * **Parameters.** A `PARAM robot_front_laser_max` that is not a number above `range_min`
//!   is a bad record (unless `flaser_range_max` overrides it); the previous value stays.
//! * **Angles.** `FLASER` carries none: 180/181 beams start at -pi/2 with a step of pi/180,
//!   360/361 beams with pi/360; other counts spread over pi.
//!
//! A malformed line is a bad record naming the message and field
//! (`log:12: field 'FLASER.ranges[17]': expected a number, found "abc"`); the caller may skip
//! it and go on.

use crate::input::{Line, LineReader, DEFAULT_MAX_LINE};
use crate::trace::{number_text, FieldError, TraceError};
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::io::BufRead;
use trp_runtime::trace::{Odom, RawRecord};
use trp_runtime::{Pose, Scan};

/// Choices that the logs do not record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarmenOptions {
    /// Readings below this are discarded, metres. Default 0.02 (the logs' shortest real
    /// reading is 0.12 m; 0 means "no reading" on some drivers).
    pub range_min: f64,
    /// The no-return range of `FLASER` scans. `None` (default): `PARAM robot_front_laser_max`
    /// when the log has it, else 50 m (the ACES log marks no return with 50.0, the others with
    /// 81.91). `ROBOTLASER1` carries its own maximum range.
    pub flaser_range_max: Option<f64>,
}

impl Default for CarmenOptions {
    fn default() -> Self {
        Self {
            range_min: 0.02,
            flaser_range_max: None,
        }
    }
}

const FLASER_DEFAULT_RANGE_MAX: f64 = 50.0;

/// A scan more than this many seconds after the previous one is suspect (the real logs' longest
/// gap is 38 s): it is kept only if the next scan agrees with it.
pub const MAX_FORWARD_JUMP: f64 = 600.0;

/// A scan more than this many seconds before the previous one is suspect (the Intel log's
/// scan times go back by up to 0.86 s).
pub const MAX_BACKWARD_JUMP: f64 = 10.0;

/// Whether a scan at time `next` can follow one at `prev` without a jump of the clock.
fn in_step(prev: f64, next: f64) -> bool {
    let dt = next - prev;
    (-MAX_BACKWARD_JUMP..=MAX_FORWARD_JUMP).contains(&dt)
}

/// A time for a message: plain for ordinary values, in scientific notation for absurd ones.
fn seconds(t: f64) -> String {
    if t != 0.0 && !(1e-3..1e12).contains(&t.abs()) {
        format!("{t:e} s")
    } else {
        format!("{t} s")
    }
}

/// Counts of the quirks met, for the summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CarmenStats {
    pub scans: u64,
    pub odom_lines: u64,
    pub echoed_odom_skipped: u64,
    pub backward_scan_times: u64,
    pub ignored_lines: u64,
    /// Scans whose timestamps were out of line with their neighbours (reported as bad records).
    pub bad_scan_times: u64,
    /// Jumps of the clock confirmed by the scans after them (kept).
    pub clock_jumps: u64,
}

/// A scan read but not yet emitted: its motion is known only when the next scan arrives.
struct PendingScan {
    line: u64,
    /// `FLASER` or `ROBOTLASER1`, for messages.
    message: &'static str,
    /// The time in the log (`t` is relative to the log's first scan).
    raw_time: f64,
    t: f64,
    pose: Pose,
    scan: Scan,
}

/// A scan whose time jumped, held until the next scan says whether the clock jumped too.
struct Suspect {
    line: u64,
    message: &'static str,
    raw_time: f64,
    pose: Pose,
    scan: Scan,
    /// The pose of the last `ODOM` between the previous scan and this one.
    odom_before: Option<Pose>,
}

/// Iterator of `Result<(line, RawRecord), TraceError>` over a CARMEN log.
pub struct CarmenReader<R> {
    lines: LineReader<R>,
    file: String,
    line: u64,
    buf: Vec<u8>,
    options: CarmenOptions,
    front_laser_max: Option<f64>,
    /// Whether the previous message was a scan (so an `ODOM` now is an echo).
    after_scan: bool,
    /// The pose of the last non-echo `ODOM` since the pending scan (since the suspect, when
    /// there is one).
    odom_since_scan: Option<Pose>,
    /// The log time of relative time 0: the first scan's, unless the clock jumped back.
    first_time: Option<f64>,
    pending: Option<PendingScan>,
    suspect: Option<Suspect>,
    last_odom: Odom,
    ready: VecDeque<Result<(u64, RawRecord), TraceError>>,
    finished: bool,
    stats: CarmenStats,
}

impl<R: BufRead> CarmenReader<R> {
    /// Read from `input`; `file` names it in error messages.
    pub fn new(input: R, file: impl Into<String>, options: CarmenOptions) -> Self {
        Self::with_max_line(input, file, options, DEFAULT_MAX_LINE)
    }

    pub fn with_max_line(
        input: R,
        file: impl Into<String>,
        options: CarmenOptions,
        max_line: usize,
    ) -> Self {
        Self {
            lines: LineReader::new(input, max_line),
            file: file.into(),
            line: 0,
            buf: Vec::new(),
            options,
            front_laser_max: None,
            after_scan: false,
            odom_since_scan: None,
            first_time: None,
            pending: None,
            suspect: None,
            last_odom: Odom::default(),
            ready: VecDeque::new(),
            finished: false,
            stats: CarmenStats::default(),
        }
    }

    pub fn stats(&self) -> CarmenStats {
        self.stats
    }

    fn bad(&self, err: FieldError) -> TraceError {
        TraceError::BadRecord {
            file: self.file.clone(),
            line: self.line,
            field: err.field,
            message: err.message,
        }
    }

    /// Handle the line in `self.buf`; pushes finished records and errors onto `ready`.
    fn handle_line(&mut self, kind: Line) {
        // Move the buffer out so the line can be parsed while `self` is updated.
        let buf = std::mem::take(&mut self.buf);
        self.handle_text(&buf, kind);
        self.buf = buf;
    }

    fn handle_text(&mut self, bytes: &[u8], kind: Line) {
        if let Line::TooLong(len) = kind {
            let err = self.bad(FieldError {
                field: None,
                message: format!("line of {len} bytes is longer than the limit; skipped"),
            });
            self.ready.push_back(Err(err));
            return;
        }
        let text = match std::str::from_utf8(bytes) {
            Ok(text) => text,
            Err(e) => {
                let err = self.bad(FieldError {
                    field: None,
                    message: format!("not valid UTF-8 (byte {} of the line)", e.valid_up_to() + 1),
                });
                self.ready.push_back(Err(err));
                return;
            }
        };
        // A no-break space (or other Unicode space) between fields would glue two fields into
        // one and drop the line as an unknown message without a word: say so instead.
        if let Some((at, c)) = text
            .char_indices()
            .find(|&(_, c)| c.is_whitespace() && !c.is_ascii())
            .filter(|_| !text.trim_start().starts_with('#'))
        {
            let err = self.bad(FieldError {
                field: None,
                message: format!(
                    "a non-ASCII space (U+{:04X}) at byte {} separates fields; CARMEN fields \
                     are separated by ASCII spaces or tabs; skipped",
                    u32::from(c),
                    at + 1
                ),
            });
            self.ready.push_back(Err(err));
            return;
        }
        let mut fields = text.split_ascii_whitespace();
        let Some(message) = fields.next() else {
            return;
        };
        let fields: Fields = Fields::new(message, fields);
        let result = match message {
            "FLASER" => self.parse_flaser(&fields).map(Some),
            "ROBOTLASER1" => self.parse_robotlaser(&fields).map(Some),
            "ODOM" => self.parse_odom(&fields).map(|()| None),
            "PARAM" => self.parse_param(&fields).map(|()| None),
            _ if message.starts_with('#') => Ok(None),
            _ => {
                self.stats.ignored_lines += 1;
                Ok(None)
            }
        };
        match result {
            Ok(Some((t, pose, scan))) => self.scan_read(message_name(message), t, pose, scan),
            Ok(None) => {}
            Err(mut err) => {
                if kind == Line::Unterminated {
                    err.message = format!(
                        "truncated last line (no newline at the end of the file): {}",
                        err.message
                    );
                }
                self.after_scan = false;
                let err = self.bad(err);
                self.ready.push_back(Err(err));
            }
        }
    }

    /// `PARAM name value ...`: only `robot_front_laser_max` is used.
    fn parse_param(&mut self, f: &Fields) -> Result<(), FieldError> {
        let name = "robot_front_laser_max";
        if f.get(0) != Some(name) || self.options.flaser_range_max.is_some() {
            return Ok(());
        }
        let field = format!("PARAM.{name}");
        let text = f
            .get(1)
            .ok_or_else(|| FieldError::new(&field, "missing (the line ends early)"))?;
        let min = self.options.range_min;
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v > min => {
                self.front_laser_max = Some(v);
                Ok(())
            }
            _ => Err(FieldError::new(
                field,
                format!(
                    "expected the no-return range of FLASER scans, a number of metres above \
                     {min}, found {:?}; FLASER scans keep a range_max of {} m",
                    shorten(text),
                    self.front_laser_max.unwrap_or(FLASER_DEFAULT_RANGE_MAX)
                ),
            )),
        }
    }

    fn parse_odom(&mut self, f: &Fields) -> Result<(), FieldError> {
        let pose = Pose {
            x: f.finite(0, "x")?,
            y: f.finite(1, "y")?,
            theta: f.finite(2, "theta")?,
        };
        self.stats.odom_lines += 1;
        // The echo repeats the scan's pose; a log without echoes keeps its first ODOM.
        let last_scan = match (&self.suspect, &self.pending) {
            (Some(suspect), _) => Some(suspect.pose),
            (None, Some(pending)) => Some(pending.pose),
            (None, None) => None,
        };
        let repeats_scan = last_scan.is_some_and(|scan| {
            (scan.x - pose.x).abs() < 1e-9
                && (scan.y - pose.y).abs() < 1e-9
                && (scan.theta - pose.theta).abs() < 1e-9
        });
        if std::mem::take(&mut self.after_scan) && repeats_scan {
            self.stats.echoed_odom_skipped += 1;
        } else {
            self.odom_since_scan = Some(pose);
        }
        Ok(())
    }

    /// `FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_time host logger_time`
    fn parse_flaser(&self, f: &Fields) -> Result<(f64, Pose, Scan), FieldError> {
        let n = f.count(0, "num_readings")?;
        f.expect_len(1 + n + 9, n, "num_readings")?;
        let ranges = (0..n)
            .map(|i| f.number(1 + i, &format!("ranges[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let pose = f.pose(1 + n)?;
        let t = f.finite(1 + n + 6, "ipc_timestamp")?;
        let step = match n {
            180 | 181 => PI / 180.0,
            360 | 361 => PI / 360.0,
            _ => PI / (n.max(2) - 1) as f64,
        };
        let range_max = self
            .options
            .flaser_range_max
            .or(self.front_laser_max)
            .unwrap_or(FLASER_DEFAULT_RANGE_MAX);
        let scan = Scan {
            angle_min: -PI / 2.0,
            angle_increment: step,
            range_min: self.options.range_min,
            range_max,
            ranges,
        };
        Ok((t, pose, scan))
    }

    /// `ROBOTLASER1 type start fov res max_range accuracy remission_mode n r1..rn m e1..em
    /// laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fsd ssd turn_axis
    /// ipc_time host logger_time`
    fn parse_robotlaser(&self, f: &Fields) -> Result<(f64, Pose, Scan), FieldError> {
        let start = f.finite(1, "start_angle")?;
        let fov = f.finite(2, "fov")?;
        let resolution = f.finite(3, "angular_resolution")?;
        let range_max = f.finite(4, "maximum_range")?;
        // As FLASER's range from PARAM: a no-return range at or below range_min, a field of
        // view or step that is no angle, would turn every reading into nonsense.
        let min = self.options.range_min;
        if range_max <= min {
            return Err(FieldError::new(
                f.field("maximum_range"),
                format!(
                    "expected the no-return range, a number of metres above {min}, found {}",
                    number_text(range_max)
                ),
            ));
        }
        let turn = 2.0 * PI + 1e-9;
        if !(fov > 0.0 && fov <= turn) {
            return Err(FieldError::new(
                f.field("fov"),
                format!(
                    "expected a field of view above 0 and at most 2π rad, found {}",
                    number_text(fov)
                ),
            ));
        }
        if !(resolution > 0.0 && resolution <= fov) || start.abs() > turn {
            let (name, v) = if start.abs() > turn {
                ("start_angle", start)
            } else {
                ("angular_resolution", resolution)
            };
            return Err(FieldError::new(
                f.field(name),
                format!(
                    "expected an angle in radians (a step above 0 and at most the field of \
                     view {fov}; a start within a turn), found {}",
                    number_text(v)
                ),
            ));
        }
        let n = f.count(7, "num_readings")?;
        let m = f.count(8 + n, "num_remissions")?;
        f.expect_len(8 + n + 1 + m + 6 + 5 + 3, n, "num_readings")?;
        let ranges = (0..n)
            .map(|i| f.number(8 + i, &format!("ranges[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let after = 8 + n + 1 + m;
        let pose = f.pose(after + 3)?;
        let t = f.finite(after + 6 + 5, "ipc_timestamp")?;
        let scan = Scan {
            angle_min: start,
            angle_increment: resolution,
            range_min: self.options.range_min,
            range_max,
            ranges,
        };
        Ok((t, pose, scan))
    }

    /// A scan was read: check its time against the previous scan's (and the suspect's), then
    /// keep it, hold it as the suspect, or report it.
    fn scan_read(&mut self, message: &'static str, raw_time: f64, pose: Pose, scan: Scan) {
        self.after_scan = true;
        let line = self.line;
        let prev_time = self.pending.as_ref().map(|p| p.raw_time);
        let this = Suspect {
            line,
            message,
            raw_time,
            pose,
            scan,
            odom_before: None,
        };
        if let Some(suspect) = self.suspect.take() {
            let prev = prev_time.unwrap_or(suspect.raw_time);
            if in_step(prev, raw_time) {
                // The suspect is the odd one out; this scan follows the previous one.
                self.reject_suspect(suspect, Some((line, raw_time)));
                self.keep(this);
            } else if in_step(suspect.raw_time, raw_time) {
                // This scan agrees with the suspect: the clock jumped (or, when the previous
                // scan was the first, that first scan's time was the bad one).
                if self.stats.scans == 1 {
                    self.reject_first(&suspect, (line, raw_time));
                } else {
                    self.stats.clock_jumps += 1;
                }
                let odom_after = self.odom_since_scan.take();
                self.odom_since_scan = suspect.odom_before;
                self.keep(Suspect {
                    odom_before: None,
                    ..suspect
                });
                self.odom_since_scan = odom_after;
                self.keep(this);
            } else {
                // Neither: the suspect is bad, and this scan is suspect in its turn.
                self.reject_suspect(suspect, Some((line, raw_time)));
                self.hold(this);
            }
            return;
        }
        match prev_time {
            Some(prev) if !in_step(prev, raw_time) => self.hold(this),
            _ => self.keep(this),
        }
    }

    fn hold(&mut self, mut suspect: Suspect) {
        suspect.odom_before = self.odom_since_scan.take();
        self.suspect = Some(suspect);
    }

    /// Report the suspect as a bad record; the motion from the previous scan to the next goes
    /// round it. `next` is the line and time of the scan that settled it (`None` at the end).
    fn reject_suspect(&mut self, suspect: Suspect, next: Option<(u64, f64)>) {
        self.stats.bad_scan_times += 1;
        self.odom_since_scan = self.odom_since_scan.or(suspect.odom_before);
        let prev = self
            .pending
            .as_ref()
            .map(|p| format!("line {}: {}", p.line, seconds(p.raw_time)))
            .unwrap_or_default();
        let message = match next {
            Some((line, t)) => format!(
                "{} is out of line with the scans before and after it ({prev}; line {line}: {})",
                seconds(suspect.raw_time),
                seconds(t)
            ),
            None => format!(
                "{} is out of line with the scan before it ({prev}), and no scan after it shows \
                 that the clock jumped",
                seconds(suspect.raw_time)
            ),
        };
        self.report_time(suspect.line, suspect.message, message);
    }

    /// The first scan's time disagrees with the two scans after it: report and drop it.
    fn reject_first(&mut self, second: &Suspect, (line, t): (u64, f64)) {
        let Some(first) = self.pending.take() else {
            return;
        };
        self.stats.scans -= 1;
        self.stats.bad_scan_times += 1;
        self.first_time = None;
        let message = format!(
            "{} is out of line with the scans after it (line {}: {}; line {line}: {})",
            seconds(first.raw_time),
            second.line,
            seconds(second.raw_time),
            seconds(t)
        );
        self.report_time(first.line, first.message, message);
    }

    fn report_time(&mut self, line: u64, message: &str, text: String) {
        self.ready.push_back(Err(TraceError::BadRecord {
            file: self.file.clone(),
            line,
            field: Some(format!("{message}.ipc_timestamp")),
            message: text,
        }));
    }

    /// Keep a scan whose time is accepted: the pending scan gets its motion and is emitted.
    fn keep(&mut self, scan: Suspect) {
        let line = std::mem::replace(&mut self.line, scan.line);
        self.push_scan(scan.message, scan.raw_time, scan.pose, scan.scan);
        self.line = line;
    }

    fn push_scan(&mut self, message: &'static str, raw_time: f64, pose: Pose, scan: Scan) {
        self.stats.scans += 1;
        let mut first = *self.first_time.get_or_insert(raw_time);
        if let Some(prev) = &self.pending {
            if raw_time - first < prev.t - MAX_BACKWARD_JUMP {
                // A confirmed jump back of the clock: carry on from the previous time.
                first = raw_time - prev.t;
                self.first_time = Some(first);
            }
        }
        let mut t = raw_time - first;
        if let Some(prev) = self.pending.take() {
            let dt = t - prev.t;
            if dt > 1e-6 {
                let end = self.odom_since_scan.unwrap_or(pose);
                let (dx, dy) = (end.x - prev.pose.x, end.y - prev.pose.y);
                let forward = dx * prev.pose.theta.cos() + dy * prev.pose.theta.sin();
                self.last_odom = Odom {
                    v: forward / dt,
                    w: wrap_angle(end.theta - prev.pose.theta) / dt,
                };
            } else {
                self.stats.backward_scan_times += 1;
                t = prev.t;
            }
            self.emit(prev);
        }
        self.odom_since_scan = None;
        self.pending = Some(PendingScan {
            line: self.line,
            message,
            raw_time,
            t,
            pose,
            scan,
        });
    }

    fn emit(&mut self, scan: PendingScan) {
        let record = RawRecord {
            t: scan.t,
            pose: scan.pose,
            odom: self.last_odom,
            scan: scan.scan,
            sonar: None,
            goal: None,
            action: None,
        };
        self.ready.push_back(Ok((scan.line, record)));
    }
}

impl<R: BufRead> Iterator for CarmenReader<R> {
    type Item = Result<(u64, RawRecord), TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(item) = self.ready.pop_front() {
                return Some(item);
            }
            if self.finished {
                return None;
            }
            match self.lines.read_line(&mut self.buf) {
                Ok(Some(kind)) => {
                    self.line += 1;
                    self.handle_line(kind);
                }
                Ok(None) => {
                    self.finished = true;
                    if let Some(suspect) = self.suspect.take() {
                        // No later scan can confirm a jump of the clock.
                        self.reject_suspect(suspect, None);
                    }
                    if let Some(last) = self.pending.take() {
                        self.emit(last);
                    }
                }
                Err(e) => {
                    self.finished = true;
                    return Some(Err(TraceError::io(&self.file, &e)));
                }
            }
        }
    }
}

/// The message name as a static string, for the scans' field names.
fn message_name(message: &str) -> &'static str {
    if message == "ROBOTLASER1" {
        "ROBOTLASER1"
    } else {
        "FLASER"
    }
}

/// An angle wrapped into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The fields of one message after its name, with errors naming `MESSAGE.field`.
struct Fields<'a> {
    message: &'a str,
    items: Vec<&'a str>,
}

impl<'a> Fields<'a> {
    fn new(message: &'a str, rest: impl Iterator<Item = &'a str>) -> Self {
        Self {
            message,
            items: rest.collect(),
        }
    }

    fn get(&self, i: usize) -> Option<&'a str> {
        self.items.get(i).copied()
    }

    fn field(&self, name: &str) -> String {
        format!("{}.{name}", self.message)
    }

    /// A number; `nan` and `inf` are accepted here (an invalid reading, not a bad line).
    fn number(&self, i: usize, name: &str) -> Result<f64, FieldError> {
        let text = self
            .get(i)
            .ok_or_else(|| FieldError::new(self.field(name), "missing (the line ends early)"))?;
        text.parse::<f64>().map_err(|_| {
            FieldError::new(
                self.field(name),
                format!("expected a number, found {:?}", shorten(text)),
            )
        })
    }

    fn finite(&self, i: usize, name: &str) -> Result<f64, FieldError> {
        let v = self.number(i, name)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(FieldError::new(
                self.field(name),
                format!("expected a finite number, found {v}"),
            ))
        }
    }

    fn count(&self, i: usize, name: &str) -> Result<usize, FieldError> {
        let text = self
            .get(i)
            .ok_or_else(|| FieldError::new(self.field(name), "missing (the line ends early)"))?;
        let n = text.parse::<usize>().map_err(|_| {
            FieldError::new(
                self.field(name),
                format!("expected a count, found {:?}", shorten(text)),
            )
        })?;
        // No real laser has more beams; a larger count is a damaged line, and checking here
        // keeps the index arithmetic below far from overflow.
        if n > 100_000 {
            return Err(FieldError::new(
                self.field(name),
                format!("{n} is not a plausible number of readings"),
            ));
        }
        Ok(n)
    }

    fn expect_len(&self, want: usize, n: usize, count_name: &str) -> Result<(), FieldError> {
        if self.items.len() == want {
            return Ok(());
        }
        Err(FieldError::new(
            self.field(count_name),
            format!(
                "says {n} readings, so the line should have {} fields after {}, but it has {}",
                want,
                self.message,
                self.items.len()
            ),
        ))
    }

    fn pose(&self, at: usize) -> Result<Pose, FieldError> {
        Ok(Pose {
            x: self.finite(at, "x")?,
            y: self.finite(at + 1, "y")?,
            theta: self.finite(at + 2, "theta")?,
        })
    }
}

fn shorten(text: &str) -> String {
    match text.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Items = Vec<Result<(u64, RawRecord), String>>;

    fn read(log: &str) -> Items {
        CarmenReader::new(log.as_bytes(), "x.log", CarmenOptions::default())
            .map(|r| r.map_err(|e| e.to_string()))
            .collect()
    }

    fn flaser(n: usize, range: &str, pose: (f64, f64, f64), t: f64) -> String {
        let ranges = vec![range; n].join(" ");
        let (x, y, th) = pose;
        format!("FLASER {n} {ranges} {x} {y} {th} {x} {y} {th} {t} host {t}\n")
    }

    #[test]
    fn motion_comes_from_the_last_odom_before_the_next_scan() {
        let mut log = String::from("PARAM robot_front_laser_max 80.99 0 h 0\n");
        log += &flaser(360, "1.5", (0.0, 0.0, 0.0), 10.0);
        log += "ODOM 0 0 0 0 0 0 0 h 0\n"; // the echo: ignored
        log += "NEFF 10\n";
        log += "ODOM 0.2 0 0.05 0 0 0 10.4 h 10.4\n";
        log += "ODOM 0.45 0.0 0.1 0 0 0 10.2 h 10.2\n"; // backward time: order is what counts
                                                        // The corrected pose of the next scan jumped (a SLAM correction): not motion.
        log += &flaser(360, "81.91", (0.9, 0.3, 0.4), 10.5);
        log += "ODOM 0.9 0.3 0.4 0 0 0 0 h 0\n";
        let got = read(&log);
        assert_eq!(got.len(), 2);
        let (line, first) = got[0].clone().unwrap();
        assert_eq!(line, 2);
        assert_eq!(first.t, 0.0);
        assert!((first.odom.v - 0.9).abs() < 1e-9, "{:?}", first.odom);
        assert!((first.odom.w - 0.2).abs() < 1e-9, "{:?}", first.odom);
        assert_eq!(first.scan.ranges.len(), 360);
        assert!((first.scan.angle_increment - PI / 360.0).abs() < 1e-12);
        assert_eq!(first.scan.range_max, 80.99);
        let (_, second) = got[1].clone().unwrap();
        assert_eq!(second.t, 0.5);
        assert_eq!(second.odom, first.odom);
        assert!(!second.scan.is_valid(0));
    }

    #[test]
    fn an_odom_after_a_scan_that_moved_on_is_not_an_echo() {
        let mut log = flaser(180, "1.5", (0.0, 0.0, 0.0), 1.0);
        log += "ODOM 0.5 0 0 0 0 0 2.0 h 2.0\n";
        log += &flaser(180, "1.5", (0.7, 0.0, 0.0), 2.0);
        let got = read(&log);
        let (_, first) = got[0].clone().unwrap();
        assert!((first.odom.v - 0.5).abs() < 1e-9, "{:?}", first.odom);
    }

    #[test]
    fn robotlaser1_lines_give_their_own_geometry() {
        let ranges = vec!["2.0"; 361].join(" ");
        let log = format!(
            "ROBOTLASER1 0 -1.5 3.150447 0.008727 80.0 0.01 0 361 {ranges} 0 \
             0.1 0.2 0.3 1 2 0.5 0 0 0 0 0 100.0 b21 0.4\n"
        );
        let got = read(&log);
        let (_, rec) = got[0].clone().unwrap();
        assert_eq!(rec.scan.ranges.len(), 361);
        assert_eq!(rec.scan.angle_min, -1.5);
        assert_eq!(rec.scan.angle_increment, 0.008727);
        assert_eq!(rec.scan.range_max, 80.0);
        assert_eq!((rec.pose.x, rec.pose.y, rec.pose.theta), (1.0, 2.0, 0.5));
    }

    #[test]
    fn bad_lines_name_the_field_and_reading_goes_on() {
        let mut log = flaser(180, "1.0", (0.0, 0.0, 0.0), 1.0);
        log += &flaser(180, "1.0", (0.0, 0.0, 0.0), 2.0).replacen("1.0 1.0", "1.0 abc", 1);
        log += &flaser(180, "1.0", (0.0, 0.0, 0.0), 3.0).replacen(" 1.0", "", 1);
        log += "FLASER 180 1.0 2.0\n";
        log += "ODOM 1 nan 0 0 0 0 5 h 5\n";
        log += &flaser(180, "nan", (0.0, 0.0, 0.0), 4.0);
        let got = read(&log);
        let errors: Vec<_> = got.iter().filter_map(|r| r.clone().err()).collect();
        assert_eq!(errors.len(), 4, "{errors:#?}");
        assert!(
            errors[0]
                .starts_with("x.log:2: field 'FLASER.ranges[1]': expected a number, found \"abc\""),
            "{}",
            errors[0]
        );
        assert!(
            errors[1].starts_with("x.log:3: field 'FLASER.num_readings': says 180 readings"),
            "{}",
            errors[1]
        );
        assert!(
            errors[2].starts_with("x.log:4: field 'FLASER.num_readings'"),
            "{}",
            errors[2]
        );
        assert!(
            errors[3].starts_with("x.log:5: field 'ODOM.y': expected a finite number"),
            "{}",
            errors[3]
        );
        let records: Vec<_> = got.iter().filter_map(|r| r.clone().ok()).collect();
        assert_eq!(records.len(), 2);
        assert!(records[1].1.scan.ranges.iter().all(|r| r.is_nan()));
    }

    fn read_with_stats(log: &str) -> (Items, CarmenStats) {
        let mut reader = CarmenReader::new(log.as_bytes(), "x.log", CarmenOptions::default());
        let got = reader
            .by_ref()
            .map(|r| r.map_err(|e| e.to_string()))
            .collect();
        (got, reader.stats())
    }

    /// Scans 0.25 s apart moving 0.1 m each (0.4 m/s), at the given log times.
    fn steady_log(times: &[f64]) -> String {
        times
            .iter()
            .enumerate()
            .map(|(i, &t)| flaser(180, "1.5", (0.1 * i as f64, 0.0, 0.0), t))
            .collect()
    }

    fn split(got: &[Result<(u64, RawRecord), String>]) -> (Vec<(u64, RawRecord)>, Vec<String>) {
        let records = got.iter().filter_map(|r| r.clone().ok()).collect();
        let errors = got.iter().filter_map(|r| r.clone().err()).collect();
        (records, errors)
    }

    #[test]
    fn one_absurd_scan_time_is_a_bad_record_not_a_new_clock() {
        for odd in [1e308, -1e308, 5000.0, 80.0] {
            let mut times: Vec<f64> = (0..12).map(|i| 100.0 + 0.25 * i as f64).collect();
            times[5] = odd;
            let got = read(&steady_log(&times));
            let (records, errors) = split(&got);
            assert_eq!(errors.len(), 1, "{odd}: {errors:#?}");
            assert!(
                errors[0].starts_with("x.log:6: field 'FLASER.ipc_timestamp': "),
                "{}",
                errors[0]
            );
            assert!(
                errors[0].contains("out of line with the scans before and after it (line 5: 101 s; line 7: 101.5 s)"),
                "{}",
                errors[0]
            );
            assert_eq!(records.len(), 11);
            for (i, (_, r)) in records.iter().enumerate() {
                let want_t = if i < 5 {
                    0.25 * i as f64
                } else {
                    0.25 * (i + 1) as f64
                };
                assert!((r.t - want_t).abs() < 1e-9, "{odd}: record {i} at {}", r.t);
                // The interval round the dropped scan is 0.5 s and 0.2 m: still 0.4 m/s.
                assert!(
                    (r.odom.v - 0.4).abs() < 1e-9,
                    "{odd}: record {i}: {:?}",
                    r.odom
                );
            }
        }
        let big = read(&steady_log(&[1.0, 1.25, 1e308, 1.75]));
        let err = split(&big).1.remove(0);
        assert!(err.contains("1e308 s is out of line"), "{err}");
    }

    #[test]
    fn a_bad_first_or_last_scan_time_is_reported() {
        let got = read(&steady_log(&[1e308, 10.0, 10.25, 10.5]));
        let (records, errors) = split(&got);
        assert_eq!(errors.len(), 1, "{errors:#?}");
        assert!(
            errors[0].starts_with("x.log:1: field 'FLASER.ipc_timestamp': 1e308 s is out of line with the scans after it"),
            "{}",
            errors[0]
        );
        let times: Vec<f64> = records.iter().map(|(_, r)| r.t).collect();
        assert_eq!(times, [0.0, 0.25, 0.5]);
        assert!(records.iter().all(|(_, r)| (r.odom.v - 0.4).abs() < 1e-9));

        let got = read(&steady_log(&[10.0, 10.25, 10.5, -3e12]));
        let (records, errors) = split(&got);
        assert_eq!(errors.len(), 1, "{errors:#?}");
        assert!(
            errors[0].starts_with("x.log:4: field 'FLASER.ipc_timestamp': -3e12 s"),
            "{}",
            errors[0]
        );
        assert!(
            errors[0].contains("no scan after it shows that the clock jumped"),
            "{}",
            errors[0]
        );
        assert_eq!(records.len(), 3);
    }

    #[test]
    fn a_jump_of_the_clock_that_the_next_scans_confirm_is_kept() {
        // A pause of an hour: kept as a gap.
        let (got, stats) = read_with_stats(&steady_log(&[10.0, 10.25, 3610.25, 3610.5]));
        let (records, errors) = split(&got);
        assert!(errors.is_empty(), "{errors:#?}");
        let times: Vec<f64> = records.iter().map(|(_, r)| r.t).collect();
        assert_eq!(times, [0.0, 0.25, 3600.25, 3600.5]);
        assert_eq!(stats.clock_jumps, 1);
        // Two logs one after the other, the second's clock starting again: time carries on
        // from where it was (the interval across the reset keeps the previous motion).
        let (got, stats) = read_with_stats(&steady_log(&[500.0, 500.25, 500.5, 3.0, 3.25, 3.5]));
        let (records, errors) = split(&got);
        assert!(errors.is_empty(), "{errors:#?}");
        let times: Vec<f64> = records.iter().map(|(_, r)| r.t).collect();
        assert_eq!(times, [0.0, 0.25, 0.5, 0.5, 0.75, 1.0]);
        assert!(records.iter().all(|(_, r)| (r.odom.v - 0.4).abs() < 1e-9));
        assert_eq!(stats.clock_jumps, 1);
        assert_eq!(stats.backward_scan_times, 1);
    }

    #[test]
    fn a_bad_front_laser_max_is_a_bad_record() {
        for value in ["abc", "nan", "-5", "0", "inf", ""] {
            let mut log = format!("PARAM robot_front_laser_max {value}\n");
            log += &flaser(180, "1.5", (0.0, 0.0, 0.0), 1.0);
            let got = read(&log);
            let (records, errors) = split(&got);
            assert_eq!(errors.len(), 1, "{value:?}: {errors:#?}");
            assert!(
                errors[0].starts_with("x.log:1: field 'PARAM.robot_front_laser_max': "),
                "{}",
                errors[0]
            );
            assert_eq!(records.len(), 1);
            assert_eq!(records[0].1.scan.range_max, FLASER_DEFAULT_RANGE_MAX);
        }
        // Given on the command line, the log's value is not used, so not checked.
        let log = format!(
            "PARAM robot_front_laser_max abc\n{}",
            flaser(180, "1.5", (0.0, 0.0, 0.0), 1.0)
        );
        let options = CarmenOptions {
            flaser_range_max: Some(30.0),
            ..CarmenOptions::default()
        };
        let got: Vec<_> = CarmenReader::new(log.as_bytes(), "x.log", options).collect();
        assert!(got.iter().all(|r| r.is_ok()));
        // Other parameters are not read.
        assert_eq!(split(&read("PARAM robot_timeout abc\n")).1.len(), 0);
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for a in [-10.0, -PI, -1.0, 0.0, 1.0, PI, 7.0] {
            let w = wrap_angle(a);
            assert!(w > -PI - 1e-12 && w <= PI + 1e-12, "{a} -> {w}");
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-9
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-9
            );
        }
    }
}
