//! CARMEN log lines as a stream of scans, for a controller: each `FLASER` or `ROBOTLASER1`
//! line is a scan to decide at once; `PARAM robot_front_laser_max` sets the no-return range of
//! `FLASER`; every other message (`ODOM`, `NEFF`, comments, ...) is ignored.
//!
//! The geometry and the checks are those of `trp abstract`'s reader (`trp_learn::carmen`),
//! which `tests/standalone.rs` of native-controller holds this one to, scan by scan: `FLASER`
//! beams start at -pi/2, 180/181 beams a degree apart, 360/361 half a degree, other counts
//! spread over pi; readings below 0.02 m are discarded; no-return range from `PARAM`, else
//! 50 m. Times are the IPC timestamps relative to the first scan, and a scan whose time is not
//! after the previous one's keeps the previous time. What differs is what needs the next
//! scan, which a controller cannot wait for: the motion labels (not needed to decide), and an
//! absurd forward jump of the clock (more than [`MAX_FORWARD_JUMP`]), which holds the time
//! until a second scan confirms the new clock instead of being judged by the scan after it.

use crate::{LineError, ScanRecord};
use std::f64::consts::PI;
use trp_runtime::{Pose, Scan};

/// Readings below this are discarded, metres (as `trp abstract`).
pub const RANGE_MIN: f64 = 0.02;
/// The no-return range of `FLASER` scans without a `PARAM robot_front_laser_max`.
pub const FLASER_RANGE_MAX: f64 = 50.0;
/// A scan more than this many seconds after the previous one waits for a second to confirm
/// the new clock.
pub const MAX_FORWARD_JUMP: f64 = 600.0;
/// A scan more than this many seconds before the previous one starts a new clock (continuing
/// from the previous time).
pub const MAX_BACKWARD_JUMP: f64 = 10.0;

/// The state carried from line to line.
#[derive(Debug, Clone, Default)]
pub struct Stream {
    front_laser_max: Option<f64>,
    /// The raw time that is t = 0.
    first: Option<f64>,
    /// The previous scan's time.
    last_t: Option<f64>,
    /// The raw time of a scan that jumped far forward, until the next one decides.
    suspect: Option<f64>,
}

impl Stream {
    /// One line: a scan, `None` for a line that holds none, or why the line is bad.
    pub fn line(&mut self, text: &str) -> Result<Option<ScanRecord>, LineError> {
        if text.trim_start().starts_with('#') {
            return Ok(None);
        }
        if let Some((at, c)) = text
            .char_indices()
            .find(|&(_, c)| c.is_whitespace() && !c.is_ascii())
        {
            return Err(LineError {
                field: None,
                message: format!(
                    "a non-ASCII space (U+{:04X}) at byte {} separates fields; CARMEN fields \
                     are separated by ASCII spaces or tabs",
                    u32::from(c),
                    at + 1
                ),
            });
        }
        let mut items = text.split_ascii_whitespace();
        let Some(message) = items.next() else {
            return Ok(None);
        };
        let f = Fields {
            message,
            items: items.collect(),
        };
        let (raw_time, pose, scan) = match message {
            "FLASER" => self.flaser(&f)?,
            "ROBOTLASER1" => robotlaser(&f)?,
            "PARAM" => {
                self.param(&f)?;
                return Ok(None);
            }
            _ => return Ok(None),
        };
        let t = self.time(raw_time);
        Ok(Some(ScanRecord {
            t,
            pose,
            scan,
            sonar: None,
            goal: None,
        }))
    }

    fn time(&mut self, raw: f64) -> f64 {
        let first = *self.first.get_or_insert(raw);
        let Some(prev) = self.last_t else {
            self.last_t = Some(0.0);
            return 0.0;
        };
        let mut t = raw - first;
        if let Some(s) = self.suspect.take() {
            let dt = raw - s;
            if (-MAX_BACKWARD_JUMP..=MAX_FORWARD_JUMP).contains(&dt) {
                // Two scans agree on the new clock: carry on from the previous time.
                self.first = Some(raw - (prev + dt.max(0.0)));
                t = prev + dt.max(0.0);
            }
        }
        if t - prev > MAX_FORWARD_JUMP {
            self.suspect = Some(raw);
            t = prev;
        } else if t < prev - MAX_BACKWARD_JUMP {
            self.first = Some(raw - prev);
            t = prev;
        } else if t - prev <= 1e-6 {
            t = prev;
        }
        self.last_t = Some(t);
        t
    }

    /// `PARAM name value ...`: only `robot_front_laser_max` is used.
    fn param(&mut self, f: &Fields) -> Result<(), LineError> {
        let name = "robot_front_laser_max";
        if f.get(0) != Some(name) {
            return Ok(());
        }
        let field = format!("PARAM.{name}");
        let text = f
            .get(1)
            .ok_or_else(|| LineError::new(&field, "missing (the line ends early)"))?;
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v > RANGE_MIN => {
                self.front_laser_max = Some(v);
                Ok(())
            }
            _ => Err(LineError::new(
                field,
                format!(
                    "expected the no-return range of FLASER scans, a number of metres above \
                     {RANGE_MIN}, found {text:?}; FLASER scans keep a range_max of {} m",
                    self.front_laser_max.unwrap_or(FLASER_RANGE_MAX)
                ),
            )),
        }
    }

    /// `FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_time host logger_time`
    fn flaser(&self, f: &Fields) -> Result<(f64, Pose, Scan), LineError> {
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
        let scan = Scan {
            angle_min: -PI / 2.0,
            angle_increment: step,
            range_min: RANGE_MIN,
            range_max: self.front_laser_max.unwrap_or(FLASER_RANGE_MAX),
            ranges,
        };
        Ok((t, pose, scan))
    }
}

