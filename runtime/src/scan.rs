//! One raw laser scan, as a planar laser driver reports it (ROS `LaserScan`, CARMEN `FLASER`).

use alloc::vec::Vec;
use serde::{Deserialize, Serialize};

/// Ranges in metres at bearings `angle_min + i * angle_increment` (radians, 0 ahead, positive
/// to the left). A reading outside `[range_min, range_max)`, or one that is not finite, is
/// invalid (no return).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Scan {
    pub angle_min: f64,
    pub angle_increment: f64,
    pub range_min: f64,
    pub range_max: f64,
    pub ranges: Vec<f64>,
}

impl Scan {
    /// The bearing of beam `i`, radians.
    pub fn angle(&self, i: usize) -> f64 {
        self.angle_min + i as f64 * self.angle_increment
    }

    /// Whether beam `i` holds a usable return.
    pub fn is_valid(&self, i: usize) -> bool {
        self.ranges
            .get(i)
            .is_some_and(|&r| r.is_finite() && r >= self.range_min && r < self.range_max)
    }
}
