//! From the simulator's sensors to the paper's high-level [`State`]: the pose from ground truth
//! (standing in for localisation), `rear` from the sonar ring, the goal, and the natural
//! landmarks extracted from the simulated scan by the same code that reads real logs
//! ([`Tracker`], which also marks the clusters seen to move, comparing each scan with the one
//! half a second before it at the poses they were taken from).

use crate::sim::Sim;
use trp_runtime::landmarks::LandmarkParams;
use trp_runtime::tracker::Tracker;
use trp_runtime::State;

/// Builds one [`State`] per tick, reusing its buffers.
#[derive(Default)]
pub struct Perception {
    pub params: LandmarkParams,
    tracker: Tracker,
    /// The tick of the last state built, to forget the scans of an earlier episode.
    last_tick: Option<u64>,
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
            // A new episode (its clock starts again) must not be compared with the last one.
            let tick = sim.tick();
            if self.last_tick.is_some_and(|last| tick <= last) {
                self.tracker.reset();
            }
            self.last_tick = Some(tick);
            self.tracker.perceive(
                sim.time(),
                sim.pose(),
                sim.scan(),
                &self.params,
                &mut landmarks,
            );
        }
        State {
            robot: sim.pose(),
            rear: sim.rear(),
            goal: sim.target(),
            landmarks,
        }
    }
}
