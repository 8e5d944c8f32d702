//! trp-learn: traces in, knowledge out.
