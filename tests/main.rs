//! End-to-end tests of the `trp` binary and the pipeline, one test binary for the whole
//! repository (see cli/Cargo.toml). Each module owns one area.

mod demo;
mod diagnostics;
mod eval;
mod examples;
mod hostile;
mod output;
mod perception;
mod sim;
mod support;
