//! Pictures of an episode in the manner of the paper's Fig. 4: the map (blocked cells and
//! walls), the regions, the movers, the robot's path, where it collided, its start and its
//! goal, drawn in world coordinates (metres) inside one flipping group.

use super::svg::Svg;
use crate::sim::Sim;
use crate::world::World;
use crate::world_file::RegionKind;

/// Pixels per metre of the picture.
const SCALE: f64 = 20.0;

/// Decimals of world coordinates (millimetres).
const DECIMALS: usize = 3;

/// The picture of `sim`'s episode so far in `world`.
pub fn draw_episode(world: &World, sim: &Sim) -> String {
    let b = world.bounds;
    let mut svg = Svg::new(b.width() * SCALE, b.height() * SCALE, DECIMALS);
    // World y points up, SVG y down: flip once, in the group transform.
    svg.open_group(&format!(
        r#"transform="translate({:.3},{:.3}) scale({SCALE},{neg})""#,
        -b.min.x * SCALE,
        b.max.y * SCALE,
        neg = -SCALE
    ));
    if let Some(g) = &world.grid {
        // One rectangle per horizontal run of blocked cells keeps big maps small.
        svg.open_group(r##"fill="#404040" shape-rendering="crispEdges""##);
        let r = g.resolution;
        for j in 0..g.height {
            let mut i = 0;
            while i < g.width {
                if !g.blocked_cell(i, j) {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < g.width && g.blocked_cell(i, j) {
                    i += 1;
                }
                svg.rect(
                    (g.origin.x + start as f64 * r, g.origin.y + j as f64 * r),
                    ((i - start) as f64 * r, r),
                    "",
                    None,
                );
            }
        }
        svg.close_group();
    }
    for region in &world.regions {
        let colour = match region.kind {
            RegionKind::Start => "#c8e6c9",
            RegionKind::Goal => "#bbdefb",
            RegionKind::Trap => "#ffe0b2",
            RegionKind::Safe => "#f0f4c3",
        };
        let a = region.area;
        svg.rect(
            (a.min.x, a.min.y),
            (a.width(), a.height()),
            &format!(r#"fill="{colour}" opacity="0.6""#),
            Some(&region.name),
        );
    }
    svg.open_group(r##"stroke="#000000" stroke-width="0.08" stroke-linecap="round""##);
    for s in world.walls.segments() {
        svg.line((s.a.x, s.a.y), (s.b.x, s.b.y), "");
    }
    svg.close_group();
    for m in sim.movers().iter().chain(sim.leader()) {
        svg.circle(
            (m.pos.x, m.pos.y),
            m.spec.radius,
            r##"fill="#9575cd""##,
            Some(&m.spec.name),
        );
    }
    let path: Vec<(f64, f64)> = sim.path().iter().map(|p| (p.x, p.y)).collect();
    svg.polyline(
        &path,
        r##"stroke="#1e88e5" stroke-width="0.06" stroke-linejoin="round""##,
    );
    if let Some(first) = sim.path().first() {
        svg.circle(
            (first.x, first.y),
            0.25,
            r##"fill="none" stroke="#2e7d32" stroke-width="0.06""##,
            None,
        );
    }
    let p = sim.pose();
    svg.circle((p.x, p.y), 0.25, r##"fill="#1e88e5" opacity="0.7""##, None);
    svg.line(
        (p.x, p.y),
        (p.x + 0.35 * p.theta.cos(), p.y + 0.35 * p.theta.sin()),
        r##"stroke="#0d47a1" stroke-width="0.05""##,
    );
    for c in sim.collisions() {
        let d = 0.2;
        svg.segments(
            &[
                ((c.x - d, c.y - d), (c.x + d, c.y + d)),
                ((c.x - d, c.y + d), (c.x + d, c.y - d)),
            ],
            r##"stroke="#e53935" stroke-width="0.08""##,
        );
    }
    if let Some(g) = sim.goal() {
        svg.circle(
            (g.x, g.y),
            trp_runtime::nav::GOAL_TOLERANCE,
            r##"fill="none" stroke="#e53935" stroke-width="0.06" stroke-dasharray="0.15 0.1""##,
            None,
        );
        svg.circle((g.x, g.y), 0.08, r##"fill="#e53935""##, None);
    }
    svg.close_group();
    svg.finish()
}
