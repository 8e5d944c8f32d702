//! Helpers shared by the simulator's integration tests.

#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::episode::{self, Driver, RunOptions, Summary};
use trp_sim::{rng, Perception, Sim, World};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn world(name: &str) -> Arc<World> {
    let path = root().join("examples/worlds").join(name);
    Arc::new(World::load(&path).unwrap_or_else(|e| panic!("{e}")))
}

/// The real maps folder, or `None` (with a message) outside CI when it is missing.
pub fn real_maps() -> Option<PathBuf> {
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/data"));
    if dir.is_dir() {
        return Some(dir.join("maps"));
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("real data missing at {} (CI=true)", dir.display());
    }
    eprintln!("skipping: real data missing at {}", dir.display());
    None
}

/// The training worlds for `skill`, from the manifest.
pub fn training_worlds(skill: Skill) -> Vec<String> {
    let text = std::fs::read_to_string(root().join("examples/worlds/manifest.json")).unwrap();
    let manifest: serde_json::Value = serde_json::from_str(&text).unwrap();
    manifest["worlds"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| {
            w["split"] == "train"
                && w["skills"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|s| s == skill.name())
        })
        .map(|w| w["file"].as_str().unwrap().to_string())
        .collect()
}

/// Run one demonstration episode without writing a trace.
pub fn demonstrate(
    world: &Arc<World>,
    skill: Skill,
    style: WanderStyle,
    seed: u64,
    episode: u64,
) -> Summary {
    let mut rng = rng::episode_rng(seed, episode);
    let (start, goal) =
        episode::setup(world, skill, None, None, &mut rng).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Sim::new(Arc::clone(world), start, goal, &mut rng);
    let mut teacher = demonstrator(skill, style, rng::split(&mut rng));
    let options = RunOptions {
        skill,
        max_ticks: skill.default_ticks(),
        stop_on_collision: false,
    };
    episode::run(
        &mut sim,
        &mut Driver::Teacher(teacher.as_mut()),
        &mut Perception::without_landmarks(),
        &options,
        episode,
        |_| Ok(()),
    )
    .unwrap()
}
