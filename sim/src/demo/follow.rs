//! The follow teacher: keep the leader ahead and a comfortable distance away. It turns
//! towards the leader when it is off to one side, drives on while the leader is farther than
//! [`KEEP`], and waits when it is near, or when nothing moving is in sight.
//!
//! It decides from the perceived [`State`] alone (the nearest landmark seen to move,
//! `closest_moving`, is the leader), so that a learner given the same state can imitate it.
//! Steering for the leader itself, a few tenths of a second behind it, takes the follower
//! through the doors the leader walked through: the leader's routes run straight through each
//! door, and behind it the follower is on its line by the time it gets there.

use super::perceiving::{Perceiving, Script};
use super::Human;
use rand_chacha::ChaCha8Rng;
use trp_runtime::nav::closest_moving;
use trp_runtime::{Action, State};

/// The follower drives on while the leader's nearest point is farther than this, metres
/// (about 1 m centre to centre).
pub const KEEP: f64 = 0.8;
/// Bearing of the leader beyond which the follower turns towards it, radians (about 9 deg:
/// a metre behind the leader that is 0.15 m off its line, which a 1 m door leaves).
pub const AIM: f64 = 0.15;

/// The follow script, run by its teacher ([`Follow::teacher`]).
pub enum Follow {}

impl Follow {
    /// The follow teacher; `rng` draws its personality.
    pub fn teacher(rng: ChaCha8Rng) -> Perceiving<Follow> {
        Perceiving::new(Human::attentive(rng))
    }
}

impl Script for Follow {
    const NAME: &'static str = "follow";

    /// The action decided on `state` and the branch of the script that chose it (0 driving
    /// on, 1 turning to the leader, 2 waiting).
    fn decide(human: &mut Human, state: &State) -> (Action, u32) {
        let Some((_, d, a)) = closest_moving(state) else {
            return (Action::Stop, 2);
        };
        let aim = human.about(AIM);
        if a > aim {
            (Action::TurnLeft, 1)
        } else if a < -aim {
            (Action::TurnRight, 1)
        } else if d > human.about(KEEP) {
            (Action::GoFwd, 0)
        } else {
            (Action::Stop, 2)
        }
    }
}
