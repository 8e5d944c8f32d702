//! The language server in a real editor: headless Neovim (its built-in LSP client, configured
//! by `editors/neovim/trp.lua`) opens an example, receives the diagnostics of a broken edit,
//! hovers a built-in and formats the file (`editors/neovim/e2e.lua` drives it). Fails under
//! `CI=true` when `nvim` is missing (`.ci/run` installs it); skips visibly outside CI.

use crate::support::root;
use std::process::Command;

#[test]
fn neovim_diagnostics_hover_and_format() {
    if Command::new("nvim").arg("--version").output().is_err() {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("nvim is missing (CI=true): .ci/run installs it with apt-get");
        }
        eprintln!("skipping: nvim is not installed (apt-get install neovim)");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    for f in ["wander.trp", "orient.trp", "goto.trp"] {
        std::fs::copy(root().join("examples/nav").join(f), dir.path().join(f)).expect("copy");
    }
    let out = dir.path().join("result.txt");
    let status = Command::new("nvim")
        .args(["--headless", "-n", "-i", "NONE", "-u"])
        .arg(root().join("editors/neovim/e2e.lua"))
        .env("TRP_BIN", env!("CARGO_BIN_EXE_trp"))
        .env("TRP_EDITORS", root().join("editors"))
        .env("TRP_FILE", dir.path().join("wander.trp"))
        .env("TRP_OUT", &out)
        // No user configuration, plugins or state.
        .env("XDG_CONFIG_HOME", dir.path().join("config"))
        .env("XDG_DATA_HOME", dir.path().join("data"))
        .env("XDG_STATE_HOME", dir.path().join("state"))
        .current_dir(dir.path())
        .status()
        .expect("run nvim");
    let result = std::fs::read_to_string(&out).unwrap_or_default();
    assert!(status.success(), "nvim failed ({status}):\n{result}");
    let lines: Vec<&str> = result.lines().collect();
    assert!(!lines.iter().any(|l| l.starts_with("error")), "{result}");
    assert_eq!(lines.first(), Some(&"filetype trp"), "{result}");
    assert!(
        lines.contains(&"diagnostic E0102 line 20: unknown predicate `clsest_obst`"),
        "{result}"
    );
    assert!(lines.contains(&"diagnostics cleared"), "{result}");
    assert!(
        lines.contains(
            &"hover: extern pred closest_obst(+S: State, -L: Landmark, -D: Meters, -A: Radians)"
        ),
        "{result}"
    );
    assert!(
        lines.contains(&"hover: The nearest landmark, its distance and bearing; fails when the state has none."),
        "{result}"
    );
    assert!(lines.contains(&"formatted: canonical"), "{result}");
}
