//! `trp render`: SVG pictures of traces. `--tick N` draws one tick in the robot's frame (the
//! scan as points, the robot, the landmarks by kind with a legend, as in Fig. 3(d) of the
//! paper); without it the whole trace is drawn in world coordinates (the path, with the scan
//! and the landmarks every `--every` ticks). Accepts raw traces, CARMEN logs and high-level
//! traces (these have no scan points). This module reads the trace into frames; the drawing
//! is `trp_sim::draw`.

use crate::output::{self, Output};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use trp_learn::carmen::CarmenOptions;
use trp_learn::input::{self, Line, LineReader, DEFAULT_MAX_LINE};
use trp_learn::source::{self, Format};
use trp_learn::trace::{read_trace, TraceError};
use trp_runtime::landmarks::{self, LandmarkParams, Scratch};
use trp_sim::draw::{draw_path, draw_tick, Frame};

#[derive(clap::Args)]
pub struct Args {
    /// A raw trace, a high-level trace (.jsonl) or a CARMEN log, plain or gzip.
    #[arg(value_parser = output::input_file)]
    pub trace: PathBuf,
    /// Draw only this tick (0-based), in the robot's frame.
    #[arg(long)]
    pub tick: Option<usize>,
    /// In the whole-trace picture, draw the scan and landmarks every N ticks (at least 1).
    #[arg(long, default_value_t = 10, value_parser = parse_every)]
    pub every: usize,
    /// The SVG file to write; `-` for standard output. It is replaced only when the drawing
    /// succeeds, and may not be the trace itself.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// `--every N`: a positive number of ticks.
fn parse_every(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(0) => Err("every 0 ticks draws nothing: give at least 1".to_string()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("`{s}` is not a number of ticks")),
    }
}

/// The most scan points drawn of one tick: a 1,000,000-beam scan is thinned to this many
/// (evenly, by beam), which a picture cannot tell from all of them.
pub const MAX_POINTS_PER_TICK: usize = 2_000;

/// The most scan points in one whole-trace picture; past it every tick's points are thinned
/// alike, so the SVG stays a few megabytes whatever the trace.
pub const MAX_POINTS: usize = 100_000;

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    output::refuse_same_file(&args.output, "-o", &[("the trace", &args.trace)])?;
    let every = args.every;
    let wanted = args.tick.map_or(usize::MAX, |n| n.saturating_add(1));
    // Only the ticks that are drawn keep their scan points.
    let keeps_scan = |i: usize| match args.tick {
        Some(n) => i == n,
        None => i.checked_rem(every) == Some(0),
    };
    let mut frames = match read_frames(&args.trace, wanted, keeps_scan) {
        Ok(frames) => frames,
        Err(err) if err.is_bad_record() => {
            eprintln!("error: {err}");
            return Ok(ExitCode::from(1));
        }
        Err(err) => return Err(err.into()),
    };
    let clamped = clamp_frames(&mut frames);
    if clamped > 0 {
        eprintln!(
            "warning: {}: {clamped} positions beyond ±{MAX_DRAW_COORD:e} m were drawn at that \
             limit",
            args.trace.display()
        );
    }
    let svg = match args.tick {
        Some(n) => {
            let Some(frame) = frames.get(n) else {
                eprintln!(
                    "error: {}: no tick {n}: the trace has {} ticks (0 to {})",
                    args.trace.display(),
                    frames.len(),
                    frames.len().saturating_sub(1)
                );
                return Ok(ExitCode::from(1));
            };
            draw_tick(n, frame)
        }
        None => {
            if frames.is_empty() {
                eprintln!("error: {}: no records to draw", args.trace.display());
                return Ok(ExitCode::from(1));
            }
            thin_scans(&mut frames, MAX_POINTS);
            draw_path(&frames, every)
        }
    };
    let mut out = Output::create(&args.output)?;
    out.write_all(svg.as_bytes())?;
    out.commit()?;
    Ok(ExitCode::SUCCESS)
}

