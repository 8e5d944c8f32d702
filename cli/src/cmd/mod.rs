//! One module per subcommand; each has `Args` and `run(Args) -> anyhow::Result<ExitCode>`.

pub mod abstract_;
pub mod build;
pub mod check;
pub mod compile;
pub mod demo;
pub mod demo_learn;
pub mod diff;
pub mod eval;
pub mod explain;
pub mod fmt;
pub mod info;
pub mod learn;
pub mod learn_hierarchy;
pub mod learn_sequences;
pub mod lsp;
pub mod program;
pub mod record;
pub mod render;
pub mod sim;
pub mod simargs;
pub mod teleop;
pub mod tick;
