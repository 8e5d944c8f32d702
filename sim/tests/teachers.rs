//! The demonstrators are good teachers: on the training worlds wander collides in fewer than
//! 2% of episodes and goto reaches its goal in at least 95% (the acceptance figures);
//! the other skills succeed most of the time. Rates are printed for the report.

mod common;

use common::{demonstrate, training_worlds, world};
use trp_sim::demo::{Skill, WanderStyle};

fn rate(skill: Skill, style: WanderStyle, per_world: u64) -> (usize, usize, usize) {
    let (mut n, mut ok, mut collided) = (0, 0, 0);
    for name in training_worlds(skill) {
        let w = world(&name);
        for e in 0..per_world {
            let s = demonstrate(&w, skill, style, 42, e);
            n += 1;
            ok += usize::from(s.success);
            collided += usize::from(s.collisions > 0);
            if !s.success {
                eprintln!("{} {name} episode {e}: {:?} after {} ticks, {} collisions, start {:?} goal {:?} end {:?}", skill.name(), s.outcome, s.ticks, s.collisions, s.start, s.goal, s.end);
            }
        }
    }
    eprintln!(
        "{} ({}): {ok}/{n} succeeded, {collided}/{n} collided",
        skill.name(),
        style.name()
    );
    (n, ok, collided)
}

#[test]
fn wander_rarely_collides() {
    for style in [WanderStyle::Cautious, WanderStyle::Daring] {
        let (n, _, collided) = rate(Skill::Wander, style, 20);
        assert!(
            (collided as f64) < 0.02 * n as f64,
            "{style:?}: {collided}/{n} collided"
        );
    }
}

#[test]
fn goto_reaches_the_goal() {
    let (n, ok, _) = rate(Skill::Goto, WanderStyle::Cautious, 20);
    assert!(ok as f64 >= 0.95 * n as f64, "{ok}/{n} reached the goal");
}

#[test]
fn orient_faces_the_goal() {
    let (n, ok, _) = rate(Skill::Orient, WanderStyle::Cautious, 20);
    assert!(ok as f64 >= 0.9 * n as f64, "{ok}/{n} oriented");
}

#[test]
fn leave_trap_gets_out() {
    let (n, ok, _) = rate(Skill::LeaveTrap, WanderStyle::Cautious, 30);
    assert!(ok as f64 >= 0.9 * n as f64, "{ok}/{n} left the trap");
}

#[test]
fn follow_keeps_up_with_the_leader() {
    // Every episode starts the same way behind the leader (only the teacher's wobble differs),
    // and the teacher runs its own perception, slow in a debug build: a few per world.
    let (n, ok, _) = rate(Skill::Follow, WanderStyle::Cautious, 6);
    assert!(ok as f64 >= 0.9 * n as f64, "{ok}/{n} followed");
}
