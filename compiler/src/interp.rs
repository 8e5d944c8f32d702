//! The interpreter over the decision IR (being written).
