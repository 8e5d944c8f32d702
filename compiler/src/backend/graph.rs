//! The TRP hierarchy as data, for drawing.
