//! trp-learn: traces in, knowledge out.
//!
//! * [`input`]: line reading of plain or gzip files, with a cap on line length.
//! * [`trace`]: readers and streaming writers of raw and high-level JSON Lines traces.
//! * [`carmen`]: a reader of CARMEN laser logs giving raw trace records.
//! * [`abstraction`]: raw records to high-level states and action labels (`trp abstract`).
//! * [`source`]: opening a raw trace or a CARMEN log by content.

pub mod abstraction;
pub mod carmen;
pub mod concept;
pub mod ilp;
pub mod input;
pub mod source;
pub mod trace;
