//! The real maps of ../shared/data/maps (or `TRP_REAL_DATA`) load with map_server's semantics,
//! the grid caster agrees with an exact cell walk on them, and a goto demonstration on
//! willow-full reaches a goal 10 m away. With CI=true missing data fails these tests.

mod common;

use std::sync::Arc;
use trp_runtime::{Point, Pose};
use trp_sim::demo::{demonstrator, Skill, WanderStyle};
use trp_sim::episode::{self, Driver, Outcome, RunOptions};
use trp_sim::geometry::pt;
use trp_sim::{rng, Perception, Sim, World};

fn load(name: &str) -> Option<Arc<World>> {
    let dir = common::real_maps()?;
    Some(Arc::new(
        World::load(&dir.join(name)).unwrap_or_else(|e| panic!("{e}")),
    ))
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn the_three_real_maps_load_with_free_and_blocked_cells() {
    for (name, w, h) in [
        ("willow-full.yaml", 540, 587),
        ("stage_autolab.yaml", 809, 689),
        ("stage_cave.yaml", 500, 500),
    ] {
        let Some(world) = load(name) else { return };
        let grid = world.grid.as_ref().unwrap();
        assert_eq!((grid.width, grid.height), (w, h), "{name}");
        let free = (0..h)
            .flat_map(|j| (0..w).map(move |i| (i, j)))
            .filter(|&(i, j)| !grid.blocked_cell(i, j))
            .count();
        let share = free as f64 / (w * h) as f64;
        assert!(share > 0.05 && share < 0.99, "{name}: {share} free");
        // Outside the image is blocked, even where the image has no wall (the cave).
        let (min, max) = grid.extent();
        assert!(grid.blocked_at(pt(min.x - 0.5, min.y + 1.0)));
        assert!(grid.blocked_at(pt(max.x + 0.5, max.y - 1.0)));
    }
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn willow_unknown_cells_block() {
    let Some(world) = load("willow-full.yaml") else {
        return;
    };
    let grid = world.grid.as_ref().unwrap();
    // Value 206 is p = 0.19, between free_thresh 0.1 and occupied_thresh 0.65: unknown.
    let dir = common::real_maps().unwrap();
    let img = image::open(dir.join("stage_ros_willow-full.pgm"))
        .unwrap()
        .into_luma8();
    let (w, h) = img.dimensions();
    let mut unknown = 0;
    for (x, y, px) in img.enumerate_pixels() {
        if px.0[0] == 206 {
            unknown += 1;
            assert!(grid.blocked_cell(x as usize, (h - 1 - y) as usize));
        } else if px.0[0] == 255 {
            assert!(!grid.blocked_cell(x as usize, (h - 1 - y) as usize));
        }
    }
    assert!(unknown > 1000, "{unknown} unknown cells of {}", w * h);
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn ray_marching_agrees_with_the_cell_walk_on_willow() {
    let Some(world) = load("willow-full.yaml") else {
        return;
    };
    let grid = world.grid.as_ref().unwrap();
    let mut r = rng::episode_rng(5, 0);
    let mut checked = 0;
    while checked < 2000 {
        let p = pt(
            rand::Rng::gen_range(&mut r, 0.0..54.0),
            rand::Rng::gen_range(&mut r, 0.0..58.7),
        );
        if grid.blocked_at(p) {
            continue;
        }
        let a: f64 = rand::Rng::gen_range(&mut r, -std::f64::consts::PI..std::f64::consts::PI);
        let dir = pt(a.cos(), a.sin());
        let m = grid.cast(p, dir, 8.0);
        let d = grid.cast_dda(p, dir, 8.0);
        match (m, d) {
            (Some(m), Some(d)) => assert!((m - d).abs() < 1e-6, "{p:?} {a}: {m} vs {d}"),
            (None, None) => {}
            // Near the range limit one may stop just short of the other.
            (m, d) => assert!(
                m.or(d).unwrap() > 8.0 - grid.resolution,
                "{p:?} {a}: {m:?} vs {d:?}"
            ),
        }
        checked += 1;
    }
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn goto_on_willow_reaches_a_goal_ten_metres_away() {
    let Some(world) = load("willow-full.yaml") else {
        return;
    };
    let mut r = rng::episode_rng(3, 0);
    let mut reached = 0;
    let tries = 5;
    for k in 0..tries {
        // A free start and a free goal 10 m away (straight-line), reachable on the map.
        let (start, goal) = loop {
            let p = episode::free_point(&world, &[], &mut r).unwrap();
            let a: f64 = rand::Rng::gen_range(&mut r, -std::f64::consts::PI..std::f64::consts::PI);
            let g = Point {
                x: p.x + 10.0 * a.cos(),
                y: p.y + 10.0 * a.sin(),
            };
            // Reachable through the building (a route at most 1.5 times the straight line),
            // not only the long way round.
            let route = trp_sim::planner::Planner::new(&world, 0.1).plan(p, g, 0.4, 0.26, &[]);
            let length = route.map(|r| {
                r.windows(2)
                    .map(|w| (w[0].x - w[1].x).hypot(w[0].y - w[1].y))
                    .sum::<f64>()
            });
            if world.disc_is_free(g, 0.45) && length.is_some_and(|l| l <= 15.0) {
                break (
                    Pose {
                        x: p.x,
                        y: p.y,
                        theta: a,
                    },
                    g,
                );
            }
        };
        let mut er = rng::episode_rng(3, k + 1);
        let mut sim = Sim::new(Arc::clone(&world), start, Some(goal), &mut er);
        let mut teacher = demonstrator(Skill::Goto, WanderStyle::Cautious, rng::split(&mut er));
        let options = RunOptions {
            skill: Skill::Goto,
            max_ticks: 3000,
            stop_on_collision: false,
        };
        let s = episode::run(
            &mut sim,
            &mut Driver::Teacher(teacher.as_mut()),
            &mut Perception::without_landmarks(),
            &options,
            k,
            |_| Ok(()),
        )
        .unwrap();
        eprintln!(
            "willow goto {k}: {:?} in {} ticks, {} m, {} collisions",
            s.outcome, s.ticks, s.distance, s.collisions
        );
        if let Some(dir) = std::env::var_os("TRP_SIM_SVG_DIR") {
            let svg = trp_sim::draw::draw_episode(&world, &sim);
            let _ = std::fs::write(
                std::path::Path::new(&dir).join(format!("willow-goto-{k}.svg")),
                svg,
            );
        }
        reached += usize::from(s.outcome == Outcome::Goal && s.collisions == 0);
    }
    assert_eq!(reached, tries as usize);
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn a_demonstration_runs_on_every_real_map() {
    for name in ["stage_autolab.yaml", "stage_cave.yaml"] {
        let Some(world) = load(name) else { return };
        let mut r = rng::episode_rng(8, 0);
        let (start, goal) = episode::setup(&world, Skill::Wander, None, None, &mut r).unwrap();
        let mut sim = Sim::new(Arc::clone(&world), start, goal, &mut r);
        let mut teacher = demonstrator(Skill::Wander, WanderStyle::Cautious, rng::split(&mut r));
        let options = RunOptions {
            skill: Skill::Wander,
            max_ticks: 300,
            stop_on_collision: false,
        };
        let s = episode::run(
            &mut sim,
            &mut Driver::Teacher(teacher.as_mut()),
            &mut Perception::with_landmarks(),
            &options,
            0,
            |_| Ok(()),
        )
        .unwrap();
        assert_eq!(s.outcome, Outcome::Completed, "{name}: {s:?}");
        assert!(s.distance > 1.0, "{name}: drove only {} m", s.distance);
    }
}
