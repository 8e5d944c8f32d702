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

pub fn parse_pose(s: &str) -> Result<Pose, String> {
    let v = numbers(s, 3, "X,Y,THETA in metres and radians")?;
    Ok(Pose {
        x: v[0],
        y: v[1],
        theta: v[2],
    })
}

pub fn parse_goal(s: &str) -> Result<Point, String> {
    let v = numbers(s, 2, "X,Y in metres")?;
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
}
