//! Build script: marks the tests that need the real data as ignored when it is missing
//! outside CI (see build-support/real_data.rs).

include!("../build-support/real_data.rs");

fn main() {
    detect_real_data();
}
