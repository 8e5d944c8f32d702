//! `trp teleop`: drive the simulated robot from the keyboard in a terminal view of the world
//! around it and its laser, recording a raw trace as it goes (one record per tick, flushed),
//! so a person can demonstrate a skill.
//!
//! Keys: arrows choose go_fwd / go_backward / turn_left / turn_right and the robot keeps
//! doing it until another key; space stops; q, Esc or Ctrl-C quits and saves. SIGINT, SIGTERM
//! and SIGHUP from outside end the session the same way: the terminal is restored and the
//! ticks recorded so far are saved to `-o`. The terminal part is a thin shell
//! around [`Session`], which holds the simulator and the recorder and is tested without a
//! terminal.
//!
//! The trace is flushed tick by tick into a temporary file next to `-o`
//! (`.NAME.XXXXXX.tmp`) and renamed over it when the session ends, so an existing file is
//! never cut short; a crash leaves the ticks so far in the temporary file. Without an
//! interactive terminal teleop stops before it touches `-o`.

use super::simargs::{parse_goal, parse_pose, parse_ticks};
use crate::output::{self, Output};
use anyhow::Context;
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Color;
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::canvas::{Canvas, Circle, Line as Segment, Points};
use ratatui::widgets::{Block, Paragraph};
use ratatui::Frame;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use trp_learn::rosbag::write::{is_mcap_name, RawOutput, Tick};
use trp_runtime::{Action, Point, Pose};
use trp_sim::demo::Skill;
use trp_sim::eval::EpisodeRequest;
use trp_sim::{Sim, World};

#[derive(clap::Args)]
pub struct Args {
    /// A world file (YAML) or a ROS map_server YAML.
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// The raw trace to write: JSON Lines, or MCAP when the name ends in `.mcap` (the ROS
    /// messages of every tick and the world as a map, for Foxglove and `trp abstract`).
    #[arg(
        short = 'o',
        long = "output",
        alias = "out",
        value_name = "TRACE.jsonl|TRACE.mcap"
    )]
    pub out: PathBuf,
    /// Start pose `X,Y,THETA` (metres, metres, degrees) instead of a random free one.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub start: Option<Pose>,
    /// A goal `X,Y` to record in the trace (for demonstrating orient or goto).
    #[arg(long, value_parser = parse_goal, allow_hyphen_values = true)]
    pub goal: Option<Point>,
    /// Seed of the random start (when --start is not given), sensor noise and movers.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Stop recording after this many ticks (10 per second, 1 to 1000000).
    #[arg(long, value_parser = parse_ticks)]
    pub ticks: Option<u64>,
}

/// What a key press asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    Drive(Action),
    Quit,
}

/// The key bindings. In raw mode the terminal sends Ctrl-C as a key, not as SIGINT.
pub fn command_of(key: KeyEvent) -> Option<Command> {
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(key.code, KeyCode::Char('c' | 'd')).then_some(Command::Quit);
    }
    match key.code {
        KeyCode::Up => Some(Command::Drive(Action::GoFwd)),
        KeyCode::Down => Some(Command::Drive(Action::GoBackward)),
        KeyCode::Left => Some(Command::Drive(Action::TurnLeft)),
        KeyCode::Right => Some(Command::Drive(Action::TurnRight)),
        KeyCode::Char(' ') => Some(Command::Drive(Action::Stop)),
        KeyCode::Char('q') | KeyCode::Esc => Some(Command::Quit),
        _ => None,
    }
}

/// A teleoperation session: the simulator, the action being held, and the trace being written.
pub struct Session<W: Write> {
    pub sim: Sim,
    pub action: Action,
    writer: RawOutput<W>,
}

impl<W: Write> Session<W> {
    /// A session recording JSON Lines to `out`.
    #[cfg(test)]
    pub fn new(sim: Sim, out: W) -> Self {
        Self::with_output(
            sim,
            RawOutput::Jsonl(trp_learn::trace::RawTraceWriter::new(out)),
        )
    }

    /// A session recording to `writer` (JSON Lines or MCAP).
    pub fn with_output(sim: Sim, writer: RawOutput<W>) -> Self {
        Session {
            sim,
            action: Action::Stop,
            writer,
        }
    }

    /// Record the current tick with the held action, then carry it out. The operator is no
    /// TRP: an MCAP tick has an empty rule chain.
    pub fn tick(&mut self) -> std::io::Result<()> {
        let tick = Tick {
            command: trp_sim::robot::velocity(self.action),
            chain: &[],
        };
        self.writer
            .write(&self.sim.record(Some(self.action)), tick)?;
        self.sim.step(self.action);
        Ok(())
    }

