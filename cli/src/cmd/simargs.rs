//! Command-line value parsers shared by `trp record`, `trp sim` and `trp teleop`.

use trp_runtime::{Point, Pose};
use trp_sim::demo::{Skill, WanderStyle};
use trp_sim::guide::Guidance;

fn numbers(s: &str, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(format!("expected {what}, got `{s}`"));
    }
    parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("`{p}` is not a finite number (expected {what})")),
        })
        .collect()
}

/// Positions beyond this are no place in any world (see `trp_sim::world::MAX_COORD`), and
/// headings beyond it are no angle anyone means; both are usage errors.
const LIMIT: f64 = trp_sim::world::MAX_COORD;

fn within(v: &[f64], s: &str, what: &str) -> Result<(), String> {
    match v.iter().find(|x| x.abs() > LIMIT) {
        Some(x) => Err(format!(
            "`{x:e}` in `{s}` is too large: {what} must lie within ±{LIMIT:e}"
        )),
        None => Ok(()),
    }
}

/// `X,Y,THETA`: X and Y in metres, THETA in degrees as in a world file's `robot.start` (or
/// with a unit: `90deg`, `1.57rad`); finite, within ±1e6, the heading normalised to (-pi, pi].
pub fn parse_pose(s: &str) -> Result<Pose, String> {
    const WHAT: &str = "X,Y,THETA (metres, metres, degrees; or THETA with a unit: 90deg, 1.57rad)";
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, theta] = parts[..] else {
        return Err(format!("expected {WHAT}, got `{s}`"));
    };
    let (theta, to_radians) = match (theta.strip_suffix("rad"), theta.strip_suffix("deg")) {
        (Some(t), _) => (t.trim_end(), 1.0),
        (None, Some(t)) => (t.trim_end(), std::f64::consts::PI / 180.0),
        (None, None) => (theta, std::f64::consts::PI / 180.0),
    };
    let v = numbers(&format!("{x},{y},{theta}"), 3, WHAT)?;
    within(&v[..2], s, "X and Y (metres)")?;
    within(&v[2..], s, "THETA")?;
    Ok(Pose {
        x: v[0],
        y: v[1],
        theta: trp_runtime::nav::normalize_angle(v[2] * to_radians),
    })
}

/// The most ticks one episode may run: 10^6 ticks are 27.8 hours of robot time at 10 Hz.
pub const MAX_TICKS: u64 = 1_000_000;

/// `--ticks N`: at least 1 (a 0-tick episode tests nothing) and at most [`MAX_TICKS`].
pub fn parse_ticks(s: &str) -> Result<u64, String> {
    match s.trim().parse::<u64>() {
        Ok(0) => Err("0 ticks run nothing: give at least 1".to_string()),
        Ok(n) if n <= MAX_TICKS => Ok(n),
        Ok(n) => Err(format!(
            "{n} ticks is more than the limit of {MAX_TICKS} (27.8 hours at 10 Hz)"
        )),
        Err(_) => Err(format!("`{s}` is not a number of ticks")),
    }
}

/// The most episodes one `trp record` makes.
pub const MAX_EPISODES: u64 = 100_000;

/// `--episodes N`: from 1 to [`MAX_EPISODES`].
pub fn parse_episodes(s: &str) -> Result<u64, String> {
    match s.trim().parse::<u64>() {
        Ok(0) => Err("0 episodes record nothing: give at least 1".to_string()),
        Ok(n) if n <= MAX_EPISODES => Ok(n),
        Ok(n) => Err(format!(
            "{n} episodes is more than the limit of {MAX_EPISODES}"
        )),
        Err(_) => Err(format!("`{s}` is not a number of episodes")),
    }
}

pub fn parse_goal(s: &str) -> Result<Point, String> {
    let v = numbers(s, 2, "X,Y in metres")?;
    within(&v, s, "X and Y (metres)")?;
    Ok(Point { x: v[0], y: v[1] })
}

pub fn parse_skill(s: &str) -> Result<Skill, String> {
    Skill::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Skill::ALL.iter().map(|k| k.name()).collect();
        format!(
            "unknown skill `{s}` (expected one of: {})",
            names.join(", ")
        )
    })
}

pub fn parse_style(s: &str) -> Result<WanderStyle, String> {
    WanderStyle::from_name(s)
        .ok_or_else(|| format!("unknown style `{s}` (expected cautious or daring)"))
}

/// `--guide none|route` ([`trp_sim::guide`]).
pub fn parse_guidance(s: &str) -> Result<Guidance, String> {
    Guidance::from_name(s).ok_or_else(|| format!("unknown guidance `{s}` (have: none, route)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_and_goals_parse_and_bad_ones_say_why() {
        assert_eq!(
            parse_pose("1, -2.5, 0.3rad"),
            Ok(Pose {
                x: 1.0,
                y: -2.5,
                theta: 0.3
            })
        );
        let deg = parse_pose("1,2,90").unwrap().theta;
        assert!((deg - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{deg}");
        assert_eq!(parse_pose("1,2,90 deg").unwrap().theta, deg);
        assert!(parse_pose("1,2,90grad")
            .unwrap_err()
            .contains("finite number"));
        assert_eq!(parse_goal("4,5"), Ok(Point { x: 4.0, y: 5.0 }));
        assert!(parse_pose("1,2").unwrap_err().contains("X,Y,THETA"));
        assert!(parse_goal("1,nan")
            .unwrap_err()
            .contains("not a finite number"));
        assert!(parse_skill("fly").unwrap_err().contains("wander"));
    }

    #[test]
    fn huge_poses_are_usage_errors_and_headings_are_normalised() {
        use std::f64::consts::PI;
        for bad in ["2,2,1e308", "1e300,1,0", "1,-1e17,0"] {
            let e = parse_pose(bad).unwrap_err();
            assert!(e.contains("too large") && e.contains("1e6"), "{bad}: {e}");
        }
        assert!(parse_goal("1000000.5,0").unwrap_err().contains("too large"));
        let p = parse_pose("1,2,7rad").unwrap();
        assert!((p.theta - (7.0 - 2.0 * PI)).abs() < 1e-12, "{p:?}");
        assert_eq!(parse_pose("0,0,-3.141592653589793rad").unwrap().theta, PI);
        assert_eq!(parse_pose("0,0,-180").unwrap().theta, PI);
        let far = parse_pose("0,0,1e6").unwrap().theta;
        assert!(far > -PI && far <= PI, "{far}");
    }

    #[test]
    fn ticks_and_episodes_are_at_least_one_and_bounded() {
        assert!(parse_ticks("0").unwrap_err().contains("at least 1"));
        assert!(parse_ticks("18446744073709551615")
            .unwrap_err()
            .contains("limit"));
        assert_eq!(parse_ticks("1"), Ok(1));
        assert_eq!(parse_ticks(&MAX_TICKS.to_string()), Ok(MAX_TICKS));
        assert!(parse_ticks("-3").unwrap_err().contains("not a number"));
        assert!(parse_episodes("0").unwrap_err().contains("at least 1"));
        assert_eq!(parse_episodes("3"), Ok(3));
    }
}
