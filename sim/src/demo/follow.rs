//! The follow teacher: keep the leader ahead, turning towards it when it drifts aside, driving
//! on while it is farther than a comfortable distance and waiting when it is close.

use super::{decision, front_gap, Human, Teacher};
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use trp_runtime::nav::normalize_angle;
use trp_runtime::{Action, Controller, Decision, State};

/// The follower drives on while the leader is farther than this, metres (centre to centre).
pub const KEEP: f64 = 1.3;
/// Bearing error that makes the follower turn, radians.
pub const AIM: f64 = 0.3;

pub struct Follow {
    human: Human,
    decided: Action,
    turning: bool,
}

impl Follow {
    pub fn new(rng: ChaCha8Rng) -> Follow {
        Follow {
            human: Human::new(rng),
            decided: Action::Stop,
            turning: false,
        }
    }
}

impl Teacher for Follow {
    fn observe(&mut self, sim: &Sim) {
        let Some(leader) = sim.leader() else {
            self.decided = Action::Stop;
            return;
        };
        let p = sim.pose();
        let d = (leader.pos.x - p.x).hypot(leader.pos.y - p.y);
        let err = normalize_angle((leader.pos.y - p.y).atan2(leader.pos.x - p.x) - p.theta);
        // Turn when clearly off, and keep turning until nearly straight on.
        let aim = if self.turning {
            0.1
        } else {
            self.human.about(AIM)
        };
        self.turning = err.abs() > aim;
        self.decided = if self.turning {
            if err > 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            }
        } else if d > self.human.about(KEEP) && front_gap(sim.scan(), 0.0) > 0.3 {
            Action::GoFwd
        } else {
            Action::Stop
        };
    }
}

impl Controller for Follow {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.decided {
            Action::GoFwd => 0,
            Action::Stop => 2,
            _ => 1,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "follow"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.turning = false;
    }
}
