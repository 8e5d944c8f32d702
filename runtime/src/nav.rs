//! The `nav` standard library: the built-in predicates every `.trp` program may import.
//!
//! Each built-in is a plain Rust function over `&State` (no allocation), so the interpreter and
//! generated Rust code call exactly the same code. [`Builtin`] is the one table of them: its
//! name, its signature (what the checker declares in the embedded `nav.trp`) and a uniform,
//! allocation-free way to call it ([`Builtin::call`]).
//!
//! The state built-ins are `#[inline]`: generated code, in another crate, then keeps their
//! answers in registers or writes them straight into its memo slots, instead of copying a
//! returned tuple through the stack (a store-forwarding stall on every tick).
//!
//! Conventions: distances in metres, angles in radians, 0 straight ahead, positive to the left.
//! A landmark whose distance is not a number (NaN) is never "closest": comparisons with NaN are
//! false, so it cannot win against any other landmark, and alone it is skipped.

use crate::{Landmark, LandmarkKind, State};

/// How close (metres) the robot must be to its goal for [`in_goal`] to hold.
pub const GOAL_TOLERANCE: f64 = 0.5;

/// The nearest landmark and its distance and bearing; `None` when there is no landmark with a
/// comparable (non-NaN) distance. Ties go to the first in the state's order.
#[inline(always)]
pub fn closest_obst(state: &State) -> Option<(Landmark, f64, f64)> {
    // Two passes, for speed (this runs on every tick of most programs): the least distance,
    // kept in four independent running minima so no branch depends on the data (a NaN never
    // compares less, so it is skipped); then the first landmark at that distance, which is
    // the first of the nearest (-0 and 0 are equal, as they are to `<=`), in the one lane
    // holding it when only one does. A lone infinite distance is found by the second pass
    // too; with no comparable distance it finds none.
    let lms = &state.landmarks;
    let mut least = [f64::INFINITY; 4];
    let mut quads = lms.chunks_exact(4);
    for q in quads.by_ref() {
        for (m, lm) in least.iter_mut().zip(q) {
            *m = if lm.dist < *m { lm.dist } else { *m };
        }
    }
    for (m, lm) in least.iter_mut().zip(quads.remainder()) {
        *m = if lm.dist < *m { lm.dist } else { *m };
    }
    // No lane holds a NaN, so a plain compare is the least (`f64::min` would test for NaN).
    let min = |x: f64, y: f64| if y < x { y } else { x };
    let [a, b, c, d] = least;
    let least = min(min(a, b), min(c, d));
    // Landmark `i` went to lane `i % 4`. When one lane alone holds the least distance, every
    // landmark at it is in that lane: walk that lane only (a quarter of the landmarks). Ties
    // across lanes, and a least distance of infinity (every lane holds it), walk them all.
    let held = (a == least) as u32
        | ((b == least) as u32) << 1
        | ((c == least) as u32) << 2
        | ((d == least) as u32) << 3;
    if held.is_power_of_two() {
        let mut i = held.trailing_zeros() as usize;
        while let Some(lm) = lms.get(i) {
            if lm.dist == least {
                return Some((*lm, lm.dist, lm.angle));
            }
            i += 4;
        }
    }
    let lm = lms.iter().find(|lm| lm.dist == least)?;
    Some((*lm, lm.dist, lm.angle))
}

/// The nearest landmark seen to move ([`LandmarkKind::Moving`], marked by
/// [`crate::tracker`]), its distance and bearing; `None` when nothing moves. This is what
/// `follow` follows: the nearest landmark is usually a wall.
#[inline]
pub fn closest_moving(state: &State) -> Option<(Landmark, f64, f64)> {
    let mut best: Option<&Landmark> = None;
    for lm in state
        .landmarks
        .iter()
        .filter(|l| l.kind == LandmarkKind::Moving)
    {
        if lm.dist.is_nan() {
            continue;
        }
        match best {
            Some(b) if b.dist <= lm.dist => {}
            _ => best = Some(lm),
        }
    }
    best.map(|lm| (*lm, lm.dist, lm.angle))
}

/// The `index`-th landmark of the state (the generator `landmark(S, L)` walks 0, 1, ...).
pub fn landmark(state: &State, index: usize) -> Option<Landmark> {
    state.landmarks.get(index).copied()
}

/// The landmark's distance from the robot, metres.
pub fn dist(lm: &Landmark) -> f64 {
    lm.dist
}

/// The landmark's bearing from the robot, radians.
pub fn angle(lm: &Landmark) -> f64 {
    lm.angle
}

/// The landmark's depth (discontinuities) or length (walls), metres.
pub fn attr(lm: &Landmark) -> f64 {
    lm.attr
}

/// The landmark's type.
pub fn kind(lm: &Landmark) -> LandmarkKind {
    lm.kind
}

