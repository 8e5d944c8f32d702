//! Landmark extraction on ray-cast scans with SICK-like Gaussian range noise (1 cm), seeded so
//! every run sees the same scans: the geometric checks of the noise-free unit tests must still
//! hold over many noisy scans.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use trp_runtime::landmarks::{extract, LandmarkParams};
use trp_runtime::{Landmark, LandmarkKind, Scan};

/// Segments `((x1, y1), (x2, y2))` in the robot frame.
type Segment = ((f64, f64), (f64, f64));

/// Standard normal sample (Box-Muller), so no distribution crate is needed.
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn noisy_scan(walls: &[Segment], beams: usize, sigma: f64, rng: &mut ChaCha8Rng) -> Scan {
    let inc = PI / (beams - 1) as f64;
    let ranges = (0..beams)
        .map(|i| {
            let a = -PI / 2.0 + i as f64 * inc;
            let (dx, dy) = (a.cos(), a.sin());
            let hit = walls
                .iter()
                .filter_map(|&((x1, y1), (x2, y2))| {
                    let (ex, ey) = (x2 - x1, y2 - y1);
                    let denom = dx * ey - dy * ex;
                    if denom.abs() < 1e-12 {
                        return None;
                    }
                    let t = (x1 * ey - y1 * ex) / denom;
                    let u = (x1 * dy - y1 * dx) / denom;
                    (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
                })
                .fold(f64::INFINITY, f64::min);
            if hit.is_finite() {
                hit + sigma * gaussian(rng)
            } else {
                8.0
            }
        })
        .collect();
    Scan {
        angle_min: -PI / 2.0,
        angle_increment: inc,
        range_min: 0.02,
        range_max: 8.0,
        ranges,
    }
}

fn of_kind(lms: &[Landmark], kind: LandmarkKind) -> Vec<Landmark> {
    lms.iter().copied().filter(|l| l.kind == kind).collect()
}

#[test]
fn a_noisy_wall_is_within_five_centimetres() {
    let mut rng = ChaCha8Rng::seed_from_u64(79);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let scan = noisy_scan(&[((2.0, -2.0), (2.0, 2.0))], 361, 0.01, &mut rng);
        let walls = of_kind(
            &extract(&scan, &LandmarkParams::default()),
            LandmarkKind::Wall,
        );
        assert_eq!(walls.len(), 1, "{walls:?}");
        worst.0 = worst.0.max((walls[0].dist - 2.0).abs());
        worst.1 = worst.1.max((walls[0].attr - 4.0).abs());
    }
    eprintln!(
        "noisy wall: worst distance error {:.4} m, worst length error {:.4} m",
        worst.0, worst.1
    );
    assert!(worst.0 < 0.05 && worst.1 < 0.05, "{worst:?}");
}

#[test]
fn a_noisy_room_corner_is_within_ten_centimetres() {
    let mut rng = ChaCha8Rng::seed_from_u64(80);
    let room = [((3.0, -5.0), (3.0, 2.0)), ((3.0, 2.0), (-5.0, 2.0))];
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let scan = noisy_scan(&room, 361, 0.01, &mut rng);
        let corners = of_kind(
            &extract(&scan, &LandmarkParams::default()),
            LandmarkKind::Corner,
        );
        assert_eq!(corners.len(), 1, "{corners:?}");
        let c = corners[0];
        let err = (c.dist * c.angle.cos() - 3.0).hypot(c.dist * c.angle.sin() - 2.0);
        worst = worst.max(err);
    }
    eprintln!("noisy corner: worst error {worst:.4} m");
    assert!(worst < 0.10, "{worst}");
}
