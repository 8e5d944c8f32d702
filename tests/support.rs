//! Helpers shared by the end-to-end tests.

#![allow(dead_code)]

use std::path::PathBuf;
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
