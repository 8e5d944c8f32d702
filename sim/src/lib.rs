//! trp-sim: a 2D simulator good enough to try learned controllers in, and fast enough to run
//! thousands of episodes; and the demonstrators whose traces the learners clone.
//!
//! * Worlds: [`grid`] (ROS map_server maps, ray marching on a distance transform), [`bvh`]
//!   (wall segments), [`world_file`] (the YAML format) and [`world`] (the loaded world).
//! * Running: [`robot`] (the differential-drive disc), [`sim`] (movers, sensors, swept
//!   collisions), [`observe`] (sensors to the paper's State), [`episode`] (tasks, the loop,
//!   summaries), [`rng`] (seeded, portable randomness).
//! * Teachers: [`demo`] (wander, orient, leave_trap, follow, goto), [`planner`] (A*).
//! * Pictures: [`draw`] (the one SVG writer: episodes with map, path, collisions and goal,
//!   like the paper's Fig. 4; traces, one tick in the robot's frame or the whole path).
//!
//! The crate depends on `trp-runtime` alone: it drives any [`trp_runtime::Controller`].

pub mod bvh;
pub mod demo;
pub mod draw;
pub mod edt;
pub mod episode;
pub mod error;
pub mod eval;
pub mod geometry;
pub mod grid;
pub mod guide;
pub mod observe;
pub mod planner;
pub mod rng;
pub mod robot;
pub mod route;
pub mod sim;
pub mod world;
pub mod world_file;

pub use demo::{demonstrator, Skill, WanderStyle};
pub use episode::{Driver, Outcome, RunOptions, Summary};
pub use error::SimError;
pub use observe::Perception;
pub use sim::Sim;
pub use world::World;