/// Euclidean distance from the robot to its goal, metres; `None` without a goal.
#[inline]
pub fn goal_dist(state: &State) -> Option<f64> {
    let goal = state.goal?;
    Some(math::hypot(goal.x - state.robot.x, goal.y - state.robot.y))
}

/// Bearing of the goal relative to the robot's heading, radians in `(-pi, pi]`; `None` without
/// a goal. When the robot stands on the goal the bearing is that of `atan2(0, 0) = 0`.
#[inline]
pub fn goal_angle(state: &State) -> Option<f64> {
    let goal = state.goal?;
    let world = math::atan2(goal.y - state.robot.y, goal.x - state.robot.x);
    Some(normalize_angle(world - state.robot.theta))
}

/// Bounds on [`goal_angle`] found without `atan2`, for generated code that only compares the
/// angle with constants: most comparisons are then decided by the bounds, and the angle itself
/// is computed only when a constant lies between them.
///
/// `None` exactly when [`goal_angle`] is `None` (no goal). Otherwise either `(lo, hi)`, finite,
/// with `lo <= goal_angle(state) <= hi` (an interval [`GOAL_ANGLE_SLACK`] either side of an
/// estimate), or `(NaN, NaN)` when there is no cheap bound: non-finite, huge or tiny offsets
/// to the goal, a heading beyond 6.25 rad, or a bearing near the wrap at +-pi. Every comparison
/// with NaN is false, so a caller's test of the bounds then decides nothing.
#[inline]
pub fn goal_angle_bounds(state: &State) -> Option<(f64, f64)> {
    use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};
    let goal = state.goal?;
    let unknown = Some((f64::NAN, f64::NAN));
    let (dx, dy) = (goal.x - state.robot.x, goal.y - state.robot.y);
    let theta = state.robot.theta;
    // `abs` by hand: the runtime builds without std (NaN stays NaN and fails the test below).
    let (ax, ay) = (
        if dx < 0.0 { -dx } else { dx },
        if dy < 0.0 { -dy } else { dy },
    );
    let (small, big) = if ay > ax { (ax, ay) } else { (ay, ax) };
    // The comparisons are false for NaN: non-finite input has no cheap bound. A heading within
    // a turn keeps the wrap below to one turn either way.
    if !(big > 1e-150 && big < 1e150 && (-6.25..=6.25).contains(&theta)) {
        return unknown;
    }
    // Every choice below follows the data (half the states go each way): selects, not
    // branches, which would be mispredicted at the end of a long chain of float latency.
    // atan(small / big) in [0, pi/4]: past tan(pi/8) through atan(t) = pi/4 + atan((t-1)/(t+1)),
    // so that |u| <= tan(pi/8) + a few ulps < 0.4143 either way (x - 0 and x + 0 are x).
    // `past` picks by multiplying with 0 or 1 (exact: `big` and `small` are finite and not
    // negative): as a select, the optimiser turned it into a branch that half the states
    // mispredict.
    let past = small > 0.414_213_562_373_095_03 * big;
    let f = past as u8 as f64;
    let u = (small - big * f) / (big + small * f);
    // atan's Taylor series to u^7: alternating with falling terms for |u| < 1, so the error is
    // below the first term left out, |u|^9 / 9 < 4.1e-5 (the float rounding here, in the
    // subtraction and in the wrap below is under 1e-13 for these magnitudes). Few terms, in
    // two independent halves: this sits on the tick's critical path.
    let u2 = u * u;
    let u4 = u2 * u2;
    let poly = u * ((1.0 - u2 * (1.0 / 3.0)) + u4 * (1.0 / 5.0 - u2 * (1.0 / 7.0)));
    let r = FRAC_PI_4 * f + poly;
    let r = pick(ay > ax, FRAC_PI_2 - r, r);
    let r = pick(dx < 0.0, PI - r, r);
    // r is in [0, pi]: the bearing takes the sign of dy, -0 included, as atan2 does.
    let world = f64::from_bits(r.to_bits() ^ (dy.to_bits() & (1 << 63)));
    // `normalize_angle(a)` is `a` less a whole number of turns plus a few ulps, and jumps only
    // at odd multiples of pi: away from those, the estimate wraps by the same turns. Here
    // |a| < 3 pi, so one turn either way is enough.
    let a = world - theta;
    let wrapped = a - pick(a > PI, TAU, 0.0) + pick(a < -PI, TAU, 0.0);
    let edge = PI - 4.0 * GOAL_ANGLE_SLACK;
    if !(wrapped > -edge && wrapped < edge) {
        return unknown;
    }
    Some((wrapped - GOAL_ANGLE_SLACK, wrapped + GOAL_ANGLE_SLACK))
}

