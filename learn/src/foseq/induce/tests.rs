//! The engine against its oracle (the induction as it was before, `oracle.rs`): the same
//! grammar, compared whole (rules and start sequence, flattened or not), on generated sequences
//! and on the benchmark's own inputs.

use super::{induce, oracle, InduceOptions};
use crate::foseq::Terminal;
use proptest::prelude::*;

#[path = "../../../benches/support/foseq_inputs.rs"]
mod inputs;

fn same(seq: &[Terminal], options: &InduceOptions) {
    let got = induce(seq, options);
    let want = oracle::induce(seq, options);
    assert_eq!(got, want, "options {options:?}, {} symbols", seq.len());
}

/// [`same`] for each of `min_supports`, flattened and not.
fn same_for_each(seq: &[Terminal], min_supports: &[u32]) {
    for &min_support in min_supports {
        for flatten in [true, false] {
            same(
                seq,
                &InduceOptions {
                    min_support,
                    flatten,
                },
            );
        }
    }
}

#[test]
fn the_benchmarks_inputs_at_ten_thousand() {
    for seq in [inputs::structured(10_000, 7), inputs::random(10_000, 11)] {
        same_for_each(&seq, &[2, 3]);
    }
}

#[test]
fn other_seeds_and_sizes_of_the_benchmarks_kinds() {
    for (n, seed) in [(3_000, 1), (20_000, 2), (50_000, 3)] {
        same(&inputs::structured(n, seed), &InduceOptions::default());
        same(&inputs::random(n, seed), &InduceOptions::default());
    }
}

#[test]
fn long_runs_and_periodic_stretches() {
    // Runs shrink from both ends and `x x` pairs form inside runs of new symbols.
    let mut seq = vec![0; 1001];
    seq.extend([1, 0, 1, 0, 1, 1, 1, 2, 2, 2, 2, 1, 2]);
    seq.extend((0..300).map(|i| i % 3));
    seq.extend(std::iter::repeat_n(2, 64));
    seq.extend((0..200).map(|i| [0, 1, 1][i % 3]));
    same_for_each(&seq, &[2, 3, 5]);
}

#[test]
fn alphabets_past_the_dense_pair_table() {
    // More than 2048 terms: the initial pair ids come from the hash map.
    let seq: Vec<Terminal> = (0..20_000u32)
        .map(|i| (i * 7919) % 2500 / 3 * 3 + i % 2)
        .collect();
    same(&seq, &InduceOptions::default());
}

fn sequence(alphabet: u32, max_len: usize) -> impl Strategy<Value = Vec<Terminal>> {
    prop::collection::vec(0..alphabet, 0..max_len)
}

/// Runs of random lengths: the run bookkeeping's cases.
fn runs(alphabet: u32, max_runs: usize) -> impl Strategy<Value = Vec<Terminal>> {
    prop::collection::vec((0..alphabet, 1usize..9), 0..max_runs).prop_map(|runs| {
        runs.into_iter()
            .flat_map(|(t, k)| std::iter::repeat_n(t, k))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    #[test]
    fn the_same_grammar_as_the_oracle(
        seq in prop_oneof![
            sequence(2, 300),
            sequence(3, 300),
            sequence(8, 400),
            sequence(40, 600),
            runs(3, 80),
            runs(6, 120),
        ],
        min_support in 2u32..5,
        flatten in any::<bool>(),
    ) {
        let options = InduceOptions { min_support, flatten };
        prop_assert_eq!(induce(&seq, &options), oracle::induce(&seq, &options));
    }
}
