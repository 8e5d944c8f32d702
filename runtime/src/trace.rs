//! Record types of the two trace formats (JSON Lines, one record per tick).
//!
//! * A **raw trace** ([`RawRecord`]) holds what the robot sensed: pose, odometry, one laser scan,
//!   the sonar ring, the goal, and the demonstrator's action when known.
//! * A **high-level trace** ([`TraceRecord`]) holds the abstracted [`State`] and the action label.
//!
//! Readers and writers (which do I/O and report bad records by line and field) live in
//! `trp-learn`; these are only the shapes, shared by the simulator, the learners and the CLI.

use crate::{Action, Point, Pose, Scan, State};
use alloc::vec::Vec;
use serde::{Deserialize, Serialize};

/// Odometry: forward speed `v` (m/s) and turn rate `w` (rad/s, positive to the left).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Odom {
    pub v: f64,
    pub w: f64,
}

/// One tick of a raw trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RawRecord {
    /// Seconds since the start of the trace.
    pub t: f64,
    pub pose: Pose,
    pub odom: Odom,
    pub scan: Scan,
    /// Sonar ranges in metres, or `None` when the robot has no sonar ring.
    pub sonar: Option<Vec<f64>>,
    pub goal: Option<Point>,
    /// The action the demonstrator chose, when it is known.
    pub action: Option<Action>,
}

/// One tick of a high-level trace: the state and the action taken in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceRecord {
    pub t: f64,
    pub state: State,
    pub action: Action,
}
