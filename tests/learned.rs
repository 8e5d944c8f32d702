//! examples/learned/ is reproducible: sections of `examples/learned/regenerate.sh` (record
//! the teachers on the training worlds, label, abstract, learn, all seeded) run here with this
//! build's `trp` write the committed files byte for byte. The front_zone and wander sections
//! run (the concept learned from ground-truth labels, then wander over it); the daring ones
//! are the same script with the other style and are left to the full regeneration. Of the
//! skills, leave_trap and follow (the shortest demonstrations) run; orient is the same steps
//! on another teacher and other worlds.

use crate::support::root;
use std::process::Command;

/// Run `sections` of regenerate.sh into a temporary folder and compare each of `files` with
/// the committed one.
fn regenerate_and_compare(sections: &[&str], files: &[&str]) {
    let out = tempfile::tempdir().unwrap();
    let run = Command::new("bash")
        .arg(root().join("examples/learned/regenerate.sh"))
        .args(sections)
        .env("TRP", env!("CARGO_BIN_EXE_trp"))
        .env("OUT", out.path())
        .current_dir(root())
        .output()
        .expect("run bash");
    assert!(
        run.status.success(),
        "regenerate.sh {sections:?} failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for file in files {
        let got = std::fs::read_to_string(out.path().join(file)).unwrap();
        let committed =
            std::fs::read_to_string(root().join("examples/learned").join(file)).unwrap();
        assert_eq!(
            got, committed,
            "examples/learned/{file} is stale: rerun examples/learned/regenerate.sh"
        );
    }
}

#[test]
fn regenerating_front_zone_and_wander_gives_the_committed_bytes() {
    regenerate_and_compare(&["front_zone", "wander"], &["front_zone.trp", "wander.trp"]);
}

#[test]
fn wander_without_its_front_zone_is_refused_by_name() {
    let out = tempfile::tempdir().unwrap();
    let run = Command::new("bash")
        .arg(root().join("examples/learned/regenerate.sh"))
        .arg("wander")
        .env("TRP", env!("CARGO_BIN_EXE_trp"))
        .env("OUT", out.path())
        .current_dir(root())
        .output()
        .expect("run bash");
    assert_eq!(run.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("front_zone.trp is missing"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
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

/// Issue 12's check on the learned pair: the wanders learned from the cautious and from the
/// daring teacher differ, in structure and in behaviour on a recorded test-world trace (the
/// cautious teacher in office, which neither was learned in).
#[test]
fn cautious_and_daring_wanders_differ_in_structure_and_behaviour() {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "wander.trp",
        "wander_daring.trp",
        "front_zone.trp",
        "front_zone_daring.trp",
    ] {
        std::fs::copy(root().join("examples/learned").join(f), dir.path().join(f)).unwrap();
    }
    let trp = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_trp"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run trp")
    };
    let world = root().join("examples/worlds/office.yaml");
    let world = world.to_str().unwrap();
    let rec = trp(&[
        "record",
        "--world",
        world,
        "--demo",
        "wander",
        "--episodes",
        "1",
        "--seed",
        "7",
        "-o",
        "raw",
    ]);
    assert!(
        rec.status.success(),
        "{}",
        String::from_utf8_lossy(&rec.stderr)
    );
    let abs = trp(&["abstract", "raw/episode-000.jsonl", "-o", "office.jsonl"]);
    assert!(
        abs.status.success(),
        "{}",
        String::from_utf8_lossy(&abs.stderr)
    );
    let diff = trp(&[
        "diff",
        "wander.trp",
        "wander_daring.trp",
        "--states",
        "office.jsonl",
    ]);
    assert_eq!(diff.status.code(), Some(1), "the two wanders differ");
    insta::assert_snapshot!(
        "cautious_against_daring_wander",
        String::from_utf8_lossy(&diff.stdout)
    );
    let zones = trp(&["diff", "front_zone.trp", "front_zone_daring.trp"]);
    assert_eq!(zones.status.code(), Some(1), "the two front zones differ");
    insta::assert_snapshot!(
        "cautious_against_daring_front_zone",
        String::from_utf8_lossy(&zones.stdout)
    );
}

#[test]
fn regenerating_leave_trap_gives_the_committed_bytes() {
    regenerate_and_compare(&["leave_trap"], &["leave_trap.trp"]);
}

/// Follow too: a merge once left the committed follow.trp as `go_fwd.` while the script wrote
/// four rules, and nothing compared them.
#[test]
fn regenerating_follow_gives_the_committed_bytes() {
    regenerate_and_compare(&["follow"], &["follow.trp"]);
}
