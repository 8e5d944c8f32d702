//! `trp learn`: learning from demonstrations. Today one mode: `--sequences FILE`, FOSeq
//! grammar induction over sequences of terms (see [`super::learn_sequences`]). Learning TRPs
//! for a program (`trp learn PROGRAM.trp`, issue 9) joins here as a positional argument that
//! conflicts with `--sequences`.

use super::learn_sequences;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub sequences: learn_sequences::SequenceArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    learn_sequences::run(args.sequences)
}