    /// End the trace (an MCAP file gets its summary) and give back the output.
    pub fn into_writer(self) -> std::io::Result<W> {
        self.writer.finish()
    }
}

/// Whether there is a terminal to draw on and to read keys from (crossterm reads them from
/// standard input when it is a terminal, else from `/dev/tty`).
fn has_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stdout().is_terminal()
        && (std::io::stdin().is_terminal()
            || std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open("/dev/tty")
                .is_ok())
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    output::refuse_same_file(&args.out, "-o", &[("--world", &args.world)])?;
    if !has_terminal() {
        anyhow::bail!(
            "trp teleop needs an interactive terminal: it draws the world and reads the arrow keys there (standard output is not a terminal, or there is no keyboard); {} is untouched",
            args.out.display()
        );
    }
    let world = Arc::new(World::load(&args.world)?);
    // A random start is drawn as `trp eval`'s run 0 of the same seed draws it (as `trp sim`).
    let (sim, _) = trp_sim::eval::start_episode(
        &world,
        &mut None,
        EpisodeRequest {
            start: args.start,
            goal: args.goal,
            ..EpisodeRequest::drawn(Skill::Wander, args.seed, 0)
        },
    )?;
    let mcap = is_mcap_name(&args.out);
    let map = mcap.then(|| super::sim::occupancy_map(&world));
    let output = RawOutput::new(Output::file(&args.out)?, mcap, map.as_ref())?;
    let mut session = Session::with_output(sim, output);
    // Registered before the terminal is taken over, so a signal at any moment after this ends
    // the session cleanly (restore, save) rather than killing the process in raw mode.
    let signal = Arc::new(AtomicUsize::new(0));
    for sig in [SIGINT, SIGTERM, SIGHUP] {
        signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize)
            .context("cannot install the signal handlers")?;
    }
    let mut terminal = ratatui::try_init().context("cannot take over the terminal")?;
    let result = drive(&mut terminal, &mut session, args.ticks, &signal);
    ratatui::restore();
    let (ticks, collisions) = (session.sim.tick(), session.sim.collisions().len());
    let ended_by = match result {
        Ok(ended_by) => ended_by,
        // Keep what was recorded, without replacing the target.
        Err(err) => {
            if ticks == 0 {
                return Err(err);
            }
            return Err(match session.into_writer()?.keep_partial() {
                Some(kept) => err.context(format!(
                    "the {ticks} ticks recorded are kept in {}; {} is unchanged",
                    kept.display(),
                    args.out.display()
                )),
                _ => err,
            });
        }
    };
    session.into_writer()?.commit()?;
    eprintln!(
        "recorded {ticks} ticks ({collisions} collisions) to {}",
        args.out.display()
    );
    Ok(match ended_by {
        // As a shell reports a process ended by a signal: 128 + its number.
        Some(sig) => {
            eprintln!(
                "interrupted by {}: the recording is saved",
                signal_name(sig)
            );
            ExitCode::from(128u8.saturating_add(u8::try_from(sig).unwrap_or(0)))
        }
        None => ExitCode::SUCCESS,
    })
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// Run the session until a quit key, the tick limit or a signal (`Ok(Some(signal))`).
fn drive<W: Write>(
    terminal: &mut ratatui::DefaultTerminal,
    session: &mut Session<W>,
    max_ticks: Option<u64>,
    signal: &AtomicUsize,
) -> anyhow::Result<Option<i32>> {
    let period = Duration::from_millis(100);
    let mut next = Instant::now() + period;
    let caught = || match signal.load(Ordering::Relaxed) {
        0 => None,
        sig => Some(i32::try_from(sig).unwrap_or(SIGTERM)),
    };
    loop {
        if let Some(sig) = caught() {
            return Ok(Some(sig));
        }
        terminal.draw(|f| draw(f, session))?;
        // Read keys until the tick is due: the last one wins. Keys pending are read even when
        // drawing overran the tick (a slow terminal), so quitting is never starved.
        loop {
            if let Some(sig) = caught() {
                return Ok(Some(sig));
            }
            if !event::poll(next.saturating_duration_since(Instant::now()))? {
                break;
            }
            if let Event::Key(key) = event::read()? {
                if key.kind != KeyEventKind::Release {
                    match command_of(key) {
                        Some(Command::Quit) => return Ok(None),
                        Some(Command::Drive(a)) => session.action = a,
                        None => {}
                    }
                }
            }
            if Instant::now() >= next {
                break;
            }
        }
        // Behind schedule, the next tick is a period from now rather than a burst of catch-up
        // ticks the operator never saw.
        next = (next + period).max(Instant::now());
        session.tick()?;
        if max_ticks.is_some_and(|m| session.sim.tick() >= m) {
            return Ok(None);
        }
    }
}

