//! Helpers shared by the end-to-end tests.

#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("cli/ has a parent")
        .to_path_buf()
}

/// Run the `trp` binary with `args` from the repository root.
pub fn trp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run trp")
}

/// The real data directory (`TRP_REAL_DATA` or `../shared/data`), or `None` with a message when
/// it is missing outside CI. With `CI=true` a missing directory fails the calling test.
pub fn real_data() -> Option<PathBuf> {
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/data"));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("real data missing at {} (CI=true)", dir.display());
    }
    eprintln!("skipping: real data missing at {}", dir.display());
    None
}

/// A high-level trace of `n` states labelled "free: go_fwd; obstacle (closest within 0.49 m)
/// and bearing <= -0.35 rad: turn_left; otherwise turn_right", 5% of labels redrawn; with
/// `rear`, an obstacle behind in about 20% of states. Seeded: the same file every run.
pub fn write_wander_trace(path: &Path, n: usize, seed: u64, rear: bool) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let actions = ["go_fwd", "turn_left", "turn_right"];
    let mut out = String::new();
    for i in 0..n {
        let d: f64 = rng.gen_range(0.1..1.0);
        let a: f64 = rng.gen_range(-1.5..1.5);
        let mut label = if d > 0.49 {
            "go_fwd"
        } else if a <= -0.35 {
            "turn_left"
        } else {
            "turn_right"
        };
        if rng.gen_bool(0.05) {
            label = actions[rng.gen_range(0..3)];
        }
        let behind = rear && rng.gen_bool(0.2);
        // Round to keep the file small and its text stable.
        let (d, a) = ((d * 1e4).round() / 1e4, (a * 1e4).round() / 1e4);
        writeln!(
            out,
            r#"{{"t":{t},"state":{{"robot":{{"x":0.0,"y":0.0,"theta":0.0}},"rear":{behind},"goal":null,"landmarks":[{{"dist":{d},"angle":{a},"attr":1.0,"kind":"wall"}}]}},"action":"{label}"}}"#,
            t = i as f64 / 10.0
        )
        .unwrap();
    }
    std::fs::write(path, out).unwrap();
}
