//! End-to-end tests: perception (being written).
