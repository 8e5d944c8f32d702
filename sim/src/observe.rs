//! From the simulator's sensors to the paper's high-level [`State`]: the pose from ground truth
//! (standing in for localisation), `rear` from the sonar ring, the goal, and the natural
//! landmarks extracted from the simulated scan by the same code that reads real logs.

use crate::sim::Sim;
use trp_runtime::landmarks::{extract_into, LandmarkParams, Scratch};
use trp_runtime::State;

/// Builds one [`State`] per tick, reusing its buffers.
#[derive(Default)]
pub struct Perception {
    pub params: LandmarkParams,
    scratch: Scratch,
    /// Demonstrators read ground truth, not landmarks: skip extraction for them.
    pub landmarks: bool,
}

impl Perception {
    /// Perception with landmark extraction (what a TRP sees).
    pub fn with_landmarks() -> Perception {
        Perception {
            landmarks: true,
            ..Perception::default()
        }
    }

    /// Perception without landmarks (pose, rear, goal only).
    pub fn without_landmarks() -> Perception {
        Perception::default()
    }

    pub fn state(&mut self, sim: &Sim) -> State {
        let mut landmarks = Vec::new();
        if self.landmarks {
            extract_into(sim.scan(), &self.params, &mut self.scratch, &mut landmarks);
        }
        State {
            robot: sim.pose(),
            rear: sim.rear(),
            goal: sim.goal(),
            landmarks,
        }
    }
}
