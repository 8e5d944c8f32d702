//! The FOSeq benchmark's inputs, shared by the bench (`benches/foseq.rs`) and the test that
//! checks the induction against its oracle on them (`src/foseq/induce/tests.rs`). Both kinds
//! come from a seeded ChaCha8 stream, so they are the same on every machine:
//!
//! * `structured`: a demonstration-like sequence over 32 terms: motifs of 2 to 6 terms (turning
//!   towards a goal, wandering around an obstacle, ...) drawn at random, with one term in ten
//!   replaced by a random one;
//! * `random`: 32 terms drawn uniformly (little structure: the most rules per symbol).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The alphabet of both kinds.
pub const ALPHABET: u32 = 32;

/// `n` terms of motifs with noise (the bench uses seed 7).
pub fn structured(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let motifs: Vec<Vec<u32>> = (0..12)
        .map(|_| {
            let len = rng.gen_range(2..=6);
            (0..len).map(|_| rng.gen_range(0..ALPHABET)).collect()
        })
        .collect();
    let mut out = Vec::with_capacity(n + 6);
    while out.len() < n {
        let Some(m) = motifs.get(rng.gen_range(0..motifs.len())) else {
            break;
        };
        for &t in m {
            out.push(if rng.gen_bool(0.1) {
                rng.gen_range(0..ALPHABET)
            } else {
                t
            });
        }
    }
    out.truncate(n);
    out
}

/// `n` uniform terms (the bench uses seed 11).
pub fn random(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| rng.gen_range(0..ALPHABET)).collect()
}
