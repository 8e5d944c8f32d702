//! trp-compiler: from syntax trees to a checked decision IR, with diagnostics.
