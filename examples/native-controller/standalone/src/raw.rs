//! One line of a raw trace (JSON) into a scan record, checked as `trp abstract` checks it
//! (`trp_learn::trace`): `null` is a reading with no return; the pose, time and scan
//! geometry must be finite numbers, `range_max` above `range_min`, bearings within a turn.
//! `tests/standalone.rs` of native-controller holds the two readers to the same answers.

use crate::{LineError, ScanRecord};
use serde::Deserialize;
use trp_runtime::{Point, Pose, Scan};

/// Bearings are radians; past a full turn either way a number is no angle.
const MAX_ANGLE: f64 = 2.0 * std::f64::consts::PI;

#[derive(Deserialize)]
struct Wire {
    t: f64,
    pose: Pose,
    /// Required in a raw record and checked; the controller does not use it.
    odom: OdomWire,
    scan: ScanWire,
    #[serde(default)]
    sonar: Option<Vec<Option<f64>>>,
    #[serde(default)]
    goal: Option<Point>,
}

#[derive(Deserialize)]
struct OdomWire {
    v: f64,
    w: f64,
}

#[derive(Deserialize)]
struct ScanWire {
    angle_min: f64,
    angle_increment: f64,
    range_min: f64,
    range_max: f64,
    ranges: Vec<Option<f64>>,
}

fn finite(field: &str, v: f64) -> Result<(), LineError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(LineError::new(field, "expected a finite number"))
    }
}

pub fn parse(line: &str) -> Result<ScanRecord, LineError> {
    let mut de = serde_json::Deserializer::from_str(line);
    let w: Wire = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let text = inner.to_string();
        let text = text.split(" at line ").next().unwrap_or(&text).to_string();
        LineError {
            field: (path != "." && !path.is_empty()).then_some(path),
            message: format!("{text} (column {})", inner.column()),
        }
    })?;
    finite("t", w.t)?;
    finite("pose.x", w.pose.x)?;
    finite("pose.y", w.pose.y)?;
    finite("pose.theta", w.pose.theta)?;
    finite("odom.v", w.odom.v)?;
    finite("odom.w", w.odom.w)?;
    let s = &w.scan;
    finite("scan.angle_min", s.angle_min)?;
    finite("scan.angle_increment", s.angle_increment)?;
    finite("scan.range_min", s.range_min)?;
    finite("scan.range_max", s.range_max)?;
    if s.range_max <= s.range_min {
        return Err(LineError::new(
            "scan.range_max",
            format!(
                "must be greater than scan.range_min ({} <= {})",
                s.range_max, s.range_min
            ),
        ));
    }
    if s.angle_min.abs() > MAX_ANGLE {
        return Err(LineError::new(
            "scan.angle_min",
            "not a bearing in radians (at most a full turn either way)",
        ));
    }
    let beams = s.ranges.len();
    if beams >= 2 && s.angle_increment == 0.0 {
        return Err(LineError::new(
            "scan.angle_increment",
            format!("is 0: all {beams} beams would point the same way"),
        ));
    }
    let span = s.angle_increment.abs() * beams.saturating_sub(1) as f64;
    if s.angle_increment.abs() > MAX_ANGLE || span > MAX_ANGLE + 1e-6 {
        return Err(LineError::new(
            "scan.angle_increment",
            format!("{beams} beams would span more than a full turn"),
        ));
    }
    if let Some(g) = &w.goal {
        finite("goal.x", g.x)?;
        finite("goal.y", g.y)?;
    }
    let no_return = |r: Option<f64>| r.unwrap_or(f64::NAN);
    let ScanWire {
        angle_min,
        angle_increment,
        range_min,
        range_max,
        ranges,
    } = w.scan;
    Ok(ScanRecord {
        t: w.t,
        pose: w.pose,
        scan: Scan {
            angle_min,
            angle_increment,
            range_min,
            range_max,
            ranges: ranges.into_iter().map(no_return).collect(),
        },
        sonar: w.sonar.map(|r| r.into_iter().map(no_return).collect()),
        goal: w.goal,
    })
}
