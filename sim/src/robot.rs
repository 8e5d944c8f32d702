//! The robot model: a differential-drive disc (a PeopleBot's footprint) whose primitive actions
//! are fixed wheel velocities, integrated at the simulator's 10 Hz tick.

use trp_runtime::Action;

/// Seconds per tick (10 Hz, like the paper's laser).
pub const TICK: f64 = 0.1;
/// Radius of the robot's disc, metres (0.5 m across).
pub const RADIUS: f64 = 0.25;
/// go_fwd speed, m/s (the paper labels >= 0.3 m/s as moving).
pub const FORWARD_SPEED: f64 = 0.4;
/// go_backward speed, m/s: slower would be safer, but the paper's odometry labelling calls
/// anything under 0.3 m/s `stop`, and a reversing demonstration must be labelled as one.
pub const BACKWARD_SPEED: f64 = 0.3;
/// turn_left / turn_right rate, rad/s (34 deg/s; the paper labels >= 5 deg/s as turning).
pub const TURN_RATE: f64 = 0.6;
/// The longest translation checked for collision in one piece: a fifth of the radius, so the
/// robot can never pass through anything thinner than that.
pub const MAX_SUBSTEP: f64 = RADIUS / 5.0;

/// Forward speed (m/s) and turn rate (rad/s, positive left) of a primitive action. Turns are
/// on the spot; `stop` and `nil` stand still.
pub fn velocity(action: Action) -> (f64, f64) {
    match action {
        Action::GoFwd => (FORWARD_SPEED, 0.0),
        Action::GoBackward => (-BACKWARD_SPEED, 0.0),
        Action::TurnLeft => (0.0, TURN_RATE),
        Action::TurnRight => (0.0, -TURN_RATE),
        Action::Stop | Action::Nil => (0.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_clear_the_papers_labelling_thresholds() {
        assert!(velocity(Action::GoFwd).0 >= 0.3);
        assert!(velocity(Action::GoBackward).0 <= -0.3);
        assert!(velocity(Action::TurnLeft).1 >= 5f64.to_radians());
        assert!(velocity(Action::TurnRight).1 <= -5f64.to_radians());
        assert_eq!(velocity(Action::Nil), (0.0, 0.0));
    }
}
