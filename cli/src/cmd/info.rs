//! `trp info BAG`: what a ROS bag holds, as `ros2 bag info` prints it (files, size, storage,
//! duration, start and end, topics with types and counts), plus each laser topic's beams,
//! field of view and ranges, and the messages of types trp does not read.

use std::path::PathBuf;
use std::process::ExitCode;
use trp_learn::rosbag::{info, Bag};

#[derive(clap::Args)]
pub struct Args {
    /// A rosbag2 folder (metadata.yaml + .db3 or .mcap), a .db3 or .mcap file, or a ROS 1 .bag.
    #[arg(value_parser = crate::output::input_file)]
    pub bag: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let bag = match Bag::open(&args.bag) {
        Ok(bag) => bag,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(1));
        }
    };
    match info::info(&bag) {
        Ok(report) => {
            crate::output::print(report)?;
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!("error: {e}");
            Ok(ExitCode::from(1))
        }
    }
}
