//! The decision IR (being written).
