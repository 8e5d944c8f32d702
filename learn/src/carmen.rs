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
//! * **Angles.** `FLASER` carries none: 180/181 beams start at -pi/2 with a step of pi/180,
//!   360/361 beams with pi/360; other counts spread over pi.
//!
//! A malformed line is a bad record naming the message and field
//! (`log:12: field 'FLASER.ranges[17]': expected a number, found "abc"`); the caller may skip
//! it and go on.

use crate::input::{Line, LineReader, DEFAULT_MAX_LINE};
use crate::trace::{FieldError, TraceError};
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

/// Counts of the quirks met, for the summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CarmenStats {
    pub scans: u64,
    pub odom_lines: u64,
    pub echoed_odom_skipped: u64,
    pub backward_scan_times: u64,
    pub ignored_lines: u64,
}

/// A scan read but not yet emitted: its motion is known only when the next scan arrives.
struct PendingScan {
    line: u64,
    t: f64,
    pose: Pose,
    scan: Scan,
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
    /// The pose of the last non-echo `ODOM` since the pending scan.
    odom_since_scan: Option<Pose>,
    first_time: Option<f64>,
    pending: Option<PendingScan>,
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
        let mut fields = text.split_ascii_whitespace();
        let Some(message) = fields.next() else {
            return;
        };
        let fields: Fields = Fields::new(message, fields);
        let result = match message {
            "FLASER" => self.parse_flaser(&fields).map(Some),
            "ROBOTLASER1" => self.parse_robotlaser(&fields).map(Some),
            "ODOM" => self.parse_odom(&fields).map(|()| None),
            "PARAM" => {
                if fields.get(0) == Some("robot_front_laser_max") {
                    if let Ok(v) = fields.number(1, "value") {
                        self.front_laser_max = (v.is_finite() && v > 0.0).then_some(v);
                    }
                }
                Ok(None)
            }
            _ if message.starts_with('#') => Ok(None),
            _ => {
                self.stats.ignored_lines += 1;
                Ok(None)
            }
        };
        match result {
            Ok(Some((t, pose, scan))) => self.push_scan(t, pose, scan),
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

    fn parse_odom(&mut self, f: &Fields) -> Result<(), FieldError> {
        let pose = Pose {
            x: f.finite(0, "x")?,
            y: f.finite(1, "y")?,
            theta: f.finite(2, "theta")?,
        };
        self.stats.odom_lines += 1;
        // The echo repeats the scan's pose; a log without echoes keeps its first ODOM.
        let repeats_scan = self.pending.as_ref().is_some_and(|scan| {
            (scan.pose.x - pose.x).abs() < 1e-9
                && (scan.pose.y - pose.y).abs() < 1e-9
                && (scan.pose.theta - pose.theta).abs() < 1e-9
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
        let resolution = f.finite(3, "angular_resolution")?;
        let range_max = f.finite(4, "maximum_range")?;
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

    fn push_scan(&mut self, raw_time: f64, pose: Pose, scan: Scan) {
        self.stats.scans += 1;
        self.after_scan = true;
        let first = *self.first_time.get_or_insert(raw_time);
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

    fn read(log: &str) -> Vec<Result<(u64, RawRecord), String>> {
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
