//! Abstraction: raw trace records to high-level records (State + action), the core of
//! `trp abstract` (the paper's Sec. IV-V).
//!
//! For each record: landmarks from the laser scan ([`trp_runtime::landmarks`], with the
//! clusters seen to move since the scan half a second before marked by
//! [`trp_runtime::tracker`], compensated by the records' poses), the rear
//! obstacle flag, the goal, and the action label. The label is the demonstrator's recorded
//! action when the record has one (unless [`AbstractOptions::relabel`]), else it comes from the
//! odometry smoothed over a centred time window: the mean `v` and `w` of the records within
//! `window / 2` seconds either side, then go_fwd / go_backward at `|v| >= v_threshold`, else
//! turn_left / turn_right at `|w| >= w_threshold`, else stop. The window needs records from
//! the future, so [`Abstractor`] holds back records for half a window and [`Abstractor::finish`]
//! releases the rest. A record whose time goes back (a new episode, or a bad timestamp) or is
//! not finite ends the window: the records before it are labelled among themselves, so one odd
//! time cannot drag the labels of the records around it.

use std::collections::VecDeque;
use trp_runtime::landmarks::LandmarkParams;
use trp_runtime::trace::{RawRecord, TraceRecord};
use trp_runtime::tracker::Tracker;
use trp_runtime::{Action, LandmarkKind, Point, Scan, State};

/// Options of the abstraction, with the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct AbstractOptions {
    /// Forward speed at or above which the robot moves, m/s. Default 0.3 (the paper).
    pub v_threshold: f64,
    /// Turn rate at or above which the robot turns, rad/s. Default 5 deg/s (the paper).
    pub w_threshold: f64,
    /// Width of the centred smoothing window, seconds. Default 1.0; 0 labels each record
    /// from its own odometry.
    pub window: f64,
    /// The goal of every state, overriding the records' goals.
    pub goal: Option<Point>,
    /// An obstacle behind the robot nearer than this to its centre sets `rear`, metres.
    /// Default 0.55 (the simulator's: 0.3 m from the surface of a robot 0.25 m in radius).
    pub rear_distance: f64,
    /// Label from odometry even when the records hold the demonstrator's action.
    pub relabel: bool,
    pub landmarks: LandmarkParams,
}

impl Default for AbstractOptions {
    fn default() -> Self {
        Self {
            v_threshold: 0.3,
            w_threshold: 5f64.to_radians(),
            window: 1.0,
            goal: None,
            rear_distance: 0.55,
            relabel: false,
            landmarks: LandmarkParams::default(),
        }
    }
}

/// The action label of smoothed odometry `v` (m/s) and `w` (rad/s).
pub fn label(v: f64, w: f64, options: &AbstractOptions) -> Action {
    if v.abs() >= options.v_threshold {
        if v > 0.0 {
            Action::GoFwd
        } else {
            Action::GoBackward
        }
    } else if w.abs() >= options.w_threshold {
        if w > 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    } else {
        Action::Stop
    }
}

/// Whether an obstacle is close behind the robot.
///
/// The sonar ring of a raw trace covers the back half of the robot, as the simulator's does:
/// transducer `i` of `n` faces `pi/2 + pi * i / (n - 1)` (from the left side round the back to
/// the right side; a single one faces straight back). The rear-facing ones are those less than
/// 45 degrees from straight back (the diagonal ones see the side walls of a corridor). Without
/// sonar the laser is used where it covers that sector (360-degree scans), else false.
/// Distances are from the robot's centre.
pub fn rear_obstacle(scan: &Scan, sonar: Option<&[f64]>, options: &AbstractOptions) -> bool {
    // One definition, in the runtime, shared with the standalone controller (`trp build`).
    trp_runtime::tracker::rear_obstacle(scan, sonar, options.rear_distance)
}

/// Most records held back for the window, and most kept behind for it: far more than any real
/// window spans (10 s at 100 Hz), a bound on memory when timestamps do not advance.
const MAX_HELD: usize = 1000;

/// A record whose state is built and whose label waits for the window to fill.
struct Held {
    record: TraceRecord,
    v: f64,
    w: f64,
    /// The demonstrator's action, used unless relabelling.
    recorded: Option<Action>,
}

/// Streaming abstraction: [`push`](Self::push) raw records in time order, collect high-level
/// records as they are ready, then [`finish`](Self::finish).
pub struct Abstractor {
    options: AbstractOptions,
    tracker: Tracker,
    /// Records in time order: already emitted ones (kept for the backward half of the window)
    /// followed by the held ones.
    window: VecDeque<Held>,
    /// How many records at the front of `window` were already emitted.
    emitted: usize,
    /// The time of the last record pushed.
    last_t: Option<f64>,
}

