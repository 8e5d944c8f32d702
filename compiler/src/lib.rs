//! trp-compiler: from syntax trees to a checked decision IR, with diagnostics.
//!
//! The front end (module loading, name resolution, type/unit/mode checking, lints, lowering)
//! turns parsed modules into one [`ir::Program`]; the [`interp`] module runs that IR as a
//! `trp_runtime::Controller`.

pub mod interp;
pub mod ir;
