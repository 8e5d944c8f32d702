//! The book's diagnostics index is generated from `trp_compiler::codes`: this test fails when
//! `book/src/reference/diagnostics.md` is stale. Regenerate with
//! `UPDATE_DIAGNOSTICS=1 cargo test -p trp-compiler --test codes`.

use std::path::PathBuf;

#[test]
fn the_book_diagnostics_index_is_up_to_date() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../book/src/reference/diagnostics.md");
    let expected = trp_compiler::codes::book_page();
    if std::env::var_os("UPDATE_DIAGNOSTICS").is_some() {
        std::fs::write(&path, &expected).expect("write the diagnostics index");
        return;
    }
    let actual = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        actual == expected,
        "{} is stale; run `UPDATE_DIAGNOSTICS=1 cargo test -p trp-compiler --test codes`",
        path.display()
    );
}

#[test]
fn every_code_has_a_section() {
    let page = trp_compiler::codes::book_page();
    for info in trp_compiler::codes::all() {
        assert!(
            page.contains(&format!("## {}: {}", info.code, info.title)),
            "{}",
            info.code
        );
    }
}
