//! The example programs of examples/nav compiled to Rust by this crate's build script, and an
//! episode runner shared by the binary and the tests.
//!
//! Each module is the backend's output for one program (`include!` of `$OUT_DIR/NAME.rs`):
//! `goto::Native::new("goto")` is a [`trp_runtime::Controller`] that decides without an
//! interpreter.

use std::path::Path;
use std::sync::Arc;
use trp_runtime::trace::RawRecord;
use trp_runtime::Controller;
use trp_sim::episode::{self, Driver, RunOptions, Summary};
use trp_sim::{rng, Perception, Sim, Skill, World};

/// examples/nav/goto.trp (with wander and orient below it).
pub mod goto {
    include!(concat!(env!("OUT_DIR"), "/goto.rs"));
}
/// examples/nav/wander.trp.
pub mod wander {
    include!(concat!(env!("OUT_DIR"), "/wander.rs"));
}
/// examples/nav/orient.trp.
pub mod orient {
    include!(concat!(env!("OUT_DIR"), "/orient.rs"));
}
/// examples/nav/follow.trp.
pub mod follow {
    include!(concat!(env!("OUT_DIR"), "/follow.rs"));
}
/// examples/nav/leave_trap.trp.
pub mod leave_trap {
    include!(concat!(env!("OUT_DIR"), "/leave_trap.rs"));
}
/// tests/hostile.trp: identifiers and comments that look like Rust.
pub mod hostile {
    include!(concat!(env!("OUT_DIR"), "/hostile.rs"));
}

/// One episode as `trp sim` runs it: the world, the episode seed, the task, the tick limit.
pub struct Episode<'a> {
    pub world: &'a Path,
    pub seed: u64,
    pub task: Skill,
    pub ticks: Option<u64>,
}

/// Run `controller` through one episode; the summary and every raw record (the state sensed
/// and the action taken), exactly as `trp sim --trace` writes them.
pub fn run(
    e: &Episode<'_>,
    controller: &mut dyn Controller,
) -> anyhow::Result<(Summary, Vec<RawRecord>)> {
    let world = Arc::new(World::load(e.world)?);
    let mut rng = rng::episode_rng(e.seed, 0);
    let (start, goal) = episode::setup(&world, e.task, None, None, &mut rng)?;
    let mut sim = Sim::new(Arc::clone(&world), start, goal, &mut rng);
    let options = RunOptions {
        skill: e.task,
        max_ticks: e.ticks.unwrap_or(e.task.default_ticks()),
        stop_on_collision: false,
    };
    let mut perception = Perception::with_landmarks();
    let mut records = Vec::new();
    let summary = episode::run(
        &mut sim,
        &mut Driver::Program(controller),
        &mut perception,
        &options,
        0,
        |r| {
            records.push(r.clone());
            Ok(())
        },
    )?;
    Ok((summary, records))
}
