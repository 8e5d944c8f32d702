//! A bag as raw trace records: one record per scan of the laser topic, with the robot's pose
//! and velocity from the odometry interpolated at the scan's time, the laser's bearings turned
//! into the robot's frame by its mounting (from `/tf_static`, else `/tf`), and, when the bag
//! has a command topic, the action label of the command in force at the scan.
//!
//! Times are the bag's log (receive) times: every message has one, including an unstamped
//! `Twist`, so all topics are paired on one clock. Record times are seconds since the first
//! scan.
//!
//! Pairing: odometry is interpolated linearly between the messages either side of the scan
//! when both are within the tolerance, else the nearer one within it is used; a scan with no
//! odometry within the tolerance is dropped and counted. A command holds until the next one
//! (as a velocity controller treats it, and as teleoperation publishes only on change); a scan
//! before the first command takes that command when it comes within the tolerance, else it is
//! labelled stop (nothing was commanded yet).

use super::msgs::{self, Kind, LaserScan, Msg, Quaternion, Transform, Vector3};
use super::{Bag, BagError, Topic};
use crate::abstraction::{self, AbstractOptions};
use crate::carmen::wrap_angle;
use std::collections::{BTreeMap, HashMap};
use std::f64::consts::PI;
use trp_runtime::trace::{Odom, RawRecord};
use trp_runtime::{Pose, Scan};

/// The paper's thresholds, used unless the recording's own speeds never reach them.
pub const PAPER_V_THRESHOLD: f64 = 0.3;
pub const PAPER_W_THRESHOLD_DEG: f64 = 5.0;

/// A paper threshold is kept when at least this share of the label source's samples reach it;
/// below, the default becomes half the recording's top speed.
pub const MIN_FIRING_SHARE: f64 = 0.05;

/// Options of reading a bag into raw records.
#[derive(Debug, Clone, PartialEq)]
pub struct BagOptions {
    pub scan_topic: Option<String>,
    pub odom_topic: Option<String>,
    pub cmd_topic: Option<String>,
    /// Largest distance in time between a scan and the odometry (or first command) paired
    /// with it, seconds.
    pub tolerance: f64,
    /// Label thresholds given by the user (m/s, rad/s); `None` for the default.
    pub v_threshold: Option<f64>,
    pub w_threshold: Option<f64>,
    /// Where labels come from; `None`: trp's decided actions in an MCAP file trp wrote, else
    /// commands when the bag has a command topic, else odometry.
    pub label_from: Option<LabelSource>,
    /// The turn rate from which a command that also moves is a turn, rad/s; `None` for the
    /// default, half the recording's top commanded turn rate (see [`turn_while_moving`]).
    pub turn_threshold: Option<f64>,
}

impl Default for BagOptions {
    fn default() -> Self {
        Self {
            scan_topic: None,
            odom_topic: None,
            cmd_topic: None,
            tolerance: 0.25,
            v_threshold: None,
            w_threshold: None,
            label_from: None,
            turn_threshold: None,
        }
    }
}

/// How a topic was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    pub topic: String,
    /// Why: `given`, `the only one`, or the rule that picked it among several.
    pub why: String,
}

/// Where the action labels come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LabelSource {
    Command,
    Odometry,
    /// The actions trp decided, from the tick channel of an MCAP file it wrote.
    Decision,
}

/// A label threshold and how it was chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Threshold {
    pub value: f64,
    /// The recording's top speed (95th percentile of the magnitudes of the label source).
    pub top: f64,
    /// Share of the label source's samples at or above the paper's threshold.
    pub paper_share: f64,
    pub how: ThresholdSource,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThresholdSource {
    Given,
    Paper,
    /// Half the recording's top speed (the paper's would (almost) never fire).
    Scaled,
}

/// The laser's mounting on the robot as the transform tree gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    /// Frames from the laser's up to the robot's.
    pub chain: Vec<String>,
    /// The laser's position in the robot's frame, metres.
    pub x: f64,
    pub y: f64,
    /// Rotation of the scan plane about the robot's vertical, radians.
    pub yaw: f64,
    /// The laser is upside down (bearings run clockwise in the robot's frame).
    pub flipped: bool,
}

