//! trp-learn: traces in, knowledge out.
//!
//! * [`input`]: line reading of plain or gzip files, with a cap on line length.
//! * [`trace`]: readers and streaming writers of raw and high-level JSON Lines traces.
//! * [`carmen`]: a reader of CARMEN laser logs giving raw trace records.
//! * [`abstraction`]: raw records to high-level states and action labels (`trp abstract`).
//! * [`rosbag`]: ROS 2 (SQLite, MCAP) and ROS 1 bags, read into raw trace records.
//! * [`source`]: opening a raw trace, a CARMEN log or a ROS bag by content.
//! * [`foseq`]: FOSeq grammar induction over sequences of applicable TRPs (Sec. VI).

pub mod abstraction;
pub mod carmen;
pub mod foseq;
pub mod input;
pub mod rosbag;
pub mod source;
pub mod trace;