impl Abstractor {
    pub fn new(options: AbstractOptions) -> Self {
        Self {
            options,
            tracker: Tracker::default(),
            window: VecDeque::new(),
            emitted: 0,
            last_t: None,
        }
    }

    pub fn options(&self) -> &AbstractOptions {
        &self.options
    }

    /// The state of one raw record (no label). Records come in time order: the moving
    /// landmarks compare each scan with the ones before it (a time that goes back forgets them).
    pub fn state_of(&mut self, raw: &RawRecord) -> State {
        let mut lms = Vec::new();
        self.tracker.perceive(
            raw.t,
            raw.pose,
            &raw.scan,
            &self.options.landmarks,
            &mut lms,
        );
        State {
            robot: raw.pose,
            rear: rear_obstacle(&raw.scan, raw.sonar.as_deref(), &self.options),
            goal: self.options.goal.or(raw.goal),
            landmarks: lms,
        }
    }

    /// Add the next raw record; high-level records that are now labelled go to `out`.
    pub fn push(&mut self, raw: &RawRecord, out: &mut Vec<TraceRecord>) {
        // Time going back (or NaN, before or now) starts a new window.
        let goes_on = |last: f64| raw.t.partial_cmp(&last).is_some_and(|o| o.is_ge());
        if self.last_t.is_some_and(|last| !goes_on(last)) {
            self.finish(out);
        }
        self.last_t = Some(raw.t);
        let state = self.state_of(raw);
        self.window.push_back(Held {
            record: TraceRecord {
                t: raw.t,
                state,
                action: Action::Stop,
            },
            v: raw.odom.v,
            w: raw.odom.w,
            recorded: raw.action,
        });
        let newest = raw.t;
        let half = self.options.window.max(0.0) / 2.0;
        while self.emitted < self.window.len()
            && self
                .window
                .get(self.emitted)
                .is_some_and(|h| h.record.t + half <= newest)
        {
            self.emit_next(out);
        }
        // A trace whose clock stands still would otherwise be held whole in memory.
        while self.window.len() - self.emitted > MAX_HELD {
            self.emit_next(out);
        }
        self.drop_old(half);
        while self.window.len() > 2 * MAX_HELD && self.emitted > 0 {
            self.window.pop_front();
            self.emitted -= 1;
        }
    }

    /// Label and release every held record.
    pub fn finish(&mut self, out: &mut Vec<TraceRecord>) {
        while self.emitted < self.window.len() {
            self.emit_next(out);
        }
        self.window.clear();
        self.emitted = 0;
        self.last_t = None;
    }

    fn emit_next(&mut self, out: &mut Vec<TraceRecord>) {
        let i = self.emitted;
        let Some(held) = self.window.get(i) else {
            return;
        };
        let t = held.record.t;
        let action = match held.recorded {
            Some(action) if !self.options.relabel => action,
            _ => {
                let half = self.options.window.max(0.0) / 2.0;
                let (mut v, mut w, mut n) = (0.0, 0.0, 0usize);
                // The record itself counts even when its time is not finite.
                for (_, h) in self
                    .window
                    .iter()
                    .enumerate()
                    .filter(|(j, h)| *j == i || (h.record.t - t).abs() <= half)
                {
                    if h.v.is_finite() && h.w.is_finite() {
                        v += h.v;
                        w += h.w;
                        n += 1;
                    }
                }
                let n = n.max(1) as f64;
                label(v / n, w / n, &self.options)
            }
        };
        if let Some(held) = self.window.get(i) {
            let mut record = held.record.clone();
            record.action = action;
            out.push(record);
        }
        self.emitted += 1;
    }

    /// Forget emitted records older than the backward half of the oldest held record's window.
    fn drop_old(&mut self, half: f64) {
        let Some(oldest_held) = self.window.get(self.emitted).map(|h| h.record.t) else {
            // Nothing held: keep only what the next record's window can reach.
            while self.window.len() > 1
                && self.window.front().is_some_and(|h| {
                    self.window
                        .back()
                        .is_some_and(|b| h.record.t < b.record.t - half)
                })
            {
                self.window.pop_front();
                self.emitted -= 1;
            }
            return;
        };
        while self.emitted > 0
            && self
                .window
                .front()
                .is_some_and(|h| h.record.t < oldest_held - half)
        {
            self.window.pop_front();
            self.emitted -= 1;
        }
    }
}

