//! The leave_trap teacher: in a narrow dead end there is no room to drive round, so back out
//! the way the robot came, squaring up with the dead end on the spot whenever it has turned
//! off its axis (backing skewed, it would scrape a side wall), and once out where there is
//! room, turn towards the more open side and drive off (the paper's Sec. V: "go backward and
//! turn according to the available space and leave the trap").
//!
//! It decides from the perceived [`State`] alone, so that a learner given the same state can
//! imitate it. The skew is read off the dead end's end wall: facing into the trap, the end
//! wall's nearest point lies straight ahead when the robot is square with it, and at the
//! bearing `-skew` when it is turned `skew` off (left positive).

use super::perceiving::{Perceiving, Script};
use super::Human;
use rand_chacha::ChaCha8Rng;
use trp_runtime::nav::closest_obst;
use trp_runtime::{Action, LandmarkKind, State};

/// A wall whose nearest point lies within this bearing of straight ahead is the end wall the
/// robot faces, radians.
pub const AHEAD: f64 = 0.5;
/// The end wall's bearing beyond which it squares up before backing on, radians (backing
/// 2 m this far off the axis drifts 0.14 m sideways, about the room either side; a finer
/// tolerance would make it swing to and fro, a turn on the spot moving 0.06 rad a tick).
pub const SQUARE_UP: f64 = 0.07;
/// The room (nearest landmark, metres) below which the robot backs rather than turns.
pub const NARROW: f64 = 0.6;

/// The leave_trap script, run by its teacher ([`LeaveTrap::teacher`]).
pub enum LeaveTrap {}

impl LeaveTrap {
    /// The leave_trap teacher; `rng` draws its personality.
    pub fn teacher(rng: ChaCha8Rng) -> Perceiving<LeaveTrap> {
        Perceiving::new(Human::attentive(rng))
    }
}

impl Script for LeaveTrap {
    const NAME: &'static str = "leave_trap";

    /// The action decided on `state` and the branch of the script that chose it (0 squaring
    /// up, 1 backing, 2 turning to leave, 3 leaving).
    fn decide(human: &mut Human, state: &State) -> (Action, u32) {
        let end_wall = state
            .landmarks
            .iter()
            .filter(|l| l.kind == LandmarkKind::Wall && l.angle.abs() <= AHEAD)
            .min_by(|a, b| a.dist.total_cmp(&b.dist));
        let square = human.about(SQUARE_UP);
        let closest = closest_obst(state);
        let narrow = closest.is_some_and(|(_, d, _)| d <= human.about(NARROW));
        match end_wall {
            Some(w) if narrow && w.angle > square => (Action::TurnLeft, 0),
            Some(w) if narrow && w.angle < -square => (Action::TurnRight, 0),
            _ if narrow && !state.rear => (Action::GoBackward, 1),
            // Room to turn: turn away from the nearest obstacle until it is beside or behind.
            Some(_) => match closest {
                Some((_, _, a)) if a < 0.0 => (Action::TurnLeft, 2),
                _ => (Action::TurnRight, 2),
            },
            None => (Action::GoFwd, 3),
        }
    }
}