/// `if c { a } else { b }` as bit masks: no branch for the optimiser to choose.
#[inline(always)]
fn pick(c: bool, a: f64, b: f64) -> f64 {
    let m = (c as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// How far (radians) [`goal_angle_bounds`] reaches either side of its estimate: more than twice
/// the estimate's worst error (4.1e-5 from the series, under 1e-13 from rounding). A comparison
/// with a constant this close to the angle computes the angle itself: about one tick in
/// 10,000 for goto's comparisons.
pub const GOAL_ANGLE_SLACK: f64 = 1e-4;

/// The goal is within [`GOAL_TOLERANCE`] of the robot.
#[inline]
pub fn in_goal(state: &State) -> bool {
    in_goal_within(state, GOAL_TOLERANCE)
}

/// The goal is within `tolerance` metres of the robot (false without a goal or with a NaN).
#[inline]
pub fn in_goal_within(state: &State, tolerance: f64) -> bool {
    let Some(goal) = state.goal else {
        return false;
    };
    let (dx, dy) = (goal.x - state.robot.x, goal.y - state.robot.y);
    // The answer is `hypot(dx, dy) <= tolerance`; hypot is slow (it guards against overflow
    // and rounds carefully). The squared distance is within a few ulps of the true square, so
    // away from the boundary (a relative margin of 1e-9, far above those errors and hypot's)
    // it gives the same answer at a fraction of the cost; at the boundary, for NaN or infinite
    // coordinates (the comparisons are false) and for a tolerance whose square is not a normal
    // number, hypot decides.
    if tolerance > 1e-150 && tolerance < 1e150 {
        let squared = dx * dx + dy * dy;
        let limit = tolerance * tolerance;
        if squared < limit * (1.0 - 1e-9) {
            return true;
        }
        if squared > limit * (1.0 + 1e-9) {
            return false;
        }
    }
    math::hypot(dx, dy) <= tolerance
}

/// An obstacle is close behind the robot (the rear sonar ring).
pub fn rear(state: &State) -> bool {
    state.rear
}

/// Wrap an angle into `(-pi, pi]`. Non-finite input stays non-finite (NaN).
pub fn normalize_angle(a: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    if !a.is_finite() {
        return f64::NAN;
    }
    // `a.rem_euclid(TAU)` ([0, 2pi)), written out as std does it so no_std computes the same.
    // Below a turn `a % TAU` is `a` exactly (fmod is exact): skip the call, the usual case.
    let r = if a > -TAU && a < TAU { a } else { a % TAU };
    let wrapped = if r < 0.0 { r + TAU } else { r };
    if wrapped > PI {
        wrapped - TAU
    } else {
        wrapped
    }
}

/// The float functions the built-ins need: the platform's with `std`, libm's without.
mod math {
    #[cfg(feature = "std")]
    pub fn hypot(x: f64, y: f64) -> f64 {
        x.hypot(y)
    }
    #[cfg(feature = "std")]
    pub fn atan2(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    pub fn hypot(x: f64, y: f64) -> f64 {
        libm::hypot(x, y)
    }
    #[cfg(not(feature = "std"))]
    pub fn atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
}

/// The types that appear in built-in signatures, named as in `.trp` source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NavType {
    State,
    Landmark,
    Meters,
    Radians,
    LandmarkKind,
}

impl NavType {
    pub fn name(self) -> &'static str {
        match self {
            Self::State => "State",
            Self::Landmark => "Landmark",
            Self::Meters => "Meters",
            Self::Radians => "Radians",
            Self::LandmarkKind => "LandmarkKind",
        }
    }
}

/// Whether a built-in's argument is given by the caller (`+`) or bound by the call (`-`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NavMode {
    In,
    Out,
}

/// One parameter of a built-in: `+S: State`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NavParam {
    pub mode: NavMode,
    pub name: &'static str,
    pub ty: NavType,
}

/// A built-in's signature: its parameters and, for a function (`-> T`), its result type. A
/// result counts as one more output, after the `-` parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NavSignature {
    pub params: &'static [NavParam],
    pub result: Option<NavType>,
}

impl NavSignature {
    /// Number of values the caller passes (the `+` parameters).
    pub fn input_count(&self) -> usize {
        self.params.iter().filter(|p| p.mode == NavMode::In).count()
    }

    /// Number of values the call binds (the `-` parameters, then the result).
    pub fn output_count(&self) -> usize {
        self.params
            .iter()
            .filter(|p| p.mode == NavMode::Out)
            .count()
            + usize::from(self.result.is_some())
    }
}

/// A value passed to or returned by [`Builtin::call`]. The state is passed separately (there is
/// one per tick), so [`NavValue::State`] only marks its position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NavValue {
    State,
    Num(f64),
    Landmark(Landmark),
    Kind(LandmarkKind),
}

/// Why [`Builtin::call`] could not run: the caller broke the signature (a bug in the caller,
/// reported rather than panicking).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CallError {
    /// Wrong number of inputs or outputs.
    Arity,
    /// An input of the wrong kind.
    Type,
}

