//! `trp abstract`: a raw trace or a CARMEN log becomes a high-level trace (State + action per
//! tick), with a summary on stderr. Bad records stop the run (exit 1) or, with `--skip-bad`,
//! are skipped and counted.

use anyhow::Context;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use trp_learn::abstraction::{plural, AbstractOptions, Abstractor, Summary};
use trp_learn::carmen::CarmenOptions;
use trp_learn::source::{self, Format};
use trp_learn::trace::TraceWriter;
use trp_runtime::Point;

/// How many bad records are shown one by one with `--skip-bad` before only counting.
const SHOWN_BAD_RECORDS: u64 = 5;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum InputFormat {
    /// A raw trace (JSON Lines).
    Raw,
    /// A CARMEN log (FLASER / ROBOTLASER1 / ODOM).
    Carmen,
    /// Decide from the content.
    Auto,
}

#[derive(clap::Args)]
pub struct Args {
    /// The raw trace (.jsonl) or CARMEN log (.log), plain or gzip.
    pub input: PathBuf,
    /// Where to write the high-level trace; `-` for standard output.
    #[arg(short, long)]
    pub output: PathBuf,
    #[arg(long, value_enum, default_value = "auto")]
    pub format: InputFormat,
    /// Forward speed from which a tick is go_fwd / go_backward, m/s.
    #[arg(long, default_value_t = 0.3)]
    pub v_threshold: f64,
    /// Turn rate from which a tick is turn_left / turn_right, degrees per second.
    #[arg(long, default_value_t = 5.0)]
    pub w_threshold_deg: f64,
    /// Width of the centred window over which odometry is averaged before labelling, seconds.
    #[arg(long, default_value_t = 1.0)]
    pub window: f64,
    /// Skip bad records (counted in a warning) instead of stopping at the first.
    #[arg(long)]
    pub skip_bad: bool,
    /// The goal of every state, `X,Y` in metres (overrides the trace's goals).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub goal: Option<Point>,
    /// Label every tick from odometry, even where the trace records the demonstrator's action.
    #[arg(long)]
    pub relabel: bool,
    /// An obstacle behind the robot nearer than this to its centre sets `rear`, metres.
    #[arg(long, default_value_t = 0.55)]
    pub rear_distance: f64,
    /// The no-return range of CARMEN FLASER scans, metres (default: the log's
    /// `robot_front_laser_max`, else 50).
    #[arg(long)]
    pub flaser_range_max: Option<f64>,
}

fn parse_point(text: &str) -> Result<Point, String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, found {text:?}"))?;
    let coord = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("expected a number, found {s:?}"))
    };
    Ok(Point {
        x: coord(x)?,
        y: coord(y)?,
    })
}

fn check_option(name: &str, value: f64, min: f64) -> anyhow::Result<f64> {
    if value.is_finite() && value >= min {
        Ok(value)
    } else {
        anyhow::bail!("--{name} must be a finite number >= {min}, not {value}")
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = AbstractOptions {
        v_threshold: check_option("v-threshold", args.v_threshold, 0.0)?,
        w_threshold: check_option("w-threshold-deg", args.w_threshold_deg, 0.0)?.to_radians(),
        window: check_option("window", args.window, 0.0)?,
        goal: args.goal,
        rear_distance: check_option("rear-distance", args.rear_distance, 0.0)?,
        relabel: args.relabel,
        ..AbstractOptions::default()
    };
    let carmen = CarmenOptions {
        flaser_range_max: args
            .flaser_range_max
            .map(|v| check_option("flaser-range-max", v, 0.0))
            .transpose()?,
        ..CarmenOptions::default()
    };
    let format = match args.format {
        InputFormat::Raw => Format::Raw,
        InputFormat::Carmen => Format::Carmen,
        InputFormat::Auto => Format::Auto,
    };
    // Creating the output first would truncate the input if they are the same file.
    if let (Ok(input), Ok(output)) = (args.input.canonicalize(), args.output.canonicalize()) {
        if input == output {
            anyhow::bail!(
                "the output {} is the input; write the high-level trace elsewhere",
                args.output.display()
            );
        }
    }
    let input_len = std::fs::metadata(&args.input).map(|m| m.len()).unwrap_or(0);
    let read_bytes = Arc::new(AtomicU64::new(0));
    let mut records = source::open(&args.input, format, carmen, Some(read_bytes.clone()))?;

    let out: Box<dyn Write> = if args.output.as_os_str() == "-" {
        Box::new(std::io::stdout().lock())
    } else {
        let file = std::fs::File::create(&args.output)
            .with_context(|| format!("cannot create {}", args.output.display()))?;
        Box::new(std::io::BufWriter::new(file))
    };
    let mut writer = TraceWriter::new(out);
    let progress = indicatif::ProgressBar::new(input_len);
    progress.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {bytes}/{total_bytes} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );

    let mut abstractor = Abstractor::new(options);
    let mut summary = Summary::default();
    let mut ready = Vec::new();
    let output_name = if args.output.as_os_str() == "-" {
        "standard output".to_string()
    } else {
        args.output.display().to_string()
    };
    let mut write_ready = |ready: &mut Vec<_>, summary: &mut Summary| -> anyhow::Result<()> {
        for record in ready.drain(..) {
            writer
                .write(&record)
                .with_context(|| format!("cannot write {output_name}"))?;
            summary.add(&record);
        }
        Ok(())
    };
    for item in records.by_ref() {
        match item {
            Ok((_, raw)) => abstractor.push(&raw, &mut ready),
            Err(err) if err.is_bad_record() && args.skip_bad => {
                summary.skipped += 1;
                if summary.skipped <= SHOWN_BAD_RECORDS {
                    progress.suspend(|| eprintln!("warning: skipping {err}"));
                }
            }
            Err(err) if err.is_bad_record() => {
                progress.finish_and_clear();
                eprintln!("error: {err}");
                eprintln!("note: use --skip-bad to skip bad records and go on");
                return Ok(ExitCode::from(1));
            }
            Err(err) => {
                progress.finish_and_clear();
                return Err(err.into());
            }
        }
        write_ready(&mut ready, &mut summary)?;
        if summary.records % 256 == 0 {
            progress.set_position(read_bytes.load(Ordering::Relaxed));
        }
    }
    abstractor.finish(&mut ready);
    write_ready(&mut ready, &mut summary)?;
    progress.finish_and_clear();

    eprintln!("{}: {summary}", args.input.display());
    if let Some(stats) = records.carmen_stats() {
        eprintln!(
            "CARMEN: {} scans, {} ODOM lines ({} echoes skipped), {} other lines ignored",
            stats.scans, stats.odom_lines, stats.echoed_odom_skipped, stats.ignored_lines
        );
        if stats.backward_scan_times > 0 {
            eprintln!(
                "note: {} kept the previous time (their timestamps went backwards)",
                plural(stats.backward_scan_times, "scan")
            );
        }
    }
    if summary.skipped > 0 {
        eprintln!("warning: skipped {}", plural(summary.skipped, "bad record"));
    }
    if summary.records == 0 {
        let why = if input_len == 0 {
            "the file is empty"
        } else {
            "no records found"
        };
        eprintln!("error: {}: {why}", args.input.display());
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
