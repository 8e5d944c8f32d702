//! Every picture the tools draw, on one SVG writer ([`svg::Svg`]): episodes in a world
//! ([`world::draw_episode`], like the paper's Fig. 4) and recorded traces, one tick in the
//! robot's frame or the whole path in the world's ([`trace::draw_tick`],
//! [`trace::draw_path`], like Fig. 3(d)). All pure: text in, text out; the CLI reads and
//! writes the files.

pub mod svg;
pub mod trace;
pub mod world;

pub use svg::Svg;
pub use trace::{draw_path, draw_tick, Frame};
pub use world::draw_episode;
