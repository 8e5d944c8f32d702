//! examples/learned/ is reproducible: `examples/learned/regenerate.sh wander` (record the
//! cautious teacher on the training worlds, abstract, learn, all seeded) run here with this
//! build's `trp` writes the committed examples/learned/wander.trp byte for byte.

use crate::support::root;
use std::process::Command;

#[test]
fn regenerating_wander_gives_the_committed_bytes() {
    let out = tempfile::tempdir().unwrap();
    let run = Command::new("bash")
        .arg(root().join("examples/learned/regenerate.sh"))
        .arg("wander")
        .env("TRP", env!("CARGO_BIN_EXE_trp"))
        .env("OUT", out.path())
        .current_dir(root())
        .output()
        .expect("run bash");
    assert!(
        run.status.success(),
        "regenerate.sh failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let got = std::fs::read_to_string(out.path().join("wander.trp")).unwrap();
    let committed = std::fs::read_to_string(root().join("examples/learned/wander.trp")).unwrap();
    assert_eq!(
        got, committed,
        "examples/learned/wander.trp is stale: rerun examples/learned/regenerate.sh"
    );
}

#[test]
fn an_unknown_section_is_refused_by_name() {
    let run = Command::new("bash")
        .arg(root().join("examples/learned/regenerate.sh"))
        .arg("nosuch")
        .env("TRP", env!("CARGO_BIN_EXE_trp"))
        .env("OUT", std::env::temp_dir())
        .current_dir(root())
        .output()
        .expect("run bash");
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no section `nosuch`"));
}
