//! End-to-end tests: examples (being written).
