//! `trp abstract`: a raw trace, a CARMEN log or a ROS bag becomes a high-level trace (State +
//! action per tick), with a summary on stderr. Bad records stop the run (exit 1) or, with `--skip-bad`,
//! are skipped and counted.

use crate::output::{self, Output};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use trp_learn::abstraction::{plural, AbstractOptions, Abstractor, Summary};
use trp_learn::carmen::CarmenOptions;
use trp_learn::rosbag::raw::{
    BagOptions, BagTrace, LabelSource, Threshold, ThresholdSource, PAPER_V_THRESHOLD,
    PAPER_W_THRESHOLD_DEG,
};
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
    /// A ROS bag: rosbag2 folder, .db3, .mcap, or ROS 1 .bag.
    Bag,
    /// Decide from the content.
    Auto,
}

/// Where a bag's action labels come from.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LabelFrom {
    /// The commanded velocity (what the operator or controller asked for).
    Command,
    /// The odometry's velocity (what the robot did), smoothed over --window.
    Odometry,
    /// The actions trp decided (the tick channel of an MCAP file trp wrote).
    Decision,
}

#[derive(clap::Args)]
pub struct Args {
    /// The raw trace (.jsonl) or CARMEN log (.log), plain or gzip, or a ROS bag (a rosbag2
    /// folder, .db3, .mcap or ROS 1 .bag).
    #[arg(value_parser = output::input_file)]
    pub input: PathBuf,
    /// Where to write the high-level trace; `-` for standard output. A file is replaced only
    /// when the run succeeds, and may not be the input.
    #[arg(short, long)]
    pub output: PathBuf,
    /// What the input is; `auto` decides from its content, not its name.
    #[arg(long, value_enum, default_value = "auto")]
    pub format: InputFormat,
    /// Forward speed from which a tick is go_fwd / go_backward, m/s [default: 0.3; for a bag
    /// whose speeds reach it in under 5% of the scans, half its top speed].
    #[arg(long, value_parser = AT_LEAST_0, allow_hyphen_values = true)]
    pub v_threshold: Option<f64>,
    /// Turn rate from which a tick is turn_left / turn_right, degrees per second [default: 5;
    /// scaled for a bag as --v-threshold is].
    #[arg(long, value_parser = AT_LEAST_0, allow_hyphen_values = true)]
    pub w_threshold_deg: Option<f64>,
    /// Bags: the sensor_msgs/LaserScan topic [default: the only one, else /scan].
    #[arg(long)]
    pub scan_topic: Option<String>,
    /// Bags: the nav_msgs/Odometry topic [default: the only one, else /odom].
    #[arg(long)]
    pub odom_topic: Option<String>,
    /// Bags: the geometry_msgs/Twist (or TwistStamped) command topic, whose commands label the
    /// actions [default: the only one, else /cmd_vel; without one, labels come from odometry].
    #[arg(long)]
    pub cmd_topic: Option<String>,
    /// Bags: label the actions from the commands or from odometry [default: commands when the
    /// bag has a command topic].
    #[arg(long, value_enum)]
    pub label_from: Option<LabelFrom>,
    /// Bags: the turn rate from which a command that also moves is labelled a turn, degrees
    /// per second [default: half the recording's top commanded turn rate, at least
    /// --w-threshold-deg].
    #[arg(long, value_parser = AT_LEAST_0, allow_hyphen_values = true)]
    pub turn_threshold_deg: Option<f64>,
    /// Bags: largest time between a scan and the odometry paired with it, seconds.
    #[arg(long, default_value_t = 0.25, value_parser = AT_LEAST_0, allow_hyphen_values = true)]
    pub pair_tolerance: f64,
    /// Width of the centred window over which odometry is averaged before labelling, seconds.
    #[arg(long, default_value_t = 1.0, value_parser = AT_LEAST_0, allow_hyphen_values = true)]
    pub window: f64,
    /// Keep only part of the high-level trace, `START..END`: record indices (0-based, END
    /// excluded) or shares of the records, e.g. `0..70%` to learn from the first 70% and
    /// `70%..` to test on the rest (a share rounds to the nearest record, so the two parts
    /// meet exactly). Cut after abstraction, so labels near the cut are those of the whole.
    #[arg(long, value_parser = parse_range, value_name = "START..END")]
    pub range: Option<(Bound, Bound)>,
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
    #[arg(long, default_value_t = 0.55, value_parser = AT_LEAST_0, allow_hyphen_values = true)]
    pub rear_distance: f64,
    /// The no-return range of CARMEN FLASER scans, metres (default: the log's
    /// `robot_front_laser_max`, else 50); more than the minimum range, 0.02 m.
    #[arg(long, value_parser = ABOVE_RANGE_MIN, allow_hyphen_values = true)]
    pub flaser_range_max: Option<f64>,
}

/// One end of `--range`: a record index or a share of the records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    Index(u64),
    Percent(f64),
}

