//! Ray casting and tick throughput, each against a plain baseline measured in the same run:
//! ray marching on the distance transform vs an exact DDA cell walk (willow-full), the BVH vs
//! testing every segment (a vector world), and whole simulator ticks with the 361-beam laser.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::Rng;
use std::path::PathBuf;
use std::sync::Arc;
use trp_runtime::{Action, Point, Pose};
use trp_sim::bvh::{cast_brute_force, Fan};
use trp_sim::geometry::pt;
use trp_sim::{rng, Sim, World};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn willow() -> Option<Arc<World>> {
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/data"));
    let path = dir.join("maps/willow-full.yaml");
    path.is_file()
        .then(|| Arc::new(World::load(&path).expect("willow loads")))
}

fn office() -> Arc<World> {
    Arc::new(World::load(&root().join("examples/worlds/office.yaml")).expect("office loads"))
}

/// Free origins and directions, drawn once so both casters see the same rays.
fn rays(world: &World, n: usize) -> Vec<(Point, Point)> {
    let mut r = rng::episode_rng(1, 0);
    let b = world.bounds;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p = pt(r.gen_range(b.min.x..b.max.x), r.gen_range(b.min.y..b.max.y));
        if world.disc_is_free(p, 0.25) {
            let a: f64 = r.gen_range(-std::f64::consts::PI..std::f64::consts::PI);
            out.push((p, pt(a.cos(), a.sin())));
        }
    }
    out
}

fn grid_rays(c: &mut Criterion) {
    let Some(world) = willow() else {
        eprintln!("skipping willow benchmarks: real data missing");
        return;
    };
    let grid = world.grid.as_ref().expect("a map world has a grid");
    let rays = rays(&world, 10_000);
    let mut g = c.benchmark_group("rays/willow-full");
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function(BenchmarkId::new("edt-march", rays.len()), |b| {
        b.iter(|| {
            rays.iter()
                .map(|&(o, d)| grid.cast(o, d, 8.0).unwrap_or(8.0))
                .sum::<f64>()
        })
    });
    g.bench_function(BenchmarkId::new("dda-baseline", rays.len()), |b| {
        b.iter(|| {
            rays.iter()
                .map(|&(o, d)| grid.cast_dda(o, d, 8.0).unwrap_or(8.0))
                .sum::<f64>()
        })
    });
    g.finish();
}

fn vector_rays(c: &mut Criterion) {
    let world = office();
    let rays = rays(&world, 10_000);
    let segments = world.walls.segments().to_vec();
    let mut g = c.benchmark_group("rays/office");
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function(BenchmarkId::new("bvh", rays.len()), |b| {
        b.iter(|| {
            rays.iter()
                .map(|&(o, d)| world.walls.cast(o, d, 8.0).unwrap_or(8.0))
                .sum::<f64>()
        })
    });
    // The same number of rays as 361-beam scans from the rays' origins (the simulator's way).
    let fans: Vec<(Point, f64)> = rays
        .iter()
        .step_by(361)
        .map(|&(o, d)| (o, d.y.atan2(d.x)))
        .collect();
    let step = std::f64::consts::PI / 360.0;
    let mut dirs = Vec::with_capacity(361);
    let mut out = vec![8.0; 361];
    let mut scratch = Vec::new();
    g.throughput(Throughput::Elements((fans.len() * 361) as u64));
    g.bench_function(BenchmarkId::new("bvh-fan-361", fans.len() * 361), |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &(o, heading) in &fans {
                let first = heading - std::f64::consts::FRAC_PI_2;
                dirs.clear();
                dirs.extend((0..361).map(|k| {
                    let a = first + k as f64 * step;
                    pt(a.cos(), a.sin())
                }));
                out.fill(8.0);
                let fan = Fan {
                    origin: o,
                    dirs: &dirs,
                    first,
                    step,
                    max: 8.0,
                };
                world.walls.cast_fan(&fan, &mut out, &mut scratch);
                sum += out.iter().sum::<f64>();
            }
            sum
        })
    });
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function(BenchmarkId::new("all-segments-baseline", rays.len()), |b| {
        b.iter(|| {
            rays.iter()
                .map(|&(o, d)| cast_brute_force(&segments, o, d, 8.0).unwrap_or(8.0))
                .sum::<f64>()
        })
    });
    g.finish();
}

fn ticks(c: &mut Criterion) {
    let mut g = c.benchmark_group("ticks");
    g.throughput(Throughput::Elements(1));
    let mut worlds = vec![(
        "office",
        office(),
        Pose {
            x: 2.5,
            y: 5.0,
            theta: 0.0,
        },
    )];
    if let Some(w) = willow() {
        let start = rays(&w, 1)[0].0;
        worlds.push((
            "willow-full",
            w,
            Pose {
                x: start.x,
                y: start.y,
                theta: 0.0,
            },
        ));
    }
    for (name, world, start) in worlds {
        let mut sim = Sim::new(world, start, None, &mut rng::episode_rng(0, 0));
        // Turning on the spot: every tick casts all 361 beams and the sonars from a new heading.
        g.bench_function(BenchmarkId::new("361-beam", name), |b| {
            b.iter(|| sim.step(Action::TurnLeft))
        });
    }
    g.finish();
}

criterion_group!(benches, grid_rays, vector_rays, ticks);
criterion_main!(benches);
