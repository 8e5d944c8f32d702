// Shared by the build scripts of the crates whose tests read the real data (included with
// `include!`, so it is one file, not a crate). When the real data is missing outside CI it sets
// `cfg(trp_no_real_data)`, and the tests that need the data are `#[ignore]`d with the reason:
// the test summary then counts them ("N ignored") instead of passing them silently. With
// `CI=true` the cfg is never set, so those tests run and fail loudly on missing data.

/// Declare the cfg and set it when the real data is missing outside CI.
fn detect_real_data() {
    println!("cargo::rustc-check-cfg=cfg(trp_no_real_data)");
    println!("cargo::rerun-if-env-changed=TRP_REAL_DATA");
    println!("cargo::rerun-if-env-changed=CI");
    let dir = match std::env::var_os("TRP_REAL_DATA") {
        Some(dir) => std::path::PathBuf::from(dir),
        None => std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"),
    };
    // Rebuilt when the folder appears or goes away.
    println!("cargo::rerun-if-changed={}", dir.display());
    let in_ci = std::env::var("CI").is_ok_and(|v| v == "true");
    if !dir.is_dir() && !in_ci {
        println!("cargo::rustc-cfg=trp_no_real_data");
    }
}