/// The nav built-ins, in the order of the embedded `nav.trp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Builtin {
    ClosestObst,
    Landmark,
    Dist,
    Angle,
    Attr,
    Kind,
    GoalDist,
    GoalAngle,
    InGoal,
    InGoalWithin,
    Rear,
    ClosestMoving,
}

const fn input(name: &'static str, ty: NavType) -> NavParam {
    NavParam {
        mode: NavMode::In,
        name,
        ty,
    }
}

const fn output(name: &'static str, ty: NavType) -> NavParam {
    NavParam {
        mode: NavMode::Out,
        name,
        ty,
    }
}

const STATE_IN: [NavParam; 1] = [input("S", NavType::State)];
const LANDMARK_IN: [NavParam; 1] = [input("L", NavType::Landmark)];

impl Builtin {
    pub const ALL: [Builtin; 12] = [
        Self::ClosestObst,
        Self::Landmark,
        Self::Dist,
        Self::Angle,
        Self::Attr,
        Self::Kind,
        Self::GoalDist,
        Self::GoalAngle,
        Self::InGoal,
        Self::InGoalWithin,
        Self::Rear,
        Self::ClosestMoving,
    ];

    /// The name used in `.trp` source.
    pub fn name(self) -> &'static str {
        match self {
            Self::ClosestObst => "closest_obst",
            Self::Landmark => "landmark",
            Self::Dist => "dist",
            Self::Angle => "angle",
            Self::Attr => "attr",
            Self::Kind => "kind",
            Self::GoalDist => "goal_dist",
            Self::GoalAngle => "goal_angle",
            Self::InGoal => "in_goal",
            Self::InGoalWithin => "in_goal_within",
            Self::Rear => "rear",
            Self::ClosestMoving => "closest_moving",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }

    /// What `.trp` source may write and the checker must enforce.
    pub fn signature(self) -> NavSignature {
        const CLOSEST: [NavParam; 4] = [
            input("S", NavType::State),
            output("L", NavType::Landmark),
            output("D", NavType::Meters),
            output("A", NavType::Radians),
        ];
        const LANDMARK: [NavParam; 2] =
            [input("S", NavType::State), output("L", NavType::Landmark)];
        const WITHIN: [NavParam; 2] = [input("S", NavType::State), input("Tol", NavType::Meters)];
        let (params, result): (&'static [NavParam], _) = match self {
            Self::ClosestObst | Self::ClosestMoving => (&CLOSEST, None),
            Self::Landmark => (&LANDMARK, None),
            Self::Dist => (&LANDMARK_IN, Some(NavType::Meters)),
            Self::Angle => (&LANDMARK_IN, Some(NavType::Radians)),
            Self::Attr => (&LANDMARK_IN, Some(NavType::Meters)),
            Self::Kind => (&LANDMARK_IN, Some(NavType::LandmarkKind)),
            Self::GoalDist => (&STATE_IN, Some(NavType::Meters)),
            Self::GoalAngle => (&STATE_IN, Some(NavType::Radians)),
            Self::InGoal => (&STATE_IN, None),
            Self::InGoalWithin => (&WITHIN, None),
            Self::Rear => (&STATE_IN, None),
        };
        NavSignature { params, result }
    }