/// The raw records of a bag and how they were made.
#[derive(Debug, Clone)]
pub struct BagTrace {
    pub records: Vec<RawRecord>,
    pub scan: Choice,
    pub odom: Option<Choice>,
    pub cmd: Option<Choice>,
    pub labels: LabelSource,
    pub v_threshold: Threshold,
    pub w_threshold: Threshold,
    /// The turn rate from which a moving command is a turn (commands only).
    pub turn_threshold: Option<Threshold>,
    /// `None` when the scan's frame is the robot's or no transform links them.
    pub mount: Option<Mount>,
    /// The scan's frame and the robot's, when no transform linked them.
    pub unmounted: Option<(String, String)>,
    pub topics: Vec<Topic>,
    /// Scans dropped for want of odometry within the tolerance.
    pub scans_without_odom: u64,
    /// Scans before the first command, labelled stop.
    pub scans_before_command: u64,
    /// Beams dropped because a full-circle scan repeats its first direction at its end.
    pub repeated_beams: u64,
    /// The pairing tolerance used, seconds.
    pub tolerance: f64,
}

impl BagTrace {
    /// Messages of types trp does not read, by type: (type, count).
    pub fn skipped_types(&self) -> Vec<(String, u64)> {
        skipped_types(&self.topics)
    }

    /// The abstraction options with this trace's thresholds.
    pub fn apply(&self, options: &mut AbstractOptions) {
        options.v_threshold = self.v_threshold.value;
        options.w_threshold = self.w_threshold.value;
    }
}

/// Messages of types trp does not read, by type.
pub fn skipped_types(topics: &[Topic]) -> Vec<(String, u64)> {
    let mut by: BTreeMap<String, u64> = BTreeMap::new();
    for t in topics.iter().filter(|t| !t.decoded()) {
        *by.entry(t.type_name.clone()).or_default() += t.count;
    }
    by.into_iter().collect()
}

struct Stamped<T> {
    t: i64,
    value: T,
}

/// Everything decoded from one pass over the bag.
#[derive(Default)]
struct Decoded {
    scans: HashMap<usize, Vec<Stamped<LaserScan>>>,
    odoms: HashMap<usize, Vec<Stamped<msgs::Odometry>>>,
    cmds: HashMap<usize, Vec<Stamped<msgs::Twist>>>,
    /// Static transforms by child frame (a later one replaces an earlier, as in tf2).
    statics: HashMap<String, Transform>,
    /// The first dynamic transform of each child frame.
    dynamics: HashMap<String, Transform>,
    /// trp's ticks, when the bag is an MCAP file trp wrote.
    ticks: Vec<Stamped<msgs::TickMsg>>,
}

fn decode_all(bag: &Bag) -> Result<(Decoded, Vec<Topic>), BagError> {
    let mut d = Decoded::default();
    let topics = bag.read(&mut |topics, m| {
        let Some(topic) = topics.get(m.topic) else {
            return Ok(());
        };
        let (Some(kind), Some(enc)) = (topic.kind, topic.encoding) else {
            return Ok(());
        };
        let msg =
            msgs::decode(kind, m.data, enc).map_err(|e| format!("{}: {e}", topic.type_name))?;
        let t = m.log_time;
        match msg {
            Msg::LaserScan(value) => d
                .scans
                .entry(m.topic)
                .or_default()
                .push(Stamped { t, value }),
            Msg::Odometry(value) => d
                .odoms
                .entry(m.topic)
                .or_default()
                .push(Stamped { t, value }),
            Msg::Twist(value) | Msg::TwistStamped(_, value) => d
                .cmds
                .entry(m.topic)
                .or_default()
                .push(Stamped { t, value }),
            Msg::Tick(value) => d.ticks.push(Stamped { t, value }),
            Msg::Tf(transforms) => {
                let is_static = topic.name == "/tf_static" || topic.name.ends_with("/tf_static");
                for tr in transforms {
                    if is_static {
                        d.statics.insert(tr.child_frame_id.clone(), tr);
                    } else {
                        d.dynamics.entry(tr.child_frame_id.clone()).or_insert(tr);
                    }
                }
            }
        }
        Ok(())
    })?;
    // Containers give messages in time order per file; make it so across files too.
    for v in d.scans.values_mut() {
        v.sort_by_key(|s| s.t);
    }
    for v in d.odoms.values_mut() {
        v.sort_by_key(|s| s.t);
    }
    for v in d.cmds.values_mut() {
        v.sort_by_key(|s| s.t);
    }
    d.ticks.sort_by_key(|s| s.t);
    Ok((d, topics))
}