/// Metres shown each side of the robot.
const VIEW: f64 = 6.0;

/// The largest view drawn, in terminal cells. Drawing and diffing a Braille canvas costs per
/// cell: on a 3000-column terminal an uncapped frame took seconds, and keys waited behind it.
const MAX_VIEW: (u16, u16) = (240, 80);

/// The centred part of the terminal that the view uses.
fn view_area(area: Rect) -> Rect {
    let (w, h) = (area.width.min(MAX_VIEW.0), area.height.min(MAX_VIEW.1));
    Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    }
}

fn draw<W: Write>(frame: &mut Frame, session: &Session<W>) {
    let [map_area, side] = Layout::horizontal([Constraint::Min(20), Constraint::Length(30)])
        .areas(view_area(frame.area()));
    let sim = &session.sim;
    let world = sim.world();
    let p = sim.pose();
    // Braille dots are about square (2 x 4 per cell, cells twice as tall as wide), so the
    // x span follows the area's shape to keep metres equal both ways.
    let inner_w = f64::from(map_area.width.saturating_sub(2).max(1)) * 2.0;
    let inner_h = f64::from(map_area.height.saturating_sub(2).max(1)) * 4.0;
    let half_x = VIEW * inner_w / inner_h;
    let (x0, x1, y0, y1) = (p.x - half_x, p.x + half_x, p.y - VIEW, p.y + VIEW);
    let mut cells = Vec::new();
    if let Some(g) = &world.grid {
        // Sample the map every 0.1 m (or cell) in view.
        let step = g.resolution.max(0.1);
        let mut y = y0;
        while y <= y1 {
            let mut x = x0;
            while x <= x1 {
                if g.blocked_at(Point { x, y }) {
                    cells.push((x, y));
                }
                x += step;
            }
            y += step;
        }
    }
    let scan = sim.scan();
    let hits: Vec<(f64, f64)> = (0..scan.ranges.len())
        .filter(|&i| scan.is_valid(i))
        .map(|i| {
            let a = p.theta + scan.angle(i);
            (
                p.x + scan.ranges[i] * a.cos(),
                p.y + scan.ranges[i] * a.sin(),
            )
        })
        .collect();
    let canvas = Canvas::default()
        .block(Block::bordered().title(format!(" {} ", world.name)))
        .marker(Marker::Braille)
        .x_bounds([x0, x1])
        .y_bounds([y0, y1])
        .paint(|ctx| {
            ctx.draw(&Points {
                coords: &cells,
                color: Color::DarkGray,
            });
            for s in world.walls.segments() {
                // Clip to the view ourselves: the canvas drops lines that leave it.
                if let Some((a, b)) = clip(s.a, s.b, (x0, x1, y0, y1)) {
                    ctx.draw(&Segment {
                        x1: a.x,
                        y1: a.y,
                        x2: b.x,
                        y2: b.y,
                        color: Color::White,
                    });
                }
            }
            ctx.draw(&Points {
                coords: &hits,
                color: Color::Red,
            });
            for m in sim.movers().iter().chain(sim.leader()) {
                ctx.draw(&Circle {
                    x: m.pos.x,
                    y: m.pos.y,
                    radius: m.spec.radius,
                    color: Color::Magenta,
                });
            }
            if let Some(g) = sim.goal() {
                ctx.draw(&Circle {
                    x: g.x,
                    y: g.y,
                    radius: 0.3,
                    color: Color::Green,
                });
            }
            ctx.draw(&Circle {
                x: p.x,
                y: p.y,
                radius: trp_sim::robot::RADIUS,
                color: Color::Cyan,
            });
            ctx.draw(&Segment {
                x1: p.x,
                y1: p.y,
                x2: p.x + 0.5 * p.theta.cos(),
                y2: p.y + 0.5 * p.theta.sin(),
                color: Color::Cyan,
            });
        });
    frame.render_widget(canvas, map_area);
    let text = vec![
        Line::from(format!("tick {}  t {:.1} s", sim.tick(), sim.time())),
        Line::from(format!("x {:.2}  y {:.2}", p.x, p.y)),
        Line::from(format!("theta {:.0} deg", p.theta.to_degrees())),
        Line::from(format!("action {}", session.action)),
        Line::from(format!("collisions {}", sim.collisions().len())),
        Line::from(format!(
            "rear {}",
            if sim.rear() { "blocked" } else { "clear" }
        )),
        Line::from(""),
        Line::from("up     go_fwd"),
        Line::from("down   go_backward"),
        Line::from("left   turn_left"),
        Line::from("right  turn_right"),
        Line::from("space  stop"),
        Line::from("q      quit and save"),
    ];
    frame.render_widget(
        Paragraph::new(text).block(Block::bordered().title(" teleop ")),
        side,
    );
}

