//! The tutorial, run as written: every ```sh block of book/src/tutorial.md runs in order, with
//! `trp` on the PATH, in a scratch folder that sees the repository's `examples/`; a ```text
//! block right after a ```sh block is its expected output (stdout and stderr, trailing spaces
//! aside). The one command not run is `cargo install --path cli`, which would build the
//! release binary again: the test checks instead that `cli` is the package of the `trp` binary.

use crate::support::{real_data, root};
use std::path::Path;
use std::process::Command;

/// The CARMEN log the tutorial abstracts, looked up in the real data.
const CARMEN_LOG: &str = "freiburg-079-corrected.log.gz";

#[derive(Debug)]
struct Block {
    /// Line of the opening fence in the tutorial (1-based).
    line: usize,
    script: String,
    expected: Option<String>,
}

fn blocks(markdown: &str) -> Vec<Block> {
    let mut blocks: Vec<Block> = Vec::new();
    let mut lines = markdown.lines().enumerate();
    // Whether only blank lines have come since the last ```sh block closed.
    let mut after_sh = false;
    while let Some((i, line)) = lines.next() {
        let fence = line.trim_start();
        if let Some(lang) = fence.strip_prefix("```") {
            let body: Vec<&str> = lines
                .by_ref()
                .map(|(_, l)| l)
                .take_while(|l| !l.trim_start().starts_with("```"))
                .collect();
            let body = body.join("\n");
            match lang.trim() {
                "sh" => {
                    blocks.push(Block {
                        line: i + 1,
                        script: body,
                        expected: None,
                    });
                    after_sh = true;
                    continue;
                }
                "text" if after_sh => {
                    if let Some(last) = blocks.last_mut() {
                        last.expected = Some(body);
                    }
                }
                _ => {}
            }
            after_sh = false;
        } else if !line.trim().is_empty() {
            after_sh = false;
        }
    }
    blocks
}

fn trimmed_lines(text: &str) -> String {
    text.lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n")
        .trim()
        .to_string()
}

#[cfg(unix)]
fn link(from: &Path, to: &Path) {
    std::os::unix::fs::symlink(from, to)
        .unwrap_or_else(|e| panic!("link {} -> {}: {e}", to.display(), from.display()));
}

#[cfg(unix)]
#[test]
fn every_command_of_the_tutorial_runs_as_written() {
    let tutorial = std::fs::read_to_string(root().join("book/src/tutorial.md")).unwrap();
    let blocks = blocks(&tutorial);
    assert!(blocks.len() >= 10, "{blocks:#?}");

    let scratch = tempfile::tempdir().unwrap();
    let bin = scratch.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    link(Path::new(env!("CARGO_BIN_EXE_trp")), &bin.join("trp"));
    let work = scratch.path().join("work");
    std::fs::create_dir(&work).unwrap();
    link(&root().join("examples"), &work.join("examples"));
    let data = real_data();
    if let Some(data) = &data {
        link(&data.join("logs").join(CARMEN_LOG), &work.join(CARMEN_LOG));
    }
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );

    let mut ran = 0;
    for block in &blocks {
        if block.script.trim() == "cargo install --path cli" {
            let manifest = std::fs::read_to_string(root().join("cli/Cargo.toml")).unwrap();
            assert!(
                manifest.contains("name = \"trp\"") && manifest.contains("[[bin]]"),
                "tutorial line {}: `cli` must be the package of the trp binary",
                block.line
            );
            continue;
        }
        if block.script.contains(CARMEN_LOG) && data.is_none() {
            eprintln!(
                "skipping tutorial line {}: real data missing ({CARMEN_LOG})",
                block.line
            );
            continue;
        }
        // One stream, in the order a terminal shows it.
        let script = format!("exec 2>&1\n{}", block.script);
        let out = Command::new("sh")
            .args(["-e", "-c", &script])
            .current_dir(&work)
            .env("PATH", &path)
            .env("NO_COLOR", "1")
            .output()
            .expect("run sh");
        let printed = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "tutorial line {} failed ({}):\n{}\n---\n{printed}",
            block.line,
            out.status,
            block.script
        );
        if let Some(expected) = &block.expected {
            assert_eq!(
                trimmed_lines(&printed),
                trimmed_lines(expected),
                "tutorial line {}: the output shown is not what the command prints",
                block.line
            );
        }
        ran += 1;
    }
    assert!(ran >= 10, "only {ran} blocks ran");
    for made in ["demos/episode-002.jsonl", "ep0.jsonl", "tick.svg", "wander.svg"] {
        assert!(work.join(made).is_file(), "{made} was not written");
    }
}