    /// One line of documentation, as shown in the embedded `nav.trp` and by editors.
    pub fn doc(self) -> &'static str {
        match self {
            Self::ClosestObst => "The nearest landmark, its distance and bearing; fails when there is none.",
            Self::Landmark => "Each landmark of the state in turn (a generator).",
            Self::Dist => "The landmark's distance from the robot.",
            Self::Angle => "The landmark's bearing, 0 ahead, positive to the left.",
            Self::Attr => "The landmark's depth (discontinuities), length (walls) or extent (obstacles, moving).",
            Self::Kind => "The landmark's type: left, right, corner, wall, obstacle or moving.",
            Self::GoalDist => "Distance to the goal; fails when there is no goal.",
            Self::GoalAngle => "Bearing of the goal relative to the heading, in (-pi, pi]; fails when there is no goal.",
            Self::InGoal => "The goal is within 0.5 m (nav::GOAL_TOLERANCE).",
            Self::InGoalWithin => "The goal is within Tol.",
            Self::Rear => "An obstacle is close behind the robot (rear sonar).",
            Self::ClosestMoving => "The nearest landmark seen to move, its distance and bearing; fails when nothing moves.",
        }
    }

    /// Whether the built-in may have more than one solution (only `landmark`).
    pub fn is_generator(self) -> bool {
        self == Self::Landmark
    }

    /// Solution number `solution` (0-based) of the built-in on `state`: writes the outputs
    /// (the `-` parameters, then the result) and returns `Ok(true)`, or returns `Ok(false)` when
    /// there is no such solution. Only generators have solutions beyond 0. Does not allocate.
    pub fn call(
        self,
        state: &State,
        inputs: &[NavValue],
        solution: usize,
        outputs: &mut [NavValue],
    ) -> Result<bool, CallError> {
        let sig = self.signature();
        if inputs.len() != sig.input_count() || outputs.len() != sig.output_count() {
            return Err(CallError::Arity);
        }
        // Every built-in's first input is the state or a landmark; check its kind once.
        let first = inputs.first().copied();
        let landmark_input = || match first {
            Some(NavValue::Landmark(lm)) => Ok(lm),
            _ => Err(CallError::Type),
        };
        let state_input = || match first {
            Some(NavValue::State) => Ok(()),
            _ => Err(CallError::Type),
        };
        if solution > 0 && !self.is_generator() {
            return Ok(false);
        }
        // The arity check above makes `values` exactly as long as `outputs`.
        let mut put = |values: &[NavValue]| {
            for (slot, v) in outputs.iter_mut().zip(values) {
                *slot = *v;
            }
            true
        };
        Ok(match self {
            Self::ClosestObst | Self::ClosestMoving => {
                state_input()?;
                let closest = if self == Self::ClosestObst {
                    closest_obst(state)
                } else {
                    closest_moving(state)
                };
                match closest {
                    Some((lm, d, a)) => {
                        put(&[NavValue::Landmark(lm), NavValue::Num(d), NavValue::Num(a)])
                    }
                    None => false,
                }
            }
            Self::Landmark => {
                state_input()?;
                match landmark(state, solution) {
                    Some(lm) => put(&[NavValue::Landmark(lm)]),
                    None => false,
                }
            }
            Self::Dist => put(&[NavValue::Num(dist(&landmark_input()?))]),
            Self::Angle => put(&[NavValue::Num(angle(&landmark_input()?))]),
            Self::Attr => put(&[NavValue::Num(attr(&landmark_input()?))]),
            Self::Kind => put(&[NavValue::Kind(kind(&landmark_input()?))]),
            Self::GoalDist => {
                state_input()?;
                match goal_dist(state) {
                    Some(d) => put(&[NavValue::Num(d)]),
                    None => false,
                }
            }
            Self::GoalAngle => {
                state_input()?;
                match goal_angle(state) {
                    Some(a) => put(&[NavValue::Num(a)]),
                    None => false,
                }
            }
            Self::InGoal => {
                state_input()?;
                in_goal(state)
            }
            Self::InGoalWithin => {
                state_input()?;
                match inputs.get(1) {
                    Some(NavValue::Num(tol)) => in_goal_within(state, *tol),
                    _ => return Err(CallError::Type),
                }
            }
            Self::Rear => {
                state_input()?;
                rear(state)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Point, Pose};
    use std::f64::consts::PI;

    fn lm(dist: f64, angle: f64, kind: LandmarkKind) -> Landmark {
        Landmark {
            dist,
            angle,
            attr: 1.5,
            kind,
        }
    }

    fn state(landmarks: Vec<Landmark>, goal: Option<Point>) -> State {
        State {
            robot: Pose {
                x: 1.0,
                y: 1.0,
                theta: 0.0,
            },
            rear: false,
            goal,
            landmarks,
        }
    }

    #[test]
    fn closest_obst_picks_the_nearest_and_the_first_on_ties() {
        let s = state(
            vec![
                lm(2.0, 0.1, LandmarkKind::Wall),
                lm(0.4, -1.6, LandmarkKind::Right),
                lm(0.4, 1.0, LandmarkKind::Left),
            ],
            None,
        );
        let (l, d, a) = closest_obst(&s).unwrap();
        assert_eq!((d, a, l.kind), (0.4, -1.6, LandmarkKind::Right));
    }

    #[test]
    fn closest_moving_sees_only_moving_landmarks() {
        let mut s = state(
            vec![
                lm(0.5, 0.1, LandmarkKind::Wall),
                lm(2.0, -0.3, LandmarkKind::Moving),
                lm(f64::NAN, 0.0, LandmarkKind::Moving),
                lm(1.5, 0.4, LandmarkKind::Moving),
            ],
            None,
        );
        let (l, d, a) = closest_moving(&s).unwrap();
        assert_eq!((d, a, l.kind), (1.5, 0.4, LandmarkKind::Moving));
        assert_eq!(closest_obst(&s).map(|(_, d, _)| d), Some(0.5));
        s.landmarks.retain(|l| l.kind != LandmarkKind::Moving);
        assert_eq!(closest_moving(&s), None);
    }

    #[test]
    fn closest_obst_fails_without_landmarks_and_skips_nan() {
        assert_eq!(closest_obst(&state(vec![], None)), None);
        assert_eq!(
            closest_obst(&state(vec![lm(f64::NAN, 0.0, LandmarkKind::Wall)], None)),
            None
        );
        let s = state(
            vec![
                lm(f64::NAN, 0.0, LandmarkKind::Wall),
                lm(3.0, 0.2, LandmarkKind::Corner),
            ],
            None,
        );
        assert_eq!(closest_obst(&s).map(|(_, d, _)| d), Some(3.0));
    }

    #[test]
    fn landmark_enumerates_in_order_and_accessors_read_fields() {
        let s = state(
            vec![
                lm(1.0, 0.5, LandmarkKind::Left),
                lm(2.0, -0.5, LandmarkKind::Corner),
            ],
            None,
        );
        assert_eq!(landmark(&s, 0).map(|l| l.dist), Some(1.0));
        assert_eq!(landmark(&s, 1).map(|l| l.kind), Some(LandmarkKind::Corner));
        assert_eq!(landmark(&s, 2), None);
        let l = s.landmarks[1];
        assert_eq!(
            (dist(&l), angle(&l), attr(&l), kind(&l)),
            (2.0, -0.5, 1.5, LandmarkKind::Corner)
        );
    }

    #[test]
    fn goal_distance_and_bearing() {
        assert_eq!(goal_dist(&state(vec![], None)), None);
        assert_eq!(goal_angle(&state(vec![], None)), None);
        // Goal straight to the left of a robot facing +x.
        let s = state(vec![], Some(Point { x: 1.0, y: 4.0 }));
        assert!((goal_dist(&s).unwrap() - 3.0).abs() < 1e-12);
        assert!((goal_angle(&s).unwrap() - PI / 2.0).abs() < 1e-12);
        // Directly behind: +pi, never -pi.
        let behind = state(vec![], Some(Point { x: -5.0, y: 1.0 }));
        assert_eq!(goal_angle(&behind), Some(PI));
        // Heading matters: facing the goal gives 0.
        let mut facing = s.clone();
        facing.robot.theta = PI / 2.0;
        assert!(goal_angle(&facing).unwrap().abs() < 1e-12);
    }

    #[test]
    fn in_goal_uses_the_tolerance() {
        let near = state(vec![], Some(Point { x: 1.3, y: 1.3 }));
        let far = state(vec![], Some(Point { x: 2.0, y: 1.0 }));
        assert!(in_goal(&near));
        assert!(!in_goal(&far));
        assert!(in_goal_within(&far, 1.0));
        assert!(!in_goal_within(&far, f64::NAN));
        assert!(!in_goal(&state(vec![], None)));
    }

    proptest::proptest! {
        /// The two-pass search finds the landmark the plain first-minimum loop finds.
        #[test]
        fn closest_obst_is_the_first_nearest(
            dists in proptest::collection::vec(
                proptest::prop_oneof![
                    proptest::num::f64::ANY,
                    proptest::sample::select(vec![0.0, -0.0, 0.5, f64::INFINITY, f64::NAN]),
                ],
                0..40,
            ),
        ) {
            let s = state(
                dists.iter().enumerate().map(|(i, &d)| lm(d, i as f64, LandmarkKind::Wall)).collect(),
                None,
            );
            let mut best: Option<&Landmark> = None;
            for l in &s.landmarks {
                if l.dist.is_nan() {
                    continue;
                }
                match best {
                    Some(b) if b.dist <= l.dist => {}
                    _ => best = Some(l),
                }
            }
            // The bearing is the index: the same landmark, not just the same distance.
            proptest::prop_assert_eq!(
                closest_obst(&s).map(|(l, _, a)| (l.angle, a)),
                best.map(|l| (l.angle, l.angle))
            );
        }

        /// The squared-distance shortcut answers as `hypot(dx, dy) <= tolerance` does,
        /// on the boundary and off it, with huge, tiny and non-finite numbers.
        #[test]
        fn in_goal_within_is_the_hypot_test(
            x in proptest::num::f64::ANY,
            y in proptest::num::f64::ANY,
            near in -1.0e-6f64..1.0e-6,
            angle in 0.0f64..6.3,
            tolerance in proptest::prop_oneof![
                proptest::num::f64::ANY,
                proptest::strategy::Just(0.5),
                1e-160f64..1e160,
            ],
        ) {
            let hypot = |s: &State| {
                let g = s.goal.unwrap();
                math::hypot(g.x - s.robot.x, g.y - s.robot.y) <= tolerance
            };
            let anywhere = state(vec![], Some(Point { x, y }));
            proptest::prop_assert_eq!(in_goal_within(&anywhere, tolerance), hypot(&anywhere));
            // Within a millionth (relative) of the boundary, from the robot at (1, 1).
            let r = tolerance.abs() * (1.0 + near);
            let (x, y) = (1.0 + r * angle.cos(), 1.0 + r * angle.sin());
            let edge = state(vec![], Some(Point { x, y }));
            proptest::prop_assert_eq!(in_goal_within(&edge, tolerance), hypot(&edge));
        }
    }

    /// `goal_angle` lies between `goal_angle_bounds`, or the bounds are NaN (no cheap bound);
    /// both are `None` together.
    fn bounds_hold(s: &State) -> Result<(), String> {
        match (goal_angle(s), goal_angle_bounds(s)) {
            (None, None) => Ok(()),
            (Some(v), Some((lo, hi))) if lo.is_nan() && hi.is_nan() => {
                let _ = v;
                Ok(())
            }
            (Some(v), Some((lo, hi)))
                if lo <= v && v <= hi && hi - lo <= 4.0 * GOAL_ANGLE_SLACK =>
            {
                Ok(())
            }
            other => Err(format!("{other:?} for {:?} to {:?}", s.robot, s.goal)),
        }
    }

    fn posed(x: f64, y: f64, theta: f64, goal: Point) -> State {
        State {
            robot: Pose { x, y, theta },
            rear: false,
            goal: Some(goal),
            landmarks: vec![],
        }
    }

    #[test]
    fn goal_angle_bounds_hold_on_a_dense_ring_and_at_the_edges() {
        // Every 1/4096 turn around the robot, at three ranges, and at each octant's edge and a
        // few ulps either side of it; headings across several turns.
        let mut bounded = 0;
        let mut total = 0;
        for theta in [0.0, 0.3, -2.9, PI, -PI, 5.0, -6.2, 6.25] {
            for k in 0..4096 {
                let phi = k as f64 * (2.0 * PI / 4096.0);
                for r in [1e-3, 1.0, 1e4] {
                    let (gx, gy) = (r * phi.cos(), r * phi.sin());
                    for g in [(gx, gy), (gx, f64::from_bits(gy.to_bits() + 1)), (gy, gx)] {
                        let s = posed(0.0, 0.0, theta, Point { x: g.0, y: g.1 });
                        bounds_hold(&s).unwrap();
                        total += 1;
                        if !goal_angle_bounds(&s).unwrap().0.is_nan() {
                            bounded += 1;
                        }
                    }
                }
            }
        }
        // Only bearings near the wrap have no bound.
        assert!(bounded * 100 > total * 99, "{bounded} of {total} bounded");
        for (x, y) in [
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, -0.0),
            (-1.0, -0.0),
            (0.0, 1.0),
            (-0.0, -1.0),
        ] {
            for theta in [0.0, 1.0, -1.0, 3.0] {
                bounds_hold(&posed(0.0, 0.0, theta, Point { x, y })).unwrap();
            }
        }
        // On the goal, non-finite or out of range: no bound, but a value (or none) alike.
        for s in [
            posed(1.0, 1.0, 0.0, Point { x: 1.0, y: 1.0 }),
            posed(0.0, 0.0, f64::NAN, Point { x: 1.0, y: 1.0 }),
            posed(0.0, 0.0, 100.0, Point { x: 1.0, y: 1.0 }),
            posed(0.0, 0.0, -7.0, Point { x: 1.0, y: 1.0 }),
            posed(
                0.0,
                0.0,
                0.0,
                Point {
                    x: f64::INFINITY,
                    y: 1.0,
                },
            ),
            posed(0.0, 0.0, 0.0, Point { x: 1e300, y: 1.0 }),
        ] {
            bounds_hold(&s).unwrap();
            assert!(goal_angle_bounds(&s).unwrap().0.is_nan());
        }
        assert_eq!(goal_angle_bounds(&state(vec![], None)), None);
    }

    proptest::proptest! {
        #[test]
        fn goal_angle_bounds_hold_the_angle(
            x in proptest::prop_oneof![-10.0f64..10.0, proptest::num::f64::ANY],
            y in proptest::prop_oneof![-10.0f64..10.0, proptest::num::f64::ANY],
            gx in -10.0f64..10.0,
            gy in proptest::prop_oneof![-10.0f64..10.0, proptest::sample::select(vec![0.0, -0.0])],
            theta in proptest::prop_oneof![-20.0f64..20.0, proptest::num::f64::ANY],
        ) {
            let s = posed(x, y, theta, Point { x: gx, y: gy });
            proptest::prop_assert_eq!(bounds_hold(&s), Ok(()));
            // Near the robot's own axis and its diagonals, where the reduction switches.
            for d in [gx, -gx] {
                let s = posed(0.0, 0.0, theta, Point { x: gx, y: d });
                proptest::prop_assert_eq!(bounds_hold(&s), Ok(()));
                let s = posed(0.0, 0.0, theta, Point { x: gx, y: d * 0.414_213_562_373_095 });
                proptest::prop_assert_eq!(bounds_hold(&s), Ok(()));
            }
        }

        /// Skipping `%` below a turn changes nothing.
        #[test]
        fn normalize_angle_is_the_remainder_form(a in proptest::prop_oneof![
            -7.0f64..7.0, proptest::num::f64::ANY,
        ]) {
            let old = |a: f64| {
                if !a.is_finite() {
                    return f64::NAN;
                }
                let r = a % core::f64::consts::TAU;
                let w = if r < 0.0 { r + core::f64::consts::TAU } else { r };
                if w > PI { w - core::f64::consts::TAU } else { w }
            };
            proptest::prop_assert_eq!(normalize_angle(a).to_bits(), old(a).to_bits());
        }
    }

    #[test]
    fn rear_reads_the_sonar_flag() {
        let mut s = state(vec![], None);
        assert!(!rear(&s));
        s.rear = true;
        assert!(rear(&s));
    }

    #[test]
    fn normalize_angle_wraps_into_half_open_interval() {
        assert_eq!(normalize_angle(PI), PI);
        assert_eq!(normalize_angle(-PI), PI);
        assert!((normalize_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!(normalize_angle(f64::INFINITY).is_nan());
    }

    #[test]
    fn call_matches_the_plain_functions() {
        let s = state(
            vec![lm(0.3, -1.6, LandmarkKind::Wall)],
            Some(Point { x: 1.0, y: 2.0 }),
        );
        let mut out = [NavValue::State; 3];
        assert_eq!(
            Builtin::ClosestObst.call(&s, &[NavValue::State], 0, &mut out),
            Ok(true)
        );
        assert_eq!(out[1], NavValue::Num(0.3));
        let mut one = [NavValue::State];
        assert_eq!(
            Builtin::Landmark.call(&s, &[NavValue::State], 0, &mut one),
            Ok(true)
        );
        assert_eq!(
            Builtin::Landmark.call(&s, &[NavValue::State], 1, &mut one),
            Ok(false)
        );
        assert_eq!(
            Builtin::Dist.call(&s, &[NavValue::Landmark(s.landmarks[0])], 0, &mut one),
            Ok(true)
        );
        assert_eq!(one[0], NavValue::Num(0.3));
        assert_eq!(
            Builtin::Dist.call(&s, &[NavValue::Landmark(s.landmarks[0])], 1, &mut one),
            Ok(false)
        );
        assert_eq!(
            Builtin::InGoalWithin.call(&s, &[NavValue::State, NavValue::Num(1.0)], 0, &mut []),
            Ok(true)
        );
        assert_eq!(
            Builtin::InGoal.call(&s, &[NavValue::State], 0, &mut []),
            Ok(false)
        );
    }

    #[test]
    fn every_builtin_accepts_its_own_signature() {
        // Goal within tolerance and an obstacle behind, so every test built-in holds.
        let mut s = state(
            vec![lm(0.3, -1.6, LandmarkKind::Moving)],
            Some(Point { x: 1.2, y: 1.1 }),
        );
        s.rear = true;
        for b in Builtin::ALL {
            let sig = b.signature();
            let inputs: Vec<NavValue> = sig
                .params
                .iter()
                .filter(|p| p.mode == NavMode::In)
                .map(|p| match p.ty {
                    NavType::State => NavValue::State,
                    NavType::Landmark => NavValue::Landmark(s.landmarks[0]),
                    NavType::Meters | NavType::Radians => NavValue::Num(1.5),
                    NavType::LandmarkKind => NavValue::Kind(LandmarkKind::Wall),
                })
                .collect();
            let mut outputs = vec![NavValue::State; sig.output_count()];
            assert_eq!(
                b.call(&s, &inputs, 0, &mut outputs),
                Ok(true),
                "{}",
                b.name()
            );
            assert!(
                outputs.iter().all(|o| *o != NavValue::State),
                "{} binds its outputs",
                b.name()
            );
        }
    }

    #[test]
    fn call_reports_signature_violations() {
        let s = state(vec![], None);
        assert_eq!(
            Builtin::Dist.call(&s, &[NavValue::State], 0, &mut [NavValue::State]),
            Err(CallError::Type)
        );
        assert_eq!(
            Builtin::Rear.call(&s, &[], 0, &mut []),
            Err(CallError::Arity)
        );
        assert_eq!(
            Builtin::InGoalWithin.call(&s, &[NavValue::State, NavValue::State], 0, &mut []),
            Err(CallError::Type)
        );
    }

    #[test]
    fn the_table_is_consistent() {
        // The declarations as `.trp` text are built and printed by the compiler
        // (`trp_compiler::nav_decls`), which checks them against nav.trp.
        for b in Builtin::ALL {
            assert_eq!(Builtin::from_name(b.name()), Some(b));
            let sig = b.signature();
            assert!(
                sig.input_count() >= 1,
                "{} takes its state or landmark",
                b.name()
            );
            assert_eq!(
                sig.input_count() + sig.output_count(),
                sig.params.len() + usize::from(sig.result.is_some())
            );
        }
    }
}
