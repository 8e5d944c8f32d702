//! A teacher that decides from what a program would perceive: its own copy of the
//! perception, read each tick in [`Teacher::observe`], handed to a [`Script`]. Orient,
//! leave_trap and follow are such teachers; a learner given the same state can imitate them.

use super::{decision, Human, Teacher};
use crate::observe::Perception;
use crate::sim::Sim;
use std::marker::PhantomData;
use trp_runtime::{Action, Controller, Decision, State};

/// What a perceiving teacher decides, from the perceived state alone.
pub trait Script {
    /// The skill's name, as the teacher's decisions give it for `trp_name`.
    const NAME: &'static str;
    /// The action decided on `state` and the branch of the script that chose it; `human`
    /// perturbs the script's thresholds.
    fn decide(human: &mut Human, state: &State) -> (Action, u32);
}

/// The teacher that runs script `S` on what a program would see, with a person's
/// imperfection ([`Human`]).
pub struct Perceiving<S> {
    human: Human,
    /// What a program would see this tick (the teachers' own copy of the perception).
    perception: Perception,
    seen: State,
    script: PhantomData<S>,
}

impl<S: Script> Perceiving<S> {
    pub fn new(human: Human) -> Perceiving<S> {
        Perceiving {
            human,
            perception: Perception::with_landmarks(),
            seen: State::default(),
            script: PhantomData,
        }
    }
}

impl<S: Script> Teacher for Perceiving<S> {
    fn observe(&mut self, sim: &Sim) {
        self.seen = self.perception.state(sim);
    }
}

impl<S: Script> Controller for Perceiving<S> {
    /// Decides on what the teacher perceived in [`Teacher::observe`] (the same landmarks as
    /// the state a program is given; the driver's state may lack them).
    fn tick(&mut self, _state: &State) -> Decision {
        let (decided, branch) = S::decide(&mut self.human, &self.seen);
        decision(self.human.act(decided), branch)
    }

    fn trp_name(&self, _trp: u32) -> &str {
        S::NAME
    }

    fn reset(&mut self) {
        self.human.reset();
        self.perception = Perception::with_landmarks();
    }
}