/// Whether the JSON trace at `path` is a high-level one (its first record has a `state`).
fn is_high_level(path: &Path) -> Result<bool, TraceError> {
    let name = path.display().to_string();
    let io_err = |e: std::io::Error| TraceError::Io {
        file: name.clone(),
        message: input::describe_read_error(&e),
    };
    let reader = input::open(path, None).map_err(io_err)?;
    let mut lines = LineReader::new(reader, DEFAULT_MAX_LINE);
    let mut buf = Vec::new();
    while let Some(kind) = lines.read_line(&mut buf).map_err(io_err)? {
        if kind == Line::Complete || kind == Line::Unterminated {
            if buf.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            let value: serde_json::Value = serde_json::from_slice(&buf).unwrap_or_default();
            return Ok(value.get("state").is_some());
        }
    }
    Ok(false)
}

/// Read at most `limit` frames; frame `i` keeps its scan points if `keeps_scan(i)`.
fn read_frames(
    path: &Path,
    limit: usize,
    keeps_scan: impl Fn(usize) -> bool,
) -> Result<Vec<Frame>, TraceError> {
    let mut frames = Vec::new();
    if is_high_level(path)? {
        for item in read_trace(path)?.take(limit) {
            let (_, rec) = item?;
            frames.push(Frame {
                t: rec.t,
                pose: rec.state.robot,
                scan: Vec::new(),
                landmarks: rec.state.landmarks,
                goal: rec.state.goal,
                action: Some(rec.action),
            });
        }
        return Ok(frames);
    }
    let params = LandmarkParams::default();
    let mut scratch = Scratch::default();
    for item in source::open(path, Format::Auto, CarmenOptions::default(), None)?.take(limit) {
        let (_, raw) = item?;
        let mut lms = Vec::new();
        landmarks::extract_into(&raw.scan, &params, &mut scratch, &mut lms);
        let beams = if keeps_scan(frames.len()) {
            raw.scan.ranges.len()
        } else {
            0
        };
        let stride = beams.div_ceil(MAX_POINTS_PER_TICK).max(1);
        let scan = (0..beams)
            .step_by(stride)
            .filter(|&i| raw.scan.is_valid(i) && raw.scan.ranges.get(i).is_some_and(|&r| r > 0.0))
            .filter_map(|i| {
                let r = *raw.scan.ranges.get(i)?;
                let a = raw.scan.angle(i);
                Some((r * a.cos(), r * a.sin()))
            })
            .collect();
        frames.push(Frame {
            t: raw.t,
            pose: raw.pose,
            scan,
            landmarks: lms,
            goal: raw.goal,
            action: raw.action,
        });
    }
    Ok(frames)
}

/// Keeps every k-th scan point of every frame, the smallest k that leaves at most `max`.
fn thin_scans(frames: &mut [Frame], max: usize) {
    let total: usize = frames.iter().map(|f| f.scan.len()).sum();
    let k = total.div_ceil(max.max(1)).max(1);
    if k > 1 {
        for f in frames.iter_mut() {
            f.scan = f.scan.iter().copied().step_by(k).collect();
        }
    }
}

/// Positions farther out than this, metres, are drawn at it: a pose of 1e300 m would leave the
/// picture's scale (and its caption) meaningless, and a span of ±1e308 overflows to infinity.
pub const MAX_DRAW_COORD: f64 = 1e9;

/// Clamps poses, goals and landmark distances to [`MAX_DRAW_COORD`]; returns how many were.
fn clamp_frames(frames: &mut [Frame]) -> usize {
    let mut clamped = 0;
    let mut clamp = |v: &mut f64| {
        if v.abs() > MAX_DRAW_COORD {
            *v = v.clamp(-MAX_DRAW_COORD, MAX_DRAW_COORD);
            clamped += 1;
        }
    };
    for f in frames.iter_mut() {
        clamp(&mut f.pose.x);
        clamp(&mut f.pose.y);
        if let Some(g) = f.goal.as_mut() {
            clamp(&mut g.x);
            clamp(&mut g.y);
        }
        for l in &mut f.landmarks {
            clamp(&mut l.dist);
        }
    }
    clamped
}
