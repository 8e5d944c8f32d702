//! Command-line value parsers shared by `trp record`, `trp sim` and `trp teleop`.

use trp_runtime::{Point, Pose};
use trp_sim::demo::{Skill, WanderStyle};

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

/// `X,Y,THETA`: finite, within ±1e6, the heading normalised to (-pi, pi].
pub fn parse_pose(s: &str) -> Result<Pose, String> {
    let v = numbers(s, 3, "X,Y,THETA in metres and radians")?;
    within(&v[..2], s, "X and Y (metres)")?;
    within(&v[2..], s, "THETA (radians)")?;
    Ok(Pose {
        x: v[0],
        y: v[1],
        theta: trp_runtime::nav::normalize_angle(v[2]),
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_and_goals_parse_and_bad_ones_say_why() {
        assert_eq!(
            parse_pose("1, -2.5, 0.3"),
            Ok(Pose {
                x: 1.0,
                y: -2.5,
                theta: 0.3
            })
        );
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
        let p = parse_pose("1,2,7").unwrap();
        assert!((p.theta - (7.0 - 2.0 * PI)).abs() < 1e-12, "{p:?}");
        assert_eq!(parse_pose("0,0,-3.141592653589793").unwrap().theta, PI);
        let far = parse_pose("0,0,1e6").unwrap().theta;
        assert!(far > -PI && far <= PI, "{far}");
    }
}
