//! The orient teacher: in a safe zone (room around the robot and a clear line towards the
//! goal) turn on the spot to face the goal, then stop; otherwise wander until in one.

use super::{decision, Human, Teacher, Wander, WanderStyle};
use crate::geometry::pt;
use crate::sim::Sim;
use rand_chacha::ChaCha8Rng;
use trp_runtime::nav::normalize_angle;
use trp_runtime::{Action, Controller, Decision, State};

/// How far along the line to the goal must be clear for the zone to be safe, metres.
pub const SAFE_LINE: f64 = 1.5;
/// Room around the robot for the zone to be safe, metres from its centre.
pub const SAFE_ROOM: f64 = 0.5;
/// Seconds of wandering after which the zone may be smaller ([`RELAXED_ROOM`],
/// [`RELAXED_LINE`]).
pub const PATIENT_S: f64 = 20.0;
/// The smaller zone's room, metres from the robot's centre.
pub const RELAXED_ROOM: f64 = 0.38;
/// The smaller zone's clear line towards the goal, metres.
pub const RELAXED_LINE: f64 = 0.8;
/// The heading error a person accepts as "facing the goal", radians (about 6 deg).
pub const FACING: f64 = 0.1;

pub struct Orient {
    human: Human,
    wander: Wander,
    decided: Action,
}

impl Orient {
    pub fn new(mut rng: ChaCha8Rng) -> Orient {
        let wander_rng = crate::rng::split(&mut rng);
        Orient {
            human: Human::new(rng),
            wander: Wander::new(WanderStyle::Cautious, wander_rng),
            decided: Action::Stop,
        }
    }
}

/// Whether the robot stands where turning to the goal makes sense.
pub fn in_safe_zone(sim: &Sim) -> bool {
    let Some(goal) = sim.goal() else { return false };
    let p = sim.pose();
    let here = pt(p.x, p.y);
    let to_goal = (goal.x - p.x).hypot(goal.y - p.y);
    if to_goal < 1e-9 {
        return true;
    }
    let dir = pt((goal.x - p.x) / to_goal, (goal.y - p.y) / to_goal);
    // Wandering long without finding such a zone (narrow aisles), a person settles for less:
    // room to turn with a margin and a short clear line.
    let (room, line) = if sim.time() > PATIENT_S {
        (RELAXED_ROOM, RELAXED_LINE)
    } else {
        (SAFE_ROOM, SAFE_LINE)
    };
    let need = line.min(to_goal);
    sim.world().clearance(here, room) >= room && sim.cast(here, dir, need) >= need
}

impl Teacher for Orient {
    fn observe(&mut self, sim: &Sim) {
        let Some(goal) = sim.goal() else {
            self.decided = Action::Stop;
            return;
        };
        let p = sim.pose();
        let err = normalize_angle((goal.y - p.y).atan2(goal.x - p.x) - p.theta);
        self.decided = if !in_safe_zone(sim) {
            self.wander.decide(sim)
        } else if err.abs() <= self.human.about(FACING) {
            Action::Stop
        } else if err > 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        };
    }
}

impl Controller for Orient {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.decided {
            Action::Stop => 0,
            Action::TurnLeft | Action::TurnRight => 1,
            _ => 2,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "orient"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.wander.reset();
    }
}
