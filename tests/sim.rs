//! End-to-end tests: sim (being written).