/// Counts for the summary of `trp abstract`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    pub records: u64,
    pub skipped: u64,
    /// Records per action, in [`Action::ALL`] order.
    pub actions: [u64; Action::ALL.len()],
    /// Landmarks of all records per kind, in [`LandmarkKind::ALL`] order.
    pub kinds: [u64; LandmarkKind::ALL.len()],
    landmark_counts: Vec<u32>,
}

impl Summary {
    pub fn add(&mut self, record: &TraceRecord) {
        self.records += 1;
        if let Some(i) = Action::ALL.iter().position(|&a| a == record.action) {
            self.actions[i] += 1;
        }
        self.landmark_counts
            .push(u32::try_from(record.state.landmarks.len()).unwrap_or(u32::MAX));
        for l in &record.state.landmarks {
            if let Some(i) = LandmarkKind::ALL.iter().position(|&k| k == l.kind) {
                self.kinds[i] += 1;
            }
        }
    }

    /// Median and maximum number of landmarks per record (`None` without records).
    pub fn landmarks_per_scan(&self) -> Option<(f64, u32)> {
        let mut counts = self.landmark_counts.clone();
        counts.sort_unstable();
        let n = counts.len();
        let max = *counts.last()?;
        let median = if n % 2 == 1 {
            f64::from(counts[n / 2])
        } else {
            (f64::from(counts[n / 2 - 1]) + f64::from(counts[n / 2])) / 2.0
        };
        Some((median, max))
    }

    /// Share of the records labelled `action`, 0 to 1.
    pub fn share(&self, action: Action) -> f64 {
        let i = Action::ALL.iter().position(|&a| a == action);
        match (i, self.records) {
            (Some(i), n) if n > 0 => self.actions[i] as f64 / n as f64,
            _ => 0.0,
        }
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", plural(self.records, "record"))?;
        if self.skipped > 0 {
            write!(f, ", {} skipped", self.skipped)?;
        }
        for (i, action) in Action::ALL.iter().enumerate() {
            if self.actions[i] > 0 {
                write!(
                    f,
                    "\n  {:<12} {:>7} {:>5.1}%",
                    action.name(),
                    self.actions[i],
                    100.0 * self.share(*action)
                )?;
            }
        }
        if let Some((median, max)) = self.landmarks_per_scan() {
            write!(f, "\nlandmarks per scan: median {median}, max {max}; mean")?;
            let n = self.records.max(1) as f64;
            for (i, kind) in LandmarkKind::ALL.iter().enumerate() {
                write!(f, " {} {:.1}", kind.name(), self.kinds[i] as f64 / n)?;
            }
        }
        Ok(())
    }
}