impl Bound {
    /// The index this bound is in a trace of `n` records (at most `n`).
    fn index(self, n: usize) -> usize {
        match self {
            Bound::Index(i) => usize::try_from(i).unwrap_or(usize::MAX).min(n),
            Bound::Percent(p) => ((p / 100.0 * n as f64).round() as usize).min(n),
        }
    }
}

fn parse_bound(text: &str, missing: Bound) -> Result<Bound, String> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(missing);
    }
    if let Some(p) = text.strip_suffix('%') {
        return match p.trim().parse::<f64>() {
            Ok(v) if (0.0..=100.0).contains(&v) => Ok(Bound::Percent(v)),
            _ => Err(format!("{text:?}: a share is 0% to 100%")),
        };
    }
    text.parse::<u64>()
        .map(Bound::Index)
        .map_err(|_| format!("{text:?}: expected a record index or a share such as 70%"))
}

fn parse_range(text: &str) -> Result<(Bound, Bound), String> {
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| format!("expected START..END (such as 0..70% or 70%..), found {text:?}"))?;
    Ok((
        parse_bound(a, Bound::Index(0))?,
        parse_bound(b, Bound::Percent(100.0))?,
    ))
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

/// A clap value parser for a finite number at least (or, `strict`, above) `min`: a bad value
/// is a usage error (exit 2) naming the option.
#[derive(Clone, Copy)]
struct Number {
    min: f64,
    strict: bool,
}

const AT_LEAST_0: Number = Number {
    min: 0.0,
    strict: false,
};

/// CARMEN scans have a minimum range of `CarmenOptions::range_min`, 0.02 m.
const ABOVE_RANGE_MIN: Number = Number {
    min: 0.02,
    strict: true,
};

impl clap::builder::TypedValueParser for Number {
    type Value = f64;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<f64, clap::Error> {
        let text = value.to_string_lossy();
        let ok = |v: &f64| v.is_finite() && (*v > self.min || (!self.strict && *v == self.min));
        if let Some(v) = text.trim().parse::<f64>().ok().filter(ok) {
            return Ok(v);
        }
        let name = arg
            .and_then(clap::Arg::get_long)
            .map_or_else(|| "the value".to_string(), |l| format!("--{l}"));
        let relation = if self.strict { ">" } else { ">=" };
        let mut err = clap::Error::raw(
            clap::error::ErrorKind::ValueValidation,
            format!(
                "{name} must be a finite number {relation} {}, not {text:?}\n",
                self.min
            ),
        );
        err = err.with_cmd(cmd);
        Err(err)
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Killed half-way, an abstraction is worth nothing: leave no temporary file behind.
    crate::output::remove_temp_files_on_signals()?;
    let mut options = AbstractOptions {
        v_threshold: args.v_threshold.unwrap_or(PAPER_V_THRESHOLD),
        w_threshold: args
            .w_threshold_deg
            .unwrap_or(PAPER_W_THRESHOLD_DEG)
            .to_radians(),
        window: args.window,
        goal: args.goal,
        rear_distance: args.rear_distance,
        relabel: args.relabel,
        ..AbstractOptions::default()
    };
    let carmen = CarmenOptions {
        flaser_range_max: args.flaser_range_max,
        ..CarmenOptions::default()
    };
    let format = match args.format {
        InputFormat::Raw => Format::Raw,
        InputFormat::Carmen => Format::Carmen,
        InputFormat::Bag => Format::Bag,
        InputFormat::Auto => Format::Auto,
    };
    let bag_options = BagOptions {
        scan_topic: args.scan_topic.clone(),
        odom_topic: args.odom_topic.clone(),
        cmd_topic: args.cmd_topic.clone(),
        tolerance: args.pair_tolerance,
        v_threshold: args.v_threshold,
        w_threshold: args.w_threshold_deg.map(f64::to_radians),
        label_from: args.label_from.map(|l| match l {
            LabelFrom::Command => LabelSource::Command,
            LabelFrom::Odometry => LabelSource::Odometry,
            LabelFrom::Decision => LabelSource::Decision,
        }),
        turn_threshold: args.turn_threshold_deg.map(f64::to_radians),
    };
    output::refuse_same_file(&args.output, "-o", &[("INPUT", &args.input)])?;
    let input_len = std::fs::metadata(&args.input).map(|m| m.len()).unwrap_or(0);
    let read_bytes = Arc::new(AtomicU64::new(0));
    let mut records = source::open_with(
        &args.input,
        format,
        carmen,
        &bag_options,
        Some(read_bytes.clone()),
    )?;
    if let Some(bag) = records.bag() {
        bag.apply(&mut options);
        report_bag(bag);
    }

    // Written to a temporary file, put in place only when the run succeeds.
    let mut writer = TraceWriter::new(Output::create(&args.output)?);
    let progress = indicatif::ProgressBar::new(input_len);
    progress.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {bytes}/{total_bytes} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );

    let mut abstractor = Abstractor::new(options);
    let mut summary = Summary::default();
    let mut ready = Vec::new();
    // The writer's errors name the output.
    // With --range every record is kept until the end, where the range is known.
    let mut kept = Vec::new();
    let mut write_ready = |ready: &mut Vec<_>, summary: &mut Summary| -> anyhow::Result<()> {
        if args.range.is_some() {
            kept.append(ready);
            return Ok(());
        }
        for record in ready.drain(..) {
            writer.write(&record)?;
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
    if let Some((start, end)) = args.range {
        let n = kept.len();
        let (a, b) = (start.index(n), end.index(n));
        if a >= b {
            eprintln!("error: --range: records {a}..{b} of {n} is empty",);
            return Ok(ExitCode::from(1));
        }
        eprintln!("range: records {a}..{b} of {n} (0-based, end excluded)");
        for record in kept.get(a..b).unwrap_or_default() {
            writer.write(record)?;
            summary.add(record);
        }
    }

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
        if stats.clock_jumps > 0 {
            eprintln!(
                "note: the clock jumped {} (more than {} s forward or {} s back, confirmed by \
                 the scans after; kept)",
                plural(stats.clock_jumps, "time"),
                trp_learn::carmen::MAX_FORWARD_JUMP,
                trp_learn::carmen::MAX_BACKWARD_JUMP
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
    writer.into_inner().commit()?;
    Ok(ExitCode::SUCCESS)
}

/// How a bag was read: the topics chosen, the laser's mounting, the label source and thresholds.
fn report_bag(bag: &BagTrace) {
    eprintln!("scan topic: {} ({})", bag.scan.topic, bag.scan.why);
    match &bag.odom {
        Some(c) => eprintln!("odometry topic: {} ({})", c.topic, c.why),
        None => eprintln!("odometry topic: none (poses stay at the origin)"),
    }
    match (&bag.cmd, bag.labels) {
        (_, LabelSource::Decision) => eprintln!(
            "actions: trp's decisions from {} (an MCAP file trp wrote)",
            trp_learn::rosbag::write::TICK_TOPIC
        ),
        (Some(c), _) => eprintln!(
            "command topic: {} ({}); actions labelled from commands",
            c.topic, c.why
        ),
        (None, _) => eprintln!("command topic: none used; actions labelled from odometry"),
    }
    match (&bag.mount, &bag.unmounted) {
        (Some(m), _) => eprintln!(
            "laser mounting: {} at x {:.3} m, y {:.3} m, yaw {:.1} deg{}; bearings turned into the robot's frame",
            m.chain.join(" -> "),
            m.x,
            m.y,
            m.yaw.to_degrees(),
            if m.flipped { ", upside down" } else { "" }
        ),
        (None, Some((laser, robot))) => eprintln!(
            "warning: no transform from {laser} to {robot} in /tf_static or /tf: bearings taken as the robot's"
        ),
        (None, None) => {}
    }
    let show = |name: &str, t: &Threshold, unit: &str, scale: f64| {
        let how = match t.how {
            ThresholdSource::Given => "given".to_string(),
            ThresholdSource::Paper => format!(
                "the paper's; {:.0}% of the {} reach it",
                100.0 * t.paper_share,
                source_name(bag.labels)
            ),
            ThresholdSource::Scaled => format!(
                "half the top {} {:.3} {unit}: the paper's is reached by {:.1}% only",
                source_name(bag.labels),
                t.top * scale,
                100.0 * t.paper_share
            ),
        };
        eprintln!("{name} {:.3} {unit} ({how})", t.value * scale);
    };
    show("v threshold", &bag.v_threshold, "m/s", 1.0);
    show("w threshold", &bag.w_threshold, "deg/s", 1f64.to_degrees());
    if let Some(t) = &bag.turn_threshold {
        let how = match t.how {
            ThresholdSource::Given => "given".to_string(),
            _ => format!(
                "half the top commanded turn rate {:.1} deg/s, at least the w threshold",
                t.top.to_degrees()
            ),
        };
        eprintln!(
            "turn while moving from {:.1} deg/s ({how}; {:.0}% of the commands reach it)",
            t.value.to_degrees(),
            100.0 * t.paper_share
        );
    }
    eprintln!(
        "pairing: odometry interpolated at each scan's log time within {} s; commands hold until the next",
        bag.tolerance
    );
    if bag.scans_without_odom > 0 {
        eprintln!(
            "note: {} dropped (no odometry within the tolerance)",
            plural(bag.scans_without_odom, "scan")
        );
    }
    if bag.scans_before_command > 0 {
        eprintln!(
            "note: {} before the first command, labelled stop",
            plural(bag.scans_before_command, "scan")
        );
    }
    let skipped = bag.skipped_types();
    if !skipped.is_empty() {
        let n: u64 = skipped.iter().map(|(_, c)| c).sum();
        eprintln!(
            "skipped {} of {} trp does not read: {}",
            plural(n, "message"),
            plural(skipped.len() as u64, "type"),
            skipped
                .iter()
                .map(|(t, c)| format!("{t} ({c})"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

fn source_name(labels: LabelSource) -> &'static str {
    match labels {
        LabelSource::Command => "commands",
        LabelSource::Odometry | LabelSource::Decision => "odometry readings",
    }
}
