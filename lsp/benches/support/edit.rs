//! Where the latency bench and the edit profile (`lsp/examples/edit_profile.rs`) edit the
//! generated program: one threshold's first digit in TRP t500, mid-file, found by search.

/// The edited character's line and column (0-based, as LSP counts).
pub fn edit_place(text: &str) -> (usize, usize) {
    let line = text
        .lines()
        .position(|l| l.starts_with("trp t500("))
        .expect("t500")
        + 2;
    let col = text
        .lines()
        .nth(line)
        .and_then(|l| l.find("<= "))
        .expect("a threshold")
        + 3;
    (line, col)
}
