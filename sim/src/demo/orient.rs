//! The orient teacher: in a safe orientation zone turn on the spot to face the goal, then stop;
//! otherwise wander until in one (the paper's Fig. 1: orient uses wander as an action).
//!
//! It decides from the perceived [`State`] alone, the landmarks and the goal's bearing a
//! program sees (its own copy of the perception), so that a learner given the same state can
//! imitate it: the zone is safe when no landmark is within [`SAFE_ROOM`] and none within
//! [`SAFE_LINE`] lies on the goal's side of the view (no wall between the robot and the goal);
//! its wandering is the paper's wander rule over the same landmarks (forward while the front
//! zone, [`FRONT_ZONE`], is free).

use super::perceiving::{Perceiving, Script};
use super::Human;
use rand_chacha::ChaCha8Rng;
use trp_runtime::nav::{closest_obst, goal_angle};
use trp_runtime::{Action, State};

/// How far towards the goal's side the view must be clear of landmarks for the zone to be
/// safe, metres.
pub const SAFE_LINE: f64 = 0.9;
/// Room around the robot for the zone to be safe: no landmark nearer, metres. Turning to the
/// goal as soon as the front zone is free, a robot that has just turned away from an obstacle
/// turns back to it and wanders at once again, for ever.
pub const SAFE_ROOM: f64 = 0.8;
/// The front zone is free when no landmark is nearer than this, metres (the paper's learned
/// front_zone concept).
pub const FRONT_ZONE: f64 = 0.49;
/// Wandering, an obstacle at a bearing below this (on the right) makes it turn left, radians
/// (the paper's learned wander).
pub const WANDER_RIGHT: f64 = -1.51;
/// The heading error a person accepts as "facing the goal", radians (about 6 deg).
pub const FACING: f64 = 0.1;

/// The orient script, run by its teacher ([`Orient::teacher`]).
pub enum Orient {}

impl Orient {
    /// The orient teacher; `rng` draws its personality.
    pub fn teacher(rng: ChaCha8Rng) -> Perceiving<Orient> {
        Perceiving::new(Human::new(rng))
    }
}

impl Script for Orient {
    const NAME: &'static str = "orient";

    /// The action decided on `state` and the branch of the script that chose it (0 facing
    /// the goal, 1 turning to it, 2 wandering).
    fn decide(human: &mut Human, state: &State) -> (Action, u32) {
        let Some(g) = goal_angle(state) else {
            return (Action::Stop, 0);
        };
        if g.abs() <= human.about(FACING) {
            return (Action::Stop, 0);
        }
        let closest = closest_obst(state);
        let free = closest.is_none_or(|(_, d, _)| d > human.about(FRONT_ZONE));
        let roomy = closest.is_none_or(|(_, d, _)| d > human.about(SAFE_ROOM));
        let line = human.about(SAFE_LINE);
        let goal_side_clear = !state
            .landmarks
            .iter()
            .any(|l| l.dist <= line && (l.angle >= 0.0) == (g > 0.0));
        if roomy && goal_side_clear {
            let turn = if g > 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            return (turn, 1);
        }
        let wander = match closest {
            _ if free => Action::GoFwd,
            Some((_, _, a)) if a <= WANDER_RIGHT => Action::TurnLeft,
            _ => Action::TurnRight,
        };
        (wander, 2)
    }
}
