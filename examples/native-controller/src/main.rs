//! `native-controller`: the goto hierarchy compiled to Rust (no interpreter) driven through one
//! episode of the simulator, as `trp sim --program examples/nav/goto.trp --trp goto` would:
//! the same world, seed and task give the same episode. Prints the summary as one JSON line;
//! `--trace FILE` writes the raw trace (JSON Lines).

use clap::Parser;
use native_controller::{goto, run, Episode};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use trp_sim::Skill;

#[derive(Parser)]
#[command(
    version,
    about = "Drive the compiled goto TRP through one simulated episode."
)]
struct Args {
    /// A world file (YAML) or a ROS map_server YAML.
    #[arg(long, value_name = "FILE")]
    world: PathBuf,
    /// Seed of the episode's random numbers (start, goal, sensor noise, movers).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Maximum ticks (10 per second); goto's default (3000) when not given.
    #[arg(long)]
    ticks: Option<u64>,
    /// Write the raw trace of the episode (JSON Lines).
    #[arg(long, value_name = "OUT.jsonl")]
    trace: Option<PathBuf>,
}

fn main() -> ExitCode {
    match main_() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn main_() -> anyhow::Result<ExitCode> {
    let args = Args::parse();
    let Some(mut controller) = goto::Native::new("goto") else {
        anyhow::bail!("the compiled program has no TRP `goto`");
    };
    let episode = Episode {
        world: &args.world,
        seed: args.seed,
        task: Skill::Goto,
        ticks: args.ticks,
    };
    let (summary, records) = run(&episode, &mut controller)?;
    if let Some(path) = &args.trace {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        for r in &records {
            serde_json::to_writer(&mut out, r)?;
            out.write_all(b"\n")?;
        }
        out.flush()?;
    }
    println!("{}", serde_json::to_string(&summary)?);
    if let (n, Some(fault)) = controller.faults() {
        eprintln!("error: {n} ticks gave up and answered `stop` (first: {fault:?})");
        return Ok(ExitCode::from(1));
    }
    Ok(if summary.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}
