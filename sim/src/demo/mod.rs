//! The demonstrators: scripted teachers that drive the way a person would for each skill of
//! the paper, so the learners have traces to clone.
//!
//! A demonstrator is a [`Controller`] (it answers one action per tick from the [`State`]) that
//! also sees the simulator's ground truth through the [`Teacher`] API before each tick: the
//! scan, the pose, the leader, the map for route planning. Learners read only the traces it
//! leaves, never this code. Each acts with a person's imperfection ([`Human`]): it reacts a few
//! ticks late and its thresholds wobble from decision to decision.

mod follow;
pub(crate) mod goto;
mod leave_trap;
mod orient;
mod perceiving;
mod wander;

pub use follow::Follow;
pub use goto::Goto;
pub use leave_trap::LeaveTrap;
pub use orient::Orient;
pub use perceiving::{Perceiving, Script};
pub use wander::{front_zone_truth, turn, FrontZone, Wander, WanderStyle, OBSTACLE, OBSTACLE_FREE};

use crate::rng::gaussian;
use crate::robot::RADIUS;
use crate::sim::Sim;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use trp_runtime::{Action, Controller, Decision, Firing, Scan};

/// The skills of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Skill {
    Wander,
    Orient,
    LeaveTrap,
    Follow,
    Goto,
}

impl Skill {
    pub const ALL: [Skill; 5] = [
        Skill::Wander,
        Skill::Orient,
        Skill::LeaveTrap,
        Skill::Follow,
        Skill::Goto,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Skill::Wander => "wander",
            Skill::Orient => "orient",
            Skill::LeaveTrap => "leave_trap",
            Skill::Follow => "follow",
            Skill::Goto => "goto",
        }
    }

    pub fn from_name(name: &str) -> Option<Skill> {
        Skill::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// Ground truth for a demonstrator, given before each tick.
pub trait Teacher {
    fn observe(&mut self, sim: &Sim);
}

/// A controller that is also taught by the simulator.
pub trait Demonstrator: Controller + Teacher {}
impl<T: Controller + Teacher> Demonstrator for T {}

/// Build the demonstrator of `skill`; `rng` draws its personality (reaction delay, noise).
pub fn demonstrator(skill: Skill, style: WanderStyle, rng: ChaCha8Rng) -> Box<dyn Demonstrator> {
    match skill {
        Skill::Wander => Box::new(Wander::new(style, rng)),
        Skill::Orient => Box::new(Orient::teacher(rng)),
        Skill::LeaveTrap => Box::new(LeaveTrap::teacher(rng)),
        Skill::Follow => Box::new(Follow::teacher(rng)),
        Skill::Goto => Box::new(Goto::new(rng)),
    }
}

/// A person's imperfection: the action decided now is carried out `delay` ticks later, and
/// thresholds are perturbed by a few percent at each decision.
pub struct Human {
    pub rng: ChaCha8Rng,
    queue: VecDeque<Action>,
    delay: usize,
    wobble: f64,
}

impl Human {
    /// Reaction delay of 1 to 3 ticks (0.1-0.3 s) and 5% threshold noise.
    pub fn new(mut rng: ChaCha8Rng) -> Human {
        let delay = rng.gen_range(1..=3);
        Human {
            rng,
            queue: VecDeque::new(),
            delay,
            wobble: 0.05,
        }
    }

    /// A person concentrating on a fine manoeuvre (squaring up in a dead end, keeping a
    /// leader dead ahead): reacts within a tick. With the usual delay of up to 3 ticks a turn
    /// on the spot overshoots by up to 0.18 rad, more than such a manoeuvre's tolerance, and
    /// the person would swing to and fro for ever.
    pub fn attentive(rng: ChaCha8Rng) -> Human {
        Human {
            delay: 1,
            ..Human::new(rng)
        }
    }

    /// `value` perturbed by the person's threshold noise.
    pub fn about(&mut self, value: f64) -> f64 {
        value * (1.0 + self.wobble * gaussian(&mut self.rng))
    }

    /// Queue the decided action and return the one carried out this tick.
    pub fn act(&mut self, decided: Action) -> Action {
        self.queue.push_back(decided);
        if self.queue.len() > self.delay {
            self.queue.pop_front().unwrap_or(Action::Stop)
        } else {
            Action::Stop
        }
    }

    pub fn reset(&mut self) {
        self.queue.clear();
    }
}

/// The decision a demonstrator returns: one "rule" per branch of its script, for `trp tick`-like
/// explanations of recorded demonstrations.
pub(crate) fn decision(action: Action, branch: u32) -> Decision {
    Decision {
        action,
        chain: vec![Firing {
            trp: 0,
            rule: branch,
        }],
        no_rule: false,
    }
}

/// The nearest obstacle in the corridor the robot sweeps driving forward (its width plus
/// `side_margin` each side), as distance from the robot's front; `INFINITY` when clear.
pub fn front_gap(scan: &Scan, side_margin: f64) -> f64 {
    let half = RADIUS + side_margin;
    let mut best = f64::INFINITY;
    for (i, &r) in scan.ranges.iter().enumerate() {
        if !scan.is_valid(i) {
            continue;
        }
        let a = scan.angle(i);
        let (x, y) = (r * a.cos(), r * a.sin());
        if x > 0.0 && y.abs() < half {
            // How far the robot's front can advance before its disc meets this point.
            let reach = x - (RADIUS * RADIUS - y.abs().min(RADIUS).powi(2)).sqrt();
            best = best.min(reach.max(0.0));
        }
    }
    best
}

/// The mean range over the beams whose bearing lies in `[lo, hi]` radians (no-return beams
/// count as the maximum range): how open that side is.
pub fn openness(scan: &Scan, lo: f64, hi: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, &r) in scan.ranges.iter().enumerate() {
        let a = scan.angle(i);
        if a >= lo && a <= hi {
            sum += if scan.is_valid(i) { r } else { scan.range_max };
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// The shortest valid range in `[lo, hi]` radians; `range_max` when none.
pub fn nearest(scan: &Scan, lo: f64, hi: f64) -> f64 {
    let mut best = scan.range_max;
    for (i, &r) in scan.ranges.iter().enumerate() {
        let a = scan.angle(i);
        if a >= lo && a <= hi && scan.is_valid(i) {
            best = best.min(r);
        }
    }
    best
}
