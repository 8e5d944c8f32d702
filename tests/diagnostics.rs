//! End-to-end tests: diagnostics (being written).
