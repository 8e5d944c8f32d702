//! The simulator against geometry: laser ranges in a known world (exact without noise, within
//! the noise model with it), collisions that stop the robot outside the wall, and
//! byte-identical traces for the same seed.

mod common;

use std::path::Path;
use std::sync::Arc;
use trp_runtime::{Action, Pose};
use trp_sim::geometry::pt;
use trp_sim::robot::RADIUS;
use trp_sim::world_file::WorldFile;
use trp_sim::{rng, Sim, World};

/// A 10 x 6 m box room with a disc-free interior and a pillar, from YAML text.
fn room(extra: &str) -> Arc<World> {
    let text = format!(
        "walls:\n  - {{from: [0, 0], to: [10, 0]}}\n  - {{from: [10, 0], to: [10, 6]}}\n  - {{from: [10, 6], to: [0, 6]}}\n  - {{from: [0, 6], to: [0, 0]}}\n{extra}"
    );
    let file: WorldFile = serde_norway::from_str(&text).unwrap();
    Arc::new(World::from_file(Path::new("room.yaml"), &file).unwrap())
}

#[test]
fn noiseless_laser_reads_the_analytic_distances() {
    let world = room("laser: {noise_sigma: 0}\nsonar: {noise_sigma: 0}\n");
    let start = Pose {
        x: 4.0,
        y: 2.0,
        theta: 0.3,
    };
    let sim = Sim::new(world, start, None, &mut rng::episode_rng(0, 0));
    let scan = sim.scan();
    assert_eq!(scan.ranges.len(), 361);
    for (i, &r) in scan.ranges.iter().enumerate() {
        let a = start.theta + scan.angle(i);
        let (c, s) = (a.cos(), a.sin());
        // Distance to each of the four walls along the beam; the nearest positive one wins.
        let mut expect = f64::INFINITY;
        for (t, ok) in [
            ((10.0 - 4.0) / c, c > 0.0),
            ((0.0 - 4.0) / c, c < 0.0),
            ((6.0 - 2.0) / s, s > 0.0),
            ((0.0 - 2.0) / s, s < 0.0),
        ] {
            if ok {
                expect = expect.min(t);
            }
        }
        let expect = if expect < 8.0 {
            (expect * 1000.0).round() / 1000.0
        } else {
            8.0
        };
        assert!((r - expect).abs() <= 1e-9, "beam {i}: {r} vs {expect}");
    }
}

#[test]
fn noisy_laser_errors_follow_the_noise_model() {
    let sigma = 0.05;
    let world = room(&format!("laser: {{noise_sigma: {sigma}}}\n"));
    let start = Pose {
        x: 5.0,
        y: 3.0,
        theta: 0.0,
    };
    let mut errors = Vec::new();
    let mut sim = Sim::new(world, start, None, &mut rng::episode_rng(9, 0));
    for _ in 0..50 {
        let scan = sim.scan();
        for (i, &r) in scan.ranges.iter().enumerate() {
            let a = scan.angle(i);
            let (c, s) = (a.cos(), a.sin());
            let mut expect = (10.0 - 5.0) / c;
            if s > 0.0 {
                expect = expect.min(3.0 / s);
            } else if s < 0.0 {
                expect = expect.min(-3.0 / s);
            }
            if expect < 7.5 {
                errors.push(r - expect);
            }
        }
        sim.step(Action::Stop);
    }
    let n = errors.len() as f64;
    let mean = errors.iter().sum::<f64>() / n;
    let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(mean.abs() < 0.005, "mean error {mean}");
    assert!((sd - sigma).abs() < 0.005, "sd {sd} vs sigma {sigma}");
    // Gaussian tails: almost nothing beyond 4 sigma.
    let far = errors.iter().filter(|e| e.abs() > 4.0 * sigma).count();
    assert!(far as f64 / n < 0.001, "{far} of {n} beyond 4 sigma");
}

#[test]
fn a_moving_person_shows_up_in_the_scan_at_its_distance() {
    let world = room(
        "laser: {noise_sigma: 0}\nmovers:\n  - {name: p, radius: 0.3, speed: 0, path: [[7, 2]]}\n",
    );
    let sim = Sim::new(
        world,
        Pose {
            x: 2.0,
            y: 2.0,
            theta: 0.0,
        },
        None,
        &mut rng::episode_rng(0, 0),
    );
    let ahead = sim.scan().ranges[180];
    assert!((ahead - 4.7).abs() < 1e-9, "{ahead}");
}

#[test]
fn driving_into_a_wall_records_a_collision_and_stops_outside_it() {
    let world = room("");
    let mut sim = Sim::new(
        world,
        Pose {
            x: 5.0,
            y: 3.0,
            theta: 0.0,
        },
        None,
        &mut rng::episode_rng(1, 0),
    );
    let mut hits = 0;
    for _ in 0..200 {
        hits += usize::from(sim.step(Action::GoFwd));
        let p = sim.pose();
        assert!(
            p.x <= 10.0 - RADIUS + 1e-9,
            "inside the wall at x = {}",
            p.x
        );
    }
    assert!(hits > 0);
    assert_eq!(
        sim.collisions().len(),
        1,
        "one continuous contact is one collision"
    );
    let p = sim.pose();
    assert!(
        10.0 - RADIUS - p.x < 0.05 + 1e-9,
        "stopped {} m short",
        10.0 - RADIUS - p.x
    );
    // Backing away ends the contact; driving in again is a second collision.
    for _ in 0..10 {
        assert!(!sim.step(Action::GoBackward));
    }
    for _ in 0..30 {
        sim.step(Action::GoFwd);
    }
    assert_eq!(sim.collisions().len(), 2);
}