/// `n thing` or `n things`.
pub fn plural(n: u64, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trp_runtime::trace::Odom;
    use trp_runtime::Pose;

    fn raw(t: f64, v: f64, w: f64) -> RawRecord {
        RawRecord {
            t,
            pose: Pose::default(),
            odom: Odom { v, w },
            scan: Scan::default(),
            sonar: None,
            goal: None,
            action: None,
        }
    }

    fn run(records: &[RawRecord], options: AbstractOptions) -> Vec<TraceRecord> {
        let mut a = Abstractor::new(options);
        let mut out = Vec::new();
        for r in records {
            a.push(r, &mut out);
        }
        a.finish(&mut out);
        out
    }

    #[test]
    fn thresholds_decide_the_label() {
        let o = AbstractOptions::default();
        assert_eq!(label(0.3, 0.0, &o), Action::GoFwd);
        assert_eq!(label(-0.35, 1.0, &o), Action::GoBackward);
        assert_eq!(label(0.1, 0.1, &o), Action::TurnLeft);
        assert_eq!(label(0.1, -0.1, &o), Action::TurnRight);
        assert_eq!(label(0.29, 0.08, &o), Action::Stop);
    }

    #[test]
    fn smoothing_removes_a_single_noisy_interval() {
        // 4 Hz, steady forward motion with one spike of turning.
        let mut records: Vec<_> = (0..20).map(|i| raw(i as f64 * 0.25, 0.5, 0.0)).collect();
        records[10].odom = Odom { v: 0.0, w: 1.0 };
        let raw_labels = run(
            &records,
            AbstractOptions {
                window: 0.0,
                ..Default::default()
            },
        );
        assert_eq!(raw_labels[10].action, Action::TurnLeft);
        let smooth = run(&records, AbstractOptions::default());
        assert_eq!(smooth.len(), 20);
        assert!(
            smooth.iter().all(|r| r.action == Action::GoFwd),
            "{smooth:?}"
        );
        assert!(smooth.windows(2).all(|p| p[0].t < p[1].t));
    }

    #[test]
    fn a_clock_that_stands_still_does_not_hold_the_whole_trace() {
        let mut a = Abstractor::new(AbstractOptions::default());
        let mut out = Vec::new();
        for _ in 0..5000 {
            a.push(&raw(0.0, 0.5, 0.0), &mut out);
        }
        assert!(out.len() >= 5000 - MAX_HELD, "{}", out.len());
        assert!(a.window.len() <= 2 * MAX_HELD + 1);
        a.finish(&mut out);
        assert_eq!(out.len(), 5000);
        assert!(out.iter().all(|r| r.action == Action::GoFwd));
    }

    #[test]
    fn an_odd_time_does_not_change_the_labels_around_it() {
        // 10 Hz forward motion; one record's time is absurd (1e308, then -5, then NaN).
        for odd in [1e308, -5.0, f64::NAN] {
            let mut records: Vec<_> = (0..40).map(|i| raw(i as f64 * 0.1, 0.5, 0.0)).collect();
            records[20].t = odd;
            let out = run(&records, AbstractOptions::default());
            assert_eq!(out.len(), 40, "{odd}");
            assert!(
                out.iter().all(|r| r.action == Action::GoFwd),
                "{odd}: {:?}",
                out.iter().map(|r| r.action).collect::<Vec<_>>()
            );
        }
        // A stop at the end of one episode is not averaged with the next episode's start.
        let mut records: Vec<_> = (0..20).map(|i| raw(i as f64 * 0.1, 0.0, 0.0)).collect();
        records.extend((0..20).map(|i| raw(i as f64 * 0.1, 0.5, 0.0)));
        let out = run(&records, AbstractOptions::default());
        assert!(out[..20].iter().all(|r| r.action == Action::Stop));
        assert!(out[20..].iter().all(|r| r.action == Action::GoFwd));
    }

    #[test]
    fn recorded_actions_win_unless_relabelling() {
        let mut r = raw(0.0, 0.0, 0.0);
        r.action = Some(Action::TurnRight);
        assert_eq!(
            run(&[r.clone()], AbstractOptions::default())[0].action,
            Action::TurnRight
        );
        let relabel = AbstractOptions {
            relabel: true,
            ..Default::default()
        };
        assert_eq!(run(&[r], relabel)[0].action, Action::Stop);
    }

    #[test]
    fn rear_comes_from_sonar_else_from_a_full_circle_laser() {
        let o = AbstractOptions::default();
        // Five sonars over the back half: 90, 135, 180, 225, 270 degrees.
        let mut ring = vec![3.0; 5];
        assert!(!rear_obstacle(&Scan::default(), Some(&ring), &o));
        ring[2] = 0.3;
        assert!(rear_obstacle(&Scan::default(), Some(&ring), &o));
        ring[2] = 3.0;
        ring[1] = 0.1; // diagonal: a corridor's side wall, not behind
        ring[0] = 0.1; // the left side
        assert!(!rear_obstacle(&Scan::default(), Some(&ring), &o));
        assert!(rear_obstacle(&Scan::default(), Some(&[0.2]), &o));
        let full = Scan {
            angle_min: -std::f64::consts::PI,
            angle_increment: std::f64::consts::PI / 180.0,
            range_min: 0.05,
            range_max: 8.0,
            ranges: (0..360).map(|i| if i == 2 { 0.4 } else { 2.0 }).collect(),
        };
        assert!(rear_obstacle(&full, None, &o));
        let front_only = Scan {
            angle_min: -std::f64::consts::FRAC_PI_2,
            ranges: vec![0.1; 181],
            ..full
        };
        assert!(!rear_obstacle(&front_only, None, &o));
    }

    #[test]
    fn the_summary_counts_actions_and_landmarks() {
        let records: Vec<_> = (0..5).map(|i| raw(i as f64, 0.5, 0.0)).collect();
        let mut s = Summary::default();
        for r in run(&records, AbstractOptions::default()) {
            s.add(&r);
        }
        assert_eq!(s.records, 5);
        assert_eq!(s.share(Action::GoFwd), 1.0);
        assert_eq!(s.landmarks_per_scan(), Some((0.0, 0)));
    }
}