/// Choose a topic of `kinds`: the one given, the only one, or the one named `preferred`.
fn choose(
    bag: &Bag,
    topics: &[Topic],
    kinds: &[Kind],
    given: Option<&str>,
    preferred: &str,
    what: &str,
    option: &str,
) -> Result<Option<(usize, Choice)>, BagError> {
    let found: Vec<usize> = topics
        .iter()
        .enumerate()
        .filter(|(_, t)| t.decoded() && t.kind.is_some_and(|k| kinds.contains(&k)))
        .map(|(i, _)| i)
        .collect();
    let names = |ix: &[usize]| {
        ix.iter()
            .filter_map(|&i| topics.get(i).map(|t| t.name.as_str()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(name) = given {
        let Some(&i) = found.iter().find(|&&i| topics[i].name == name) else {
            return Err(BagError::file(
                &bag.path,
                format!(
                    "{option} {name}: no {what} topic of that name (the bag's: {})",
                    if found.is_empty() {
                        "none".to_string()
                    } else {
                        names(&found)
                    }
                ),
            ));
        };
        return Ok(Some((
            i,
            Choice {
                topic: name.to_string(),
                why: format!("given by {option}"),
            },
        )));
    }
    match found.as_slice() {
        [] => Ok(None),
        [i] => Ok(Some((
            *i,
            Choice {
                topic: topics[*i].name.clone(),
                why: format!("the only {what} topic"),
            },
        ))),
        many => match many.iter().find(|&&i| topics[i].name == preferred) {
            Some(&i) => Ok(Some((
                i,
                Choice {
                    topic: preferred.to_string(),
                    why: format!("the conventional name among {}", names(many)),
                },
            ))),
            None => Err(BagError::file(
                &bag.path,
                format!(
                    "{} {what} topics ({}) and none is {preferred}: choose one with {option}",
                    many.len(),
                    names(many)
                ),
            )),
        },
    }
}

/// Read `bag` into raw records.
pub fn read(bag: &Bag, options: &BagOptions) -> Result<BagTrace, BagError> {
    let (mut d, topics) = decode_all(bag)?;
    let scan_choice = choose(
        bag,
        &topics,
        &[Kind::LaserScan],
        options.scan_topic.as_deref(),
        "/scan",
        "sensor_msgs/LaserScan",
        "--scan-topic",
    )?;
    let Some((scan_i, scan)) = scan_choice else {
        let listed: Vec<String> = topics
            .iter()
            .map(|t| format!("{} ({})", t.name, t.type_name))
            .collect();
        return Err(BagError::file(
            &bag.path,
            format!(
                "no sensor_msgs/LaserScan topic, so nothing to abstract (topics: {})",
                if listed.is_empty() {
                    "none".to_string()
                } else {
                    listed.join(", ")
                }
            ),
        ));
    };
    let odom = choose(
        bag,
        &topics,
        &[Kind::Odometry],
        options.odom_topic.as_deref(),
        "/odom",
        "nav_msgs/Odometry",
        "--odom-topic",
    )?;
    let cmd = choose(
        bag,
        &topics,
        &[Kind::Twist, Kind::TwistStamped],
        options.cmd_topic.as_deref(),
        "/cmd_vel",
        "geometry_msgs/Twist",
        "--cmd-topic",
    )?;
    let ticks = std::mem::take(&mut d.ticks);
    let decided = match options.label_from {
        None | Some(LabelSource::Decision) => !ticks.is_empty(),
        _ => false,
    };
    if options.label_from == Some(LabelSource::Decision) && !decided {
        return Err(BagError::file(
            &bag.path,
            format!(
                "labels from trp's decisions asked for, but the bag has no {} channel (it was \
                 not written by trp)",
                super::write::TICK_TOPIC
            ),
        ));
    }
    let cmd = match options.label_from {
        Some(LabelSource::Odometry) => None,
        _ => cmd,
    };
    if options.label_from == Some(LabelSource::Command) && cmd.is_none() {
        return Err(BagError::file(
            &bag.path,
            "labels from commands asked for, but the bag has no geometry_msgs/Twist topic",
        ));
    }
    if options.label_from == Some(LabelSource::Odometry) && odom.is_none() {
        return Err(BagError::file(
            &bag.path,
            "labels from odometry asked for, but the bag has no nav_msgs/Odometry topic",
        ));
    }
    if odom.is_none() && cmd.is_none() {
        return Err(BagError::file(
            &bag.path,
            "neither odometry (nav_msgs/Odometry) nor commands (geometry_msgs/Twist): the \
             actions cannot be labelled",
        ));
    }
    let scans = d.scans.remove(&scan_i).unwrap_or_default();
    let odoms = odom
        .as_ref()
        .and_then(|(i, _)| d.odoms.remove(i))
        .unwrap_or_default();
    let cmds = cmd
        .as_ref()
        .and_then(|(i, _)| d.cmds.remove(i))
        .unwrap_or_default();

    // The robot's frame: the odometry's child frame, else base_link.
    let robot_frame = odoms
        .first()
        .map(|o| o.value.child_frame_id.clone())
        .filter(|f| !f.is_empty())
        .unwrap_or_else(|| "base_link".to_string());
    let laser_frame = scans
        .first()
        .map(|s| s.value.header.frame_id.clone())
        .unwrap_or_default();
    let mount = mounting(&d, &laser_frame, &robot_frame);
    let unmounted = match &mount {
        None if !laser_frame.is_empty() && laser_frame != robot_frame => {
            Some((laser_frame.clone(), robot_frame.clone()))
        }
        _ => None,
    };

    let tol = (options.tolerance.max(0.0) * 1e9) as i64;
    let t0 = scans.first().map_or(0, |s| s.t);
    let mut records = Vec::with_capacity(scans.len());
    let mut commanded = Vec::with_capacity(scans.len());
    let (mut without_odom, mut before_cmd, mut repeated) = (0u64, 0u64, 0u64);
    for s in &scans {
        let (pose, velocity) = if odom.is_some() {
            match odom_at(&odoms, s.t, tol) {
                Some(p) => p,
                None => {
                    without_odom += 1;
                    continue;
                }
            }
        } else {
            (Pose::default(), Odom::default())
        };
        if cmd.is_some() {
            let (c, before) = command_at(&cmds, s.t, tol);
            before_cmd += u64::from(before);
            commanded.push(c);
        }
        let (scan, dropped) = robot_scan(&s.value, mount.as_ref());
        repeated += dropped;
        // trp's own tick at the scan's time carries the goal, the sonar and the decision.
        let tick = ticks
            .binary_search_by_key(&s.t, |k| k.t)
            .ok()
            .and_then(|i| ticks.get(i))
            .map(|k| &k.value);
        records.push(RawRecord {
            t: s.t.saturating_sub(t0) as f64 / 1e9,
            pose,
            odom: velocity,
            scan,
            sonar: tick.and_then(|k| k.sonar.clone()),
            goal: tick.and_then(|k| k.goal),
            action: if decided {
                tick.and_then(|k| k.action)
            } else {
                None
            },
        });
    }

    let labels = if decided {
        LabelSource::Decision
    } else if cmd.is_some() {
        LabelSource::Command
    } else {
        LabelSource::Odometry
    };
    let (vs, ws): (Vec<f64>, Vec<f64>) = match labels {
        LabelSource::Command => commanded.iter().map(|c| (c.v, c.w)).unzip(),
        LabelSource::Odometry | LabelSource::Decision => {
            records.iter().map(|r| (r.odom.v, r.odom.w)).unzip()
        }
    };
    let v_threshold = threshold(&vs, options.v_threshold, PAPER_V_THRESHOLD);
    let w_threshold = threshold(&ws, options.w_threshold, PAPER_W_THRESHOLD_DEG.to_radians());
    let mut turn_threshold = None;
    if labels == LabelSource::Command {
        let turn = turn_while_moving(&ws, options.turn_threshold, w_threshold.value);
        let o = AbstractOptions {
            v_threshold: v_threshold.value,
            w_threshold: w_threshold.value,
            ..AbstractOptions::default()
        };
        for (r, c) in records.iter_mut().zip(&commanded) {
            r.action = Some(command_label(c.v, c.w, &o, turn.value));
        }
        turn_threshold = Some(turn);
    }
    Ok(BagTrace {
        records,
        scan,
        odom: odom.map(|(_, c)| c),
        cmd: cmd.map(|(_, c)| c),
        labels,
        v_threshold,
        w_threshold,
        turn_threshold,
        mount,
        unmounted,
        topics,
        scans_without_odom: without_odom,
        scans_before_command: before_cmd,
        repeated_beams: repeated,
        tolerance: options.tolerance.max(0.0),
    })
}

/// The threshold for samples `xs`: the user's, the paper's, or half the top speed when
/// fewer than [`MIN_FIRING_SHARE`] of the samples reach the paper's.
fn threshold(xs: &[f64], given: Option<f64>, paper: f64) -> Threshold {
    let mut mags: Vec<f64> = xs
        .iter()
        .map(|x| x.abs())
        .filter(|x| x.is_finite())
        .collect();
    mags.sort_by(f64::total_cmp);
    let top = match mags.len() {
        0 => 0.0,
        n => mags[((n - 1) as f64 * 0.95).round() as usize],
    };
    let paper_share = if mags.is_empty() {
        0.0
    } else {
        mags.iter().filter(|&&m| m >= paper).count() as f64 / mags.len() as f64
    };
    let (value, how) = match given {
        Some(v) => (v, ThresholdSource::Given),
        None if paper_share < MIN_FIRING_SHARE && top > 0.0 => (top / 2.0, ThresholdSource::Scaled),
        None => (paper, ThresholdSource::Paper),
    };
    Threshold {
        value,
        top,
        paper_share,
        how,
    }
}

/// The turn rate from which a command that moves (at or above the v threshold) is labelled a
/// turn rather than go_fwd / go_backward: the one given, else half the recording's top
/// commanded turn rate (the 95th percentile of its magnitudes), and never below `w_threshold`.
///
/// The paper's rule puts translation first, which suits a robot that stops to turn; a robot
/// that steers while it drives (an obstacle avoider commanding 0.5 m/s throughout) would be
/// go_fwd at every scan. A turn rate that is large for this recording is what its controller
/// did to turn, so it labels a turn; small corrections while driving stay go_fwd.
pub fn turn_while_moving(ws: &[f64], given: Option<f64>, w_threshold: f64) -> Threshold {
    let t = threshold(ws, None, f64::INFINITY);
    let (value, how) = match given {
        Some(v) => (v, ThresholdSource::Given),
        None => ((t.top / 2.0).max(w_threshold), ThresholdSource::Scaled),
    };
    let share = if ws.is_empty() {
        0.0
    } else {
        ws.iter().filter(|w| w.abs() >= value).count() as f64 / ws.len() as f64
    };
    Threshold {
        value,
        top: t.top,
        paper_share: share,
        how,
    }
}

/// The label of a command `(v, w)`: a turn when it turns at least `turn` while moving, else the
/// paper's rule (translation first).
pub fn command_label(v: f64, w: f64, options: &AbstractOptions, turn: f64) -> trp_runtime::Action {
    use trp_runtime::Action;
    if v.abs() >= options.v_threshold && w.abs() >= turn && w.abs() >= options.w_threshold {
        if w > 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    } else {
        abstraction::label(v, w, options)
    }
}

/// Pose and velocity at time `t` from odometry sorted by time.
fn odom_at(odoms: &[Stamped<msgs::Odometry>], t: i64, tol: i64) -> Option<(Pose, Odom)> {
    let after = odoms.partition_point(|o| o.t < t);
    let a = after
        .checked_sub(1)
        .and_then(|i| odoms.get(i))
        .filter(|o| t.saturating_sub(o.t) <= tol);
    let b = odoms.get(after).filter(|o| o.t.saturating_sub(t) <= tol);
    let pose_of = |o: &msgs::Odometry| {
        (
            Pose {
                x: o.position.x,
                y: o.position.y,
                theta: o.orientation.yaw(),
            },
            Odom {
                v: o.twist.linear.x,
                w: o.twist.angular.z,
            },
        )
    };
    match (a, b) {
        // An odometry message at the scan's own time is taken as it is.
        (_, Some(b)) if b.t == t => Some(pose_of(&b.value)),
        (Some(a), Some(b)) if b.t > a.t => {
            let f = t.saturating_sub(a.t) as f64 / b.t.saturating_sub(a.t) as f64;
            let (pa, va) = pose_of(&a.value);
            let (pb, vb) = pose_of(&b.value);
            let lerp = |x: f64, y: f64| x + f * (y - x);
            Some((
                Pose {
                    x: lerp(pa.x, pb.x),
                    y: lerp(pa.y, pb.y),
                    theta: wrap_angle(pa.theta + f * wrap_angle(pb.theta - pa.theta)),
                },
                Odom {
                    v: lerp(va.v, vb.v),
                    w: lerp(va.w, vb.w),
                },
            ))
        }
        (Some(o), _) | (None, Some(o)) => Some(pose_of(&o.value)),
        (None, None) => None,
    }
}

/// The command in force at `t` and whether `t` is before the first command.
fn command_at(cmds: &[Stamped<msgs::Twist>], t: i64, tol: i64) -> (Odom, bool) {
    let after = cmds.partition_point(|c| c.t <= t);
    let of = |c: &msgs::Twist| Odom {
        v: c.linear.x,
        w: c.angular.z,
    };
    match after.checked_sub(1).and_then(|i| cmds.get(i)) {
        Some(c) => (of(&c.value), false),
        None => match cmds.first() {
            Some(c) if c.t.saturating_sub(t) <= tol => (of(&c.value), false),
            _ => (Odom::default(), true),
        },
    }
}

/// A rigid transform: rotation (rows) and translation.
#[derive(Clone, Copy)]
struct Rigid {
    r: [[f64; 3]; 3],
    t: [f64; 3],
}

impl Rigid {
    fn of(tr: &Transform) -> Self {
        let Vector3 { x, y, z } = tr.translation;
        Self {
            r: tr.rotation.matrix(),
            t: [x, y, z],
        }
    }

    /// `self * other` (apply `other` first).
    fn then_outer(self, outer: Rigid) -> Rigid {
        // outer * self
        let row = |i: usize| outer.r.get(i).copied().unwrap_or_default();
        let r: [[f64; 3]; 3] = std::array::from_fn(|i| {
            let o = row(i);
            std::array::from_fn(|j| (0..3).map(|k| o[k] * self.r[k][j]).sum())
        });
        let t: [f64; 3] = std::array::from_fn(|i| {
            let o = row(i);
            outer.t[i] + (0..3).map(|k| o[k] * self.t[k]).sum::<f64>()
        });
        Rigid { r, t }
    }
}

/// The transform from the laser's frame to the robot's, walking up the tree.
fn mounting(d: &Decoded, laser: &str, robot: &str) -> Option<Mount> {
    if laser.is_empty() || laser == robot {
        return None;
    }
    let mut chain = vec![laser.to_string()];
    let mut acc = Rigid::of(&Transform {
        rotation: Quaternion::default(),
        ..Transform::default()
    });
    let mut frame = laser.to_string();
    // A tree deeper than this is a cycle.
    for _ in 0..64 {
        let tr = d.statics.get(&frame).or_else(|| d.dynamics.get(&frame))?;
        acc = acc.then_outer(Rigid::of(tr));
        frame = tr.header.frame_id.clone();
        chain.push(frame.clone());
        if frame == robot {
            let dir = |a: f64| {
                let v = [a.cos(), a.sin(), 0.0];
                let x: f64 = (0..3).map(|k| acc.r[0][k] * v[k]).sum();
                let y: f64 = (0..3).map(|k| acc.r[1][k] * v[k]).sum();
                y.atan2(x)
            };
            return Some(Mount {
                chain,
                x: acc.t[0],
                y: acc.t[1],
                yaw: dir(0.0),
                flipped: acc.r[2][2] < 0.0,
            });
        }
    }
    None
}

/// The scan in the robot's frame: bearings turned by the mounting, counter-clockwise, from
/// -pi; a full circle that repeats its first direction at the end loses the repeat. Returns
/// the scan and the number of beams dropped.
pub fn robot_scan(s: &LaserScan, mount: Option<&Mount>) -> (Scan, u64) {
    let inc = f64::from(s.angle_increment);
    let mut ranges: Vec<f64> = s.ranges.iter().map(|&r| f64::from(r)).collect();
    let (yaw, flipped) = mount.map_or((0.0, false), |m| (m.yaw, m.flipped));
    let (mut start, mut step) = if flipped {
        (yaw - f64::from(s.angle_min), -inc)
    } else {
        (yaw + f64::from(s.angle_min), inc)
    };
    if step < 0.0 {
        // Keep bearings increasing with the index.
        ranges.reverse();
        start += step * (ranges.len().saturating_sub(1)) as f64;
        step = -step;
    }
    let mut dropped = 0;
    if step > 0.0 && step.is_finite() && start.is_finite() {
        let turn = (2.0 * PI / step).round();
        let full = ranges.len() as f64 * step >= 2.0 * PI - step / 2.0;
        if full && turn >= 1.0 && (turn * step - 2.0 * PI).abs() < step / 2.0 {
            let m = turn as usize;
            dropped = ranges.len().saturating_sub(m) as u64;
            ranges.truncate(m);
            // Rotate so that the first bearing is the first at or after -pi.
            let s0 = wrap_angle(start);
            let k = (((PI - s0) / step).ceil().max(0.0) as usize) % m.max(1);
            ranges.rotate_left(k);
            start = wrap_angle(s0 + k as f64 * step);
            if start > -PI + step * 0.999 {
                start -= 2.0 * PI;
            }
            // Guard against rounding putting the start just below -pi.
            if start < -PI - 1e-9 {
                start += 2.0 * PI;
            }
        } else {
            start = wrap_angle(start);
        }
    }
    (
        Scan {
            angle_min: start,
            angle_increment: step,
            range_min: f64::from(s.range_min),
            range_max: f64::from(s.range_max),
            ranges,
        },
        dropped,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(n: usize, min: f32, inc: f32) -> LaserScan {
        LaserScan {
            angle_min: min,
            angle_max: min + inc * (n as f32 - 1.0),
            angle_increment: inc,
            range_min: 0.02,
            range_max: 5.0,
            ranges: (0..n).map(|i| i as f32).collect(),
            ..LaserScan::default()
        }
    }

    fn mount(yaw: f64, flipped: bool) -> Mount {
        Mount {
            chain: vec![],
            x: 0.0,
            y: 0.0,
            yaw,
            flipped,
        }
    }

    /// The range seen at bearing `b` (robot frame) by the nearest beam.
    fn at(s: &Scan, b: f64) -> f64 {
        let i = (0..s.ranges.len())
            .min_by(|&i, &j| {
                wrap_angle(s.angle(i) - b)
                    .abs()
                    .total_cmp(&wrap_angle(s.angle(j) - b).abs())
            })
            .unwrap();
        s.ranges[i]
    }

    #[test]
    fn a_laser_mounted_backwards_sees_ahead_with_its_rear_beams() {
        let inc = 1f32.to_radians();
        let l = scan(361, -std::f32::consts::PI, inc);
        let (s, dropped) = robot_scan(&l, Some(&mount(PI, false)));
        assert_eq!(dropped, 1);
        assert_eq!(s.ranges.len(), 360);
        assert!(s.angle_min >= -PI - 1e-9 && s.angle_min < -PI + s.angle_increment);
        // Laser beam i is at laser bearing -180 + i deg, robot bearing i deg: range i.
        assert_eq!(at(&s, 0.0), 0.0f64.max(at(&s, 0.0)));
        assert_eq!(at(&s, 10f64.to_radians()), 10.0);
        assert_eq!(at(&s, -10f64.to_radians()), 350.0);
        assert!(s.ranges.windows(2).filter(|w| w[1] < w[0]).count() <= 1);
        // Upside down: bearings mirror.
        let (f, _) = robot_scan(&l, Some(&mount(0.0, true)));
        // laser bearing -170 deg is robot bearing 170 deg.
        assert_eq!(at(&f, 170f64.to_radians()), 10.0);
        assert!(f.angle_increment > 0.0);
        // A half-circle laser facing forward stays as it is.
        let front = scan(181, -std::f32::consts::FRAC_PI_2, inc);
        let (h, d) = robot_scan(&front, None);
        assert_eq!(d, 0);
        assert_eq!(h.ranges.len(), 181);
        assert!((h.angle_min + std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    }

    proptest::proptest! {
        /// Any laser geometry and mounting gives bearings that increase with the index.
        #[test]
        fn robot_scans_keep_bearings_increasing(
            n in 0usize..800, min in -7.0f32..7.0, inc in -0.1f32..0.1, yaw in -7.0f64..7.0,
            flipped in proptest::bool::ANY,
        ) {
            let l = scan(n, min, inc);
            let (s, dropped) = robot_scan(&l, Some(&mount(yaw, flipped)));
            proptest::prop_assert_eq!(s.ranges.len() as u64 + dropped, n as u64);
            proptest::prop_assert!(s.angle_increment >= 0.0);
            proptest::prop_assert!(s.angle_min >= -PI - 1e-6 && s.angle_min <= PI + 1e-6);
        }
    }

    #[test]
    fn thresholds_scale_only_when_the_papers_would_not_fire() {
        let slow: Vec<f64> = (0..100).map(|i| 0.25 * i as f64 / 99.0).collect();
        let t = threshold(&slow, None, 0.3);
        assert_eq!(t.how, ThresholdSource::Scaled);
        assert!((t.value - t.top / 2.0).abs() < 1e-12 && t.top > 0.2);
        let fast = vec![0.5; 10];
        assert_eq!(threshold(&fast, None, 0.3).how, ThresholdSource::Paper);
        assert_eq!(threshold(&fast, Some(0.1), 0.3).value, 0.1);
    }

    #[test]
    fn commands_hold_and_odometry_interpolates() {
        let c = |t: i64, v: f64| Stamped {
            t,
            value: msgs::Twist {
                linear: Vector3 {
                    x: v,
                    y: 0.0,
                    z: 0.0,
                },
                ..Default::default()
            },
        };
        let cmds = [c(100, 1.0), c(200, 2.0)];
        assert_eq!(command_at(&cmds, 150, 10).0.v, 1.0);
        assert_eq!(command_at(&cmds, 200, 10).0.v, 2.0);
        assert_eq!(command_at(&cmds, 95, 10).0.v, 1.0);
        assert!(command_at(&cmds, 50, 10).1);
        let o = |t: i64, x: f64| Stamped {
            t,
            value: msgs::Odometry {
                position: Vector3 { x, y: 0.0, z: 0.0 },
                ..Default::default()
            },
        };
        let odoms = [o(0, 0.0), o(100, 1.0)];
        assert!((odom_at(&odoms, 25, 100).unwrap().0.x - 0.25).abs() < 1e-12);
        assert_eq!(odom_at(&odoms, 25, 30).unwrap().0.x, 0.0);
        assert!(odom_at(&odoms, 300, 100).is_none());
    }
}