#[test]
fn thin_walls_are_never_tunnelled_through() {
    // A wall 1 mm thick across the room: every sub-step must see it.
    let text = "walls:\n  - {from: [0, 0], to: [10, 0]}\n  - {from: [10, 0], to: [10, 6]}\n  - {from: [10, 6], to: [0, 6]}\n  - {from: [0, 6], to: [0, 0]}\n  - {from: [6, 0], to: [6, 6]}\n";
    let file: WorldFile = serde_norway::from_str(text).unwrap();
    let world = Arc::new(World::from_file(Path::new("thin.yaml"), &file).unwrap());
    for k in 0..20 {
        let theta = -0.6 + 0.06 * f64::from(k);
        let mut sim = Sim::new(
            Arc::clone(&world),
            Pose {
                x: 3.0,
                y: 3.0,
                theta,
            },
            None,
            &mut rng::episode_rng(2, k as u64),
        );
        for _ in 0..150 {
            sim.step(Action::GoFwd);
        }
        assert!(
            sim.pose().x < 6.0 - RADIUS + 1e-9,
            "passed the wall at heading {theta}"
        );
        assert!(!sim.collisions().is_empty());
    }
}

#[test]
fn the_same_seed_gives_byte_identical_traces() {
    let world = common::world("people_hall.yaml");
    let record = |seed: u64| {
        let mut out = Vec::new();
        let mut rng = rng::episode_rng(seed, 4);
        let (start, goal) =
            trp_sim::episode::setup(&world, trp_sim::Skill::Wander, None, None, &mut rng).unwrap();
        let mut sim = Sim::new(Arc::clone(&world), start, goal, &mut rng);
        let mut teacher = trp_sim::demonstrator(
            trp_sim::Skill::Wander,
            trp_sim::WanderStyle::Daring,
            rng::split(&mut rng),
        );
        let options = trp_sim::RunOptions {
            skill: trp_sim::Skill::Wander,
            max_ticks: 300,
            stop_on_collision: false,
        };
        trp_sim::episode::run(
            &mut sim,
            &mut trp_sim::Driver::Teacher(teacher.as_mut()),
            &mut trp_sim::Perception::without_landmarks(),
            &options,
            4,
            |r| {
                serde_json::to_writer(&mut out, r)?;
                out.push(b'\n');
                Ok(())
            },
        )
        .unwrap();
        out
    };
    let a = record(11);
    assert_eq!(a, record(11));
    assert_ne!(a, record(12));
    assert_eq!(a.iter().filter(|&&b| b == b'\n').count(), 301);
}

#[test]
fn disc_queries_agree_with_the_walls() {
    let world = room("");
    assert!(world.disc_is_free(pt(5.0, 3.0), RADIUS));
    assert!(!world.disc_is_free(pt(0.2, 3.0), RADIUS));
    assert!((world.clearance(pt(1.0, 3.0), 5.0) - 1.0).abs() < 1e-12);
}

mod never_inside {
    use super::*;
    use proptest::prelude::*;

    fn action(k: u8) -> Action {
        [
            Action::GoFwd,
            Action::GoFwd,
            Action::GoFwd,
            Action::GoBackward,
            Action::TurnLeft,
            Action::TurnRight,
            Action::Stop,
        ][k as usize % 7]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Whatever it is told to do among random walls and a person, the robot's disc never
        /// overlaps a wall or the person: collisions stop it outside.
        #[test]
        fn the_robot_never_ends_a_tick_inside_anything(
            walls in prop::collection::vec((0.5..9.5f64, 0.5..5.5f64, -3.2..3.2f64, 0.2..4.0f64), 1..12),
            actions in prop::collection::vec(0u8..7, 50..300),
            seed in 0u64..1000,
        ) {
            let mut extra = String::from("walls:\n");
            for (x, y, a, len) in &walls {
                extra += &format!("  - {{from: [{x}, {y}], to: [{}, {}]}}\n", x + len * a.cos(), y + len * a.sin());
            }
            extra += "movers:\n  - {name: p, radius: 0.3, speed: 0.5, random_walk: {min: [0.5, 0.5], max: [9.5, 5.5]}}\n";
            let text = format!(
                "{}{}",
                "walls:\n  - {from: [0, 0], to: [10, 0]}\n  - {from: [10, 0], to: [10, 6]}\n  - {from: [10, 6], to: [0, 6]}\n  - {from: [0, 6], to: [0, 0]}\n",
                extra.trim_start_matches("walls:\n")
            );
            let file: WorldFile = serde_norway::from_str(&text).unwrap();
            let world = Arc::new(World::from_file(Path::new("random.yaml"), &file).unwrap());
            let mut r = rng::episode_rng(seed, 0);
            let Some(p) = trp_sim::episode::free_point(&world, &[], &mut r) else { return Ok(()) };
            let mut sim = Sim::new(Arc::clone(&world), Pose { x: p.x, y: p.y, theta: 0.0 }, None, &mut r);
            for k in actions {
                sim.step(action(k));
                let here = sim.pose();
                let c = pt(here.x, here.y);
                prop_assert!(world.walls.distance(c, 1.0) >= RADIUS - 1e-9, "inside a wall at {:?}", here);
                for d in sim.discs() {
                    prop_assert!(trp_sim::geometry::dist(d.center, c) >= d.radius + RADIUS - 1e-9, "inside a person at {:?}", here);
                }
            }
        }
    }
}
