//! The leave_trap teacher: in a narrow dead end, back out while both sides are close (or the
//! way ahead is blocked), squaring up with the dead end's axis on the spot whenever it has
//! drifted off it (it knows the trap's direction from the world), then turn towards the more
//! open side until the way ahead is clear, then drive out.

use super::{decision, front_gap, nearest, openness, Human, Teacher};
use crate::geometry::pt;
use crate::robot::RADIUS;
use crate::sim::Sim;
use crate::world_file::RegionKind;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_2;
use trp_runtime::nav::normalize_angle;
use trp_runtime::{Action, Controller, Decision, State};

/// Side room (metres from the robot's centre, each side) below which a place is too narrow to
/// turn comfortably.
pub const NARROW: f64 = 0.75;
/// The clear run ahead that ends the turn, metres.
pub const CLEAR_AHEAD: f64 = 1.2;
/// Heading error from the dead end's axis that makes it square up before backing on, radians.
pub const SQUARE_UP: f64 = 0.05;
/// Ticks to wait after each squaring-up nudge (longer than the longest reaction delay).
pub const SETTLE_TICKS: u32 = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Backing,
    Turning(Action),
    Leaving,
}

pub struct LeaveTrap {
    human: Human,
    phase: Phase,
    /// Ticks left to wait after a squaring-up nudge.
    settle: u32,
    decided: Action,
}

impl LeaveTrap {
    pub fn new(rng: ChaCha8Rng) -> LeaveTrap {
        LeaveTrap {
            human: Human::new(rng),
            phase: Phase::Backing,
            settle: 0,
            decided: Action::Stop,
        }
    }
}

impl Teacher for LeaveTrap {
    fn observe(&mut self, sim: &Sim) {
        let scan = sim.scan();
        let left = nearest(scan, FRAC_PI_2 - 0.35, FRAC_PI_2);
        let right = nearest(scan, -FRAC_PI_2, -FRAC_PI_2 + 0.35);
        let narrow = self.human.about(NARROW);
        let gap = front_gap(scan, 0.1);
        if self.phase == Phase::Backing {
            let cramped = left < narrow && right < narrow;
            if !(cramped || gap < 0.3) || sim.rear() {
                let l = openness(scan, 0.3, FRAC_PI_2);
                let r = openness(scan, -FRAC_PI_2, -0.3);
                self.phase = Phase::Turning(if l >= r {
                    Action::TurnLeft
                } else {
                    Action::TurnRight
                });
            }
        }
        let p = sim.pose();
        let axis = sim
            .world()
            .regions_of(RegionKind::Trap)
            .find(|r| r.area.distance_to(pt(p.x, p.y)) < 0.6)
            .and_then(|r| r.heading);
        let off_axis = axis.map_or(0.0, |h| normalize_angle(h - p.theta));
        if let Phase::Turning(_) = self.phase {
            // Done turning when the way ahead is clear and it no longer faces into the trap.
            let facing_out = axis.is_none() || off_axis.abs() > FRAC_PI_2;
            if facing_out && gap >= self.human.about(CLEAR_AHEAD) {
                self.phase = Phase::Leaving;
            }
        }
        if self.phase == Phase::Leaving && gap < RADIUS {
            self.phase = Phase::Turning(Action::TurnLeft);
        }
        // Squaring up is done a nudge at a time, waiting to see each nudge's effect (a person
        // reacts late; turning on and on would overshoot).
        let settling = self.settle > 0;
        self.settle = self.settle.saturating_sub(1);
        self.decided = match self.phase {
            Phase::Backing if settling => Action::Stop,
            Phase::Backing if off_axis.abs() > SQUARE_UP => {
                self.settle = SETTLE_TICKS;
                if off_axis > 0.0 {
                    Action::TurnLeft
                } else {
                    Action::TurnRight
                }
            }
            Phase::Backing => Action::GoBackward,
            Phase::Turning(turn) => turn,
            Phase::Leaving => Action::GoFwd,
        };
    }
}

impl Controller for LeaveTrap {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.phase {
            Phase::Backing => 0,
            Phase::Turning(_) => 1,
            Phase::Leaving => 2,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "leave_trap"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.phase = Phase::Backing;
        self.settle = 0;
    }
}
