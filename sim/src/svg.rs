//! SVG pictures of an episode in the manner of the paper's Fig. 4: the map (blocked cells and
//! walls), the regions, the robot's path, where it collided, its start and its goal.

use crate::sim::Sim;
use crate::world::World;
use std::fmt::Write;

/// Pixels per metre of the picture.
const SCALE: f64 = 20.0;

/// The picture of `sim`'s episode so far.
pub fn render(world: &World, sim: &Sim) -> String {
    let b = world.bounds;
    let (w, h) = (b.width() * SCALE, b.height() * SCALE);
    // World y points up, SVG y down: flip once, in the group transform.
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}">"#
    );
    let _ = writeln!(
        out,
        r##"<rect width="100%" height="100%" fill="#ffffff"/>"##
    );
    let _ = writeln!(
        out,
        r#"<g transform="translate({:.3},{:.3}) scale({SCALE},{neg})">"#,
        -b.min.x * SCALE,
        b.max.y * SCALE,
        neg = -SCALE
    );
    if let Some(g) = &world.grid {
        // One rectangle per horizontal run of blocked cells keeps big maps small.
        let _ = writeln!(out, r##"<g fill="#404040" shape-rendering="crispEdges">"##);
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
                let _ = writeln!(
                    out,
                    r#"<rect x="{:.3}" y="{:.3}" width="{:.3}" height="{r:.3}"/>"#,
                    g.origin.x + start as f64 * r,
                    g.origin.y + j as f64 * r,
                    (i - start) as f64 * r
                );
            }
        }
        let _ = writeln!(out, "</g>");
    }
    for region in &world.regions {
        let colour = match region.kind {
            crate::world_file::RegionKind::Start => "#c8e6c9",
            crate::world_file::RegionKind::Goal => "#bbdefb",
            crate::world_file::RegionKind::Trap => "#ffe0b2",
            crate::world_file::RegionKind::Safe => "#f0f4c3",
        };
        let a = region.area;
        let _ = writeln!(
            out,
            r#"<rect x="{:.3}" y="{:.3}" width="{:.3}" height="{:.3}" fill="{colour}" opacity="0.6"><title>{}</title></rect>"#,
            a.min.x,
            a.min.y,
            a.width(),
            a.height(),
            xml_escape(&region.name)
        );
    }
    let _ = writeln!(
        out,
        r##"<g stroke="#000000" stroke-width="0.08" stroke-linecap="round">"##
    );
    for s in world.walls.segments() {
        let _ = writeln!(
            out,
            r#"<line x1="{:.3}" y1="{:.3}" x2="{:.3}" y2="{:.3}"/>"#,
            s.a.x, s.a.y, s.b.x, s.b.y
        );
    }
    let _ = writeln!(out, "</g>");
    for m in sim.movers().iter().chain(sim.leader()) {
        let _ = writeln!(
            out,
            r##"<circle cx="{:.3}" cy="{:.3}" r="{:.3}" fill="#9575cd"><title>{}</title></circle>"##,
            m.pos.x,
            m.pos.y,
            m.spec.radius,
            xml_escape(&m.spec.name)
        );
    }
    let points: Vec<String> = sim
        .path()
        .iter()
        .map(|p| format!("{:.3},{:.3}", p.x, p.y))
        .collect();
    let _ = writeln!(
        out,
        r##"<polyline points="{}" fill="none" stroke="#1e88e5" stroke-width="0.06" stroke-linejoin="round"/>"##,
        points.join(" ")
    );
    if let Some(first) = sim.path().first() {
        let _ = writeln!(
            out,
            r##"<circle cx="{:.3}" cy="{:.3}" r="0.25" fill="none" stroke="#2e7d32" stroke-width="0.06"/>"##,
            first.x, first.y
        );
    }
    let p = sim.pose();
    let _ = writeln!(
        out,
        r##"<circle cx="{:.3}" cy="{:.3}" r="0.25" fill="#1e88e5" opacity="0.7"/><line x1="{:.3}" y1="{:.3}" x2="{:.3}" y2="{:.3}" stroke="#0d47a1" stroke-width="0.05"/>"##,
        p.x,
        p.y,
        p.x,
        p.y,
        p.x + 0.35 * p.theta.cos(),
        p.y + 0.35 * p.theta.sin()
    );
    for c in sim.collisions() {
        let d = 0.2;
        let _ = writeln!(
            out,
            r##"<path d="M{:.3},{:.3} L{:.3},{:.3} M{:.3},{:.3} L{:.3},{:.3}" stroke="#e53935" stroke-width="0.08"/>"##,
            c.x - d,
            c.y - d,
            c.x + d,
            c.y + d,
            c.x - d,
            c.y + d,
            c.x + d,
            c.y - d
        );
    }
    if let Some(g) = sim.goal() {
        let _ = writeln!(
            out,
            r##"<circle cx="{:.3}" cy="{:.3}" r="{:.3}" fill="none" stroke="#e53935" stroke-width="0.06" stroke-dasharray="0.15 0.1"/><circle cx="{:.3}" cy="{:.3}" r="0.08" fill="#e53935"/>"##,
            g.x,
            g.y,
            trp_runtime::nav::GOAL_TOLERANCE,
            g.x,
            g.y
        );
    }
    let _ = writeln!(out, "</g>\n</svg>");
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
