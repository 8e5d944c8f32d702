//! The paper's high-level state (Sec. V) and the primitive actions.
//!
//! Units are SI throughout: metres and radians. Angles relative to the robot are 0 straight
//! ahead and positive to the left (counter-clockwise), as in ROS.

use alloc::vec::Vec;
use serde::{Deserialize, Serialize};

/// A point in the world frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

/// A robot pose in the world frame: position in metres, heading `theta` in radians.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// The type `T` of a natural landmark (Sec. IV), and the two kinds trp adds to the paper's
/// four: `obstacle` (a cluster of returns that no other landmark represents, so that nothing
/// the laser sees is invisible to the program) and `moving` (a cluster seen to move between
/// scans, by [`crate::tracker`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LandmarkKind {
    /// A discontinuity whose nearer side is on the left.
    Left,
    /// A discontinuity whose nearer side is on the right.
    Right,
    /// Where two fitted walls meet.
    Corner,
    /// A fitted line segment.
    Wall,
    /// The nearest point of a cluster of returns not already represented by another landmark
    /// (not in the paper); `attr` is the cluster's extent.
    Obstacle,
    /// The nearest point of a cluster seen to move (not in the paper); `attr` is its extent.
    Moving,
}

impl LandmarkKind {
    pub const ALL: [LandmarkKind; 6] = [
        Self::Left,
        Self::Right,
        Self::Corner,
        Self::Wall,
        Self::Obstacle,
        Self::Moving,
    ];

    /// The name used in `.trp` source and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
            Self::Corner => "corner",
            Self::Wall => "wall",
            Self::Obstacle => "obstacle",
            Self::Moving => "moving",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// A natural landmark, the paper's `landmark(D, θ, A, T)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Landmark {
    /// Distance from the robot, metres.
    pub dist: f64,
    /// Bearing from the robot, radians, 0 ahead, positive to the left.
    pub angle: f64,
    /// Depth (discontinuities), length (walls) or extent (obstacles and moving landmarks: the
    /// distance between the first and last points of the cluster), metres; 0 for corners.
    pub attr: f64,
    pub kind: LandmarkKind,
}

/// The high-level state of the robot at one tick, the paper's
/// `[robot(X,Y,Theta), rear(n), goal(X,Y), landmark(...), ...]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    pub robot: Pose,
    /// An obstacle close behind the robot (the rear sonar ring).
    pub rear: bool,
    pub goal: Option<Point>,
    pub landmarks: Vec<Landmark>,
}

/// A primitive action. `Nil` is the answer of a TRP whose goal holds.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    GoFwd,
    GoBackward,
    TurnLeft,
    TurnRight,
    #[default]
    Stop,
    Nil,
}

impl Action {
    pub const ALL: [Action; 6] = [
        Self::GoFwd,
        Self::GoBackward,
        Self::TurnLeft,
        Self::TurnRight,
        Self::Stop,
        Self::Nil,
    ];

    /// The name used in `.trp` source and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::GoFwd => "go_fwd",
            Self::GoBackward => "go_backward",
            Self::TurnLeft => "turn_left",
            Self::TurnRight => "turn_right",
            Self::Stop => "stop",
            Self::Nil => "nil",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
}

impl core::fmt::Display for Action {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::fmt::Display for LandmarkKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_json_matches_the_documented_format() {
        let json = r#"{"robot":{"x":1.0,"y":2.0,"theta":0.5},"rear":false,"goal":null,
            "landmarks":[{"dist":1.19,"angle":-0.465,"attr":3.98,"kind":"right"}]}"#;
        let state: State = serde_json::from_str(json).unwrap();
        assert_eq!(state.landmarks[0].kind, LandmarkKind::Right);
        assert_eq!(state.goal, None);
        let back: State = serde_json::from_str(&serde_json::to_string(&state).unwrap()).unwrap();
        assert_eq!(back, state);
    }

    #[test]
    fn action_names_round_trip() {
        for a in Action::ALL {
            assert_eq!(Action::from_name(a.name()), Some(a));
            assert_eq!(
                serde_json::to_string(&a).unwrap(),
                format!("\"{}\"", a.name())
            );
        }
    }
}
