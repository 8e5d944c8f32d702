//! The wander teacher: drive forward while the corridor ahead is clear, otherwise turn on the
//! spot towards the more open side until it is clear again (with a little hysteresis, as a
//! person keeps turning a moment longer). Now and then, in open space, it turns aside for a
//! moment out of curiosity, so its traces cover more than straight lines.

use super::{decision, front_gap, openness, Human, Teacher};
use crate::sim::Sim;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use trp_runtime::{Action, Controller, Decision, State};

/// How much room a wandering person leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WanderStyle {
    /// Turns 0.8 m before an obstacle and keeps 0.15 m beside the robot clear.
    Cautious,
    /// Turns 0.35 m before an obstacle and keeps 0.05 m beside the robot clear.
    Daring,
}

impl WanderStyle {
    pub fn name(self) -> &'static str {
        match self {
            WanderStyle::Cautious => "cautious",
            WanderStyle::Daring => "daring",
        }
    }

    pub fn from_name(name: &str) -> Option<WanderStyle> {
        [WanderStyle::Cautious, WanderStyle::Daring]
            .into_iter()
            .find(|s| s.name() == name)
    }

    /// (distance ahead, side margin), metres.
    fn clearances(self) -> (f64, f64) {
        match self {
            WanderStyle::Cautious => (0.8, 0.15),
            WanderStyle::Daring => (0.35, 0.05),
        }
    }
}

pub struct Wander {
    human: Human,
    style: WanderStyle,
    /// The turn under way and, for a curious turn, the ticks left.
    turning: Option<(Action, u32)>,
    decided: Action,
}

impl Wander {
    pub fn new(style: WanderStyle, rng: ChaCha8Rng) -> Wander {
        Wander {
            human: Human::new(rng),
            style,
            turning: None,
            decided: Action::Stop,
        }
    }

    /// The wander decision for the current scan (shared with orient, which wanders to a
    /// safe zone first).
    pub fn decide(&mut self, sim: &Sim) -> Action {
        let scan = sim.scan();
        let (ahead, side) = self.style.clearances();
        let gap = front_gap(scan, side);
        let limit = self.human.about(ahead);
        match self.turning {
            // Blocked-turns continue until there is a margin beyond the threshold.
            Some((turn, 0)) if gap < limit + 0.15 => return turn,
            Some((turn, left)) if left > 0 && gap >= limit => {
                self.turning = Some((turn, left - 1));
                return turn;
            }
            _ => self.turning = None,
        }
        if gap < limit {
            let left = openness(scan, 0.2, std::f64::consts::FRAC_PI_2);
            let right = openness(scan, -std::f64::consts::FRAC_PI_2, -0.2);
            let turn = if left >= right {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            self.turning = Some((turn, 0));
            return turn;
        }
        if gap > 2.0 && self.human.rng.gen_bool(0.02) {
            let turn = if self.human.rng.gen_bool(0.5) {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            let ticks = self.human.rng.gen_range(4..15);
            self.turning = Some((turn, ticks));
            return turn;
        }
        Action::GoFwd
    }
}

impl Teacher for Wander {
    fn observe(&mut self, sim: &Sim) {
        self.decided = self.decide(sim);
    }
}

impl Controller for Wander {
    fn tick(&mut self, _state: &State) -> Decision {
        let branch = match self.decided {
            Action::GoFwd => 0,
            Action::TurnLeft => 1,
            _ => 2,
        };
        decision(self.human.act(self.decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        "wander"
    }

    fn reset(&mut self) {
        self.human.reset();
        self.turning = None;
    }
}
