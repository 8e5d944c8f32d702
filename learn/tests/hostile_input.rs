//! The readers never panic, whatever the bytes: arbitrary input and mangled valid lines go
//! through the raw trace reader and the CARMEN reader, which must end with records or errors.

use proptest::prelude::*;
use trp_learn::carmen::{CarmenOptions, CarmenReader};
use trp_learn::trace::{RawTraceReader, TraceReader};

const RAW_LINE: &str = r#"{"t":0.1,"pose":{"x":1.0,"y":2.0,"theta":0.5},"odom":{"v":0.4,"w":-0.1},"scan":{"angle_min":-1.5,"angle_increment":0.5,"range_min":0.1,"range_max":8.0,"ranges":[1.0,null,3.0,0.5,1.25,7.0,0.2]},"sonar":[0.3,2.0],"goal":null,"action":"go_fwd"}"#;

fn carmen_line() -> String {
    let ranges = vec!["1.5"; 180].join(" ");
    format!("FLASER 180 {ranges} 0.1 0.2 0.3 0.1 0.2 0.3 12.5 host 12.5\nODOM 0.1 0.2 0.3 0 0 0 0 h 0\n")
}

/// Feed `bytes` to every reader, with a small line cap so the overlong path is exercised too.
fn read_everything(bytes: &[u8]) {
    for cap in [16usize, 1 << 20] {
        let raw = RawTraceReader::with_max_line(bytes, "fuzz", cap).count();
        let high = TraceReader::with_max_line(bytes, "fuzz", cap).count();
        let carmen =
            CarmenReader::with_max_line(bytes, "fuzz", CarmenOptions::default(), cap).count();
        // Each item is one line's worth at most, plus the held-back last scan.
        let lines = bytes.split(|&b| b == b'\n').count();
        assert!(raw <= lines && high <= lines && carmen <= lines + 1);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(79),
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        read_everything(&bytes);
    }

    #[test]
    fn mangled_valid_lines_never_panic(
        at in 0usize..4000,
        len in 0usize..40,
        junk in proptest::collection::vec(any::<u8>(), 0..12),
    ) {
        for valid in [format!("{RAW_LINE}\n{RAW_LINE}\n"), carmen_line().repeat(2)] {
            let mut bytes = valid.into_bytes();
            let start = at.min(bytes.len());
            let end = (start + len).min(bytes.len());
            bytes.splice(start..end, junk.iter().copied());
            read_everything(&bytes);
        }
    }
}
