//! map_server semantics on small maps written by the test: thresholds, negate, unknown cells,
//! row order, and clear errors for broken YAML or images.

use std::path::PathBuf;
use trp_sim::geometry::pt;
use trp_sim::{SimError, World};

/// A fresh folder under the system temp dir for one test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("trp-sim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 3 x 2 binary PGM, top row first.
fn pgm(pixels: [u8; 6]) -> Vec<u8> {
    let mut bytes = b"P5\n3 2\n255\n".to_vec();
    bytes.extend_from_slice(&pixels);
    bytes
}

fn yaml(image: &str, extra: &str) -> String {
    format!("image: {image}\nresolution: 1.0\norigin: [10.0, 20.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}")
}

#[test]
fn thresholds_negate_and_row_order_follow_map_server() {
    let dir = folder("semantics");
    // Top row: 255 free, 206 (p = 0.192, just under free_thresh: free), 0 wall;
    // bottom row: 180 (p = 0.29, between the thresholds: unknown), 255, 255.
    std::fs::write(dir.join("m.pgm"), pgm([255, 206, 0, 180, 255, 255])).unwrap();
    std::fs::write(dir.join("m.yaml"), yaml("m.pgm", "")).unwrap();
    let w = World::load(&dir.join("m.yaml")).unwrap();
    let g = w.grid.as_ref().unwrap();
    // Row 0 of the grid is the image's bottom row.
    assert!(g.blocked_cell(0, 0), "180 is p = 0.29, unknown: blocked");
    assert!(!g.blocked_cell(1, 0) && !g.blocked_cell(2, 0));
    assert!(!g.blocked_cell(0, 1));
    assert!(
        !g.blocked_cell(1, 1),
        "206 is p = 0.192, under free_thresh 0.196"
    );
    assert!(g.blocked_cell(2, 1));
    // The origin is the lower-left corner of the image, in metres.
    assert!(!g.blocked_at(pt(11.5, 20.5)));
    assert!(g.blocked_at(pt(12.5, 21.5)));
    assert!(g.blocked_at(pt(9.5, 20.5)), "outside the image is blocked");

    std::fs::write(dir.join("n.yaml"), yaml("m.pgm", "negate: 1\n")).unwrap();
    let n = World::load(&dir.join("n.yaml")).unwrap();
    let g = n.grid.as_ref().unwrap();
    assert!(g.blocked_cell(0, 1), "negated: 255 is occupied");
    assert!(!g.blocked_cell(2, 1), "negated: 0 is free");
}

#[test]
fn broken_maps_are_errors_that_name_the_file_and_field() {
    let dir = folder("broken");
    std::fs::write(dir.join("m.pgm"), pgm([255; 6])).unwrap();
    std::fs::write(dir.join("junk.pgm"), b"not an image").unwrap();
    let cases = [
        (
            "a.yaml",
            yaml("m.pgm", "").replace("resolution: 1.0", "resolution: -1"),
            "resolution",
        ),
        (
            "b.yaml",
            yaml("m.pgm", "").replace("origin: [10.0, 20.0, 0.0]", "origin: [1, 2]"),
            "origin",
        ),
        (
            "c.yaml",
            yaml("m.pgm", "").replace("origin: [10.0, 20.0, 0.0]", "origin: [1, 2, 0.5]"),
            "origin",
        ),
        (
            "d.yaml",
            yaml("m.pgm", "").replace("free_thresh: 0.196", "free_thresh: 0.9"),
            "free_thresh",
        ),
        ("e.yaml", yaml("m.pgm", "mode: scale\n"), "mode"),
        (
            "f.yaml",
            yaml("m.pgm", "").replace("resolution: 1.0", "resolution: fine"),
            "resolution",
        ),
    ];
    for (name, text, field) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        let err = World::load(&dir.join(name)).unwrap_err();
        let shown = err.to_string();
        assert!(
            shown.contains(name) && shown.contains(field),
            "{name}: {shown}"
        );
    }
    std::fs::write(dir.join("g.yaml"), yaml("missing.pgm", "")).unwrap();
    assert!(
        matches!(World::load(&dir.join("g.yaml")), Err(SimError::Io { path, .. }) if path.ends_with("missing.pgm"))
    );
    std::fs::write(dir.join("h.yaml"), yaml("junk.pgm", "")).unwrap();
    let err = World::load(&dir.join("h.yaml")).unwrap_err().to_string();
    assert!(err.contains("junk.pgm"), "{err}");
    std::fs::write(dir.join("i.yaml"), "image: [unclosed\n").unwrap();
    let err = World::load(&dir.join("i.yaml")).unwrap_err().to_string();
    assert!(err.contains("i.yaml") && err.contains("line"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