/// The part of segment `a`-`b` inside the box `(x0, x1, y0, y1)` (Liang–Barsky).
fn clip(a: Point, b: Point, (x0, x1, y0, y1): (f64, f64, f64, f64)) -> Option<(Point, Point)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.x - x0),
        (dx, x1 - a.x),
        (-dy, a.y - y0),
        (dy, y1 - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    let at = |t: f64| Point {
        x: a.x + t * dx,
        y: a.y + t * dy,
    };
    (t0 <= t1).then(|| (at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn ctrl_c_and_ctrl_d_quit_other_control_keys_do_nothing() {
        let ctrl = |c| KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL);
        assert_eq!(command_of(ctrl('c')), Some(Command::Quit));
        assert_eq!(command_of(ctrl('d')), Some(Command::Quit));
        assert_eq!(command_of(ctrl('x')), None);
        // Ctrl with an arrow is not a drive command either.
        assert_eq!(
            command_of(KeyEvent::new(KeyCode::Up, KeyModifiers::CONTROL)),
            None
        );
    }

    #[test]
    fn the_view_is_capped_and_centred_on_huge_terminals() {
        let v = view_area(Rect::new(0, 0, 3000, 1000));
        assert_eq!((v.width, v.height), MAX_VIEW);
        assert_eq!(
            (v.x, v.y),
            ((3000 - MAX_VIEW.0) / 2, (1000 - MAX_VIEW.1) / 2)
        );
        let small = Rect::new(0, 0, 80, 24);
        assert_eq!(view_area(small), small);
    }

    #[test]
    fn arrows_space_and_q_map_to_the_primitive_actions() {
        assert_eq!(
            command_of(key(KeyCode::Up)),
            Some(Command::Drive(Action::GoFwd))
        );
        assert_eq!(
            command_of(key(KeyCode::Down)),
            Some(Command::Drive(Action::GoBackward))
        );
        assert_eq!(
            command_of(key(KeyCode::Left)),
            Some(Command::Drive(Action::TurnLeft))
        );
        assert_eq!(
            command_of(key(KeyCode::Right)),
            Some(Command::Drive(Action::TurnRight))
        );
        assert_eq!(
            command_of(key(KeyCode::Char(' '))),
            Some(Command::Drive(Action::Stop))
        );
        assert_eq!(command_of(key(KeyCode::Char('q'))), Some(Command::Quit));
        assert_eq!(command_of(key(KeyCode::Char('x'))), None);
    }

    #[test]
    fn walls_are_clipped_to_the_view() {
        let p = |x, y| Point { x, y };
        let view = (0.0, 10.0, 0.0, 10.0);
        assert_eq!(
            clip(p(-5.0, 5.0), p(15.0, 5.0), view),
            Some((p(0.0, 5.0), p(10.0, 5.0)))
        );
        assert_eq!(
            clip(p(2.0, 2.0), p(3.0, 3.0), view),
            Some((p(2.0, 2.0), p(3.0, 3.0)))
        );
        assert_eq!(clip(p(-5.0, -1.0), p(15.0, -1.0), view), None);
    }

    #[test]
    fn a_session_records_one_line_per_tick_with_the_held_action() {
        let world = Arc::new(
            World::load(
                &PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                    .join("../examples/worlds/cluttered.yaml"),
            )
            .unwrap(),
        );
        let start = Pose {
            x: 1.0,
            y: 6.0,
            theta: 0.0,
        };
        let sim = Sim::new(world, start, None, &mut trp_sim::rng::episode_rng(0, 0));
        let mut session = Session::new(sim, Vec::new());
        session.action = Action::GoFwd;
        session.tick().unwrap();
        session.tick().unwrap();
        session.action = Action::TurnLeft;
        session.tick().unwrap();
        let x_after = session.sim.pose().x;
        let text = String::from_utf8(session.into_writer().unwrap()).unwrap();
        let records: Vec<trp_runtime::trace::RawRecord> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let actions: Vec<_> = records.iter().map(|r| r.action).collect();
        assert_eq!(
            actions,
            [
                Some(Action::GoFwd),
                Some(Action::GoFwd),
                Some(Action::TurnLeft)
            ]
        );
        assert_eq!(records[0].t, 0.0);
        assert!(
            (records[2].pose.x - 1.08).abs() < 1e-9,
            "{}",
            records[2].pose.x
        );
        assert!((x_after - 1.08).abs() < 1e-9);
    }
}
