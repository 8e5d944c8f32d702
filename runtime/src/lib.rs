//! trp-runtime: the world model every other crate speaks, and nothing else.
//!
//! * [`state`]: the high-level state of the paper (robot pose, rear obstacle, goal, natural
//!   landmarks) and the primitive [`Action`]s.
//! * [`scan`]: one raw laser scan.
//! * [`trace`]: the record types of the raw and the high-level trace formats (serde only; the
//!   readers and writers that do I/O live in `trp-learn`).
//! * [`agreement`]: decisions against recorded actions (the confusion table and its summary).
//! * [`landmarks`] and [`tracker`]: natural landmarks from one scan, and the moving ones
//!   from a scan and those before it.
//! * [`controller`]: the [`Controller`] trait that the interpreter, the generated Rust code and
//!   the simulator's demonstrators all implement.
//!
//! The crate does no I/O and depends on nothing of ours, so a compiled controller links only this.
//!
//! Features: `perception` (default) adds [`landmarks`] and [`tracker`] (nalgebra, std);
//! without default features the crate is `#![no_std]` with `alloc`: the decision core a
//! compiled controller needs, for a microcontroller.

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod agreement;
pub mod controller;
#[cfg(feature = "perception")]
pub mod landmarks;
pub mod nav;
pub mod scan;
pub mod state;
pub mod trace;
#[cfg(feature = "perception")]
pub mod tracker;

pub use controller::{Controller, Decision, Firing};
pub use scan::Scan;
pub use state::{Action, Landmark, LandmarkKind, Point, Pose, State};