/// `ROBOTLASER1 type start fov res max_range accuracy remission_mode n r1..rn m e1..em
/// laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fsd ssd turn_axis
/// ipc_time host logger_time`
fn robotlaser(f: &Fields) -> Result<(f64, Pose, Scan), LineError> {
    let start = f.finite(1, "start_angle")?;
    let fov = f.finite(2, "fov")?;
    let resolution = f.finite(3, "angular_resolution")?;
    let range_max = f.finite(4, "maximum_range")?;
    if range_max <= RANGE_MIN {
        return Err(LineError::new(
            f.field("maximum_range"),
            format!("expected the no-return range, a number of metres above {RANGE_MIN}"),
        ));
    }
    let turn = 2.0 * PI + 1e-9;
    if !(fov > 0.0 && fov <= turn) {
        return Err(LineError::new(
            f.field("fov"),
            "expected a field of view above 0 and at most 2π rad",
        ));
    }
    if !(resolution > 0.0 && resolution <= fov) || start.abs() > turn {
        let name = if start.abs() > turn {
            "start_angle"
        } else {
            "angular_resolution"
        };
        return Err(LineError::new(
            f.field(name),
            "expected an angle in radians (a step above 0 and at most the field of view; a \
             start within a turn)",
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
        range_min: RANGE_MIN,
        range_max,
        ranges,
    };
    Ok((t, pose, scan))
}

/// The fields of one message after its name, with errors naming `MESSAGE.field`.
struct Fields<'a> {
    message: &'a str,
    items: Vec<&'a str>,
}

impl Fields<'_> {
    fn get(&self, i: usize) -> Option<&str> {
        self.items.get(i).copied()
    }

    fn field(&self, name: &str) -> String {
        format!("{}.{name}", self.message)
    }

    /// A number; `nan` and `inf` are accepted (an invalid reading, not a bad line).
    fn number(&self, i: usize, name: &str) -> Result<f64, LineError> {
        let text = self
            .get(i)
            .ok_or_else(|| LineError::new(self.field(name), "missing (the line ends early)"))?;
        text.parse::<f64>().map_err(|_| {
            let shown: String = text.chars().take(40).collect();
            LineError::new(
                self.field(name),
                format!("expected a number, found {shown:?}"),
            )
        })
    }

    fn finite(&self, i: usize, name: &str) -> Result<f64, LineError> {
        let v = self.number(i, name)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(LineError::new(
                self.field(name),
                format!("expected a finite number, found {v}"),
            ))
        }
    }

    fn count(&self, i: usize, name: &str) -> Result<usize, LineError> {
        let text = self
            .get(i)
            .ok_or_else(|| LineError::new(self.field(name), "missing (the line ends early)"))?;
        let n = text.parse::<usize>().map_err(|_| {
            LineError::new(
                self.field(name),
                format!("expected a count, found {text:?}"),
            )
        })?;
        // No laser has more beams; a larger count is a damaged line (and keeps the index
        // arithmetic far from overflow).
        if n > 100_000 {
            return Err(LineError::new(
                self.field(name),
                format!("{n} is not a plausible number of readings"),
            ));
        }
        Ok(n)
    }

    fn expect_len(&self, want: usize, n: usize, count_name: &str) -> Result<(), LineError> {
        if self.items.len() == want {
            return Ok(());
        }
        Err(LineError::new(
            self.field(count_name),
            format!(
                "says {n} readings, so the line should have {want} fields after {}, but it has {}",
                self.message,
                self.items.len()
            ),
        ))
    }

    fn pose(&self, at: usize) -> Result<Pose, LineError> {
        Ok(Pose {
            x: self.finite(at, "x")?,
            y: self.finite(at + 1, "y")?,
            theta: self.finite(at + 2, "theta")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_relative_and_never_go_back() {
        let mut s = Stream::default();
        let ts: Vec<f64> = [100.0, 100.5, 100.4, 101.0, 1e308, 101.5, 50.0, 50.5]
            .iter()
            .map(|&raw| s.time(raw))
            .collect();
        // 100.4 keeps 0.5; 1e308 holds the clock and 101.5 (agreeing with the old clock)
        // goes on; 50.0 is a new clock that continues from the previous time.
        assert_eq!(ts, [0.0, 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 2.0]);
        let mut s = Stream::default();
        let ts: Vec<f64> = [0.0, 1.0, 5000.0, 5001.0]
            .iter()
            .map(|&r| s.time(r))
            .collect();
        // A jump the next scan confirms: held once, then carried on from there.
        assert_eq!(ts, [0.0, 1.0, 1.0, 2.0]);
    }
}
