//! End-to-end tests of the `trp` binary and the pipeline, one test binary for the whole
//! repository (see cli/Cargo.toml). Each module owns one area.

mod build;
mod cli;
mod demo;
mod diagnostics;
mod diff;
mod eval;
mod examples;
mod foseq;
mod hardening;
mod hostile;
mod learn;
mod learned;
mod lsp_nvim;
mod output;
mod perception;
mod rosbag;
mod rosbag_mcap;
mod sim;
mod support;
mod teleop;
mod tutorial;
