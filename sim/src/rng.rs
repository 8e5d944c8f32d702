//! Seeded, portable randomness: one ChaCha8 generator per episode, derived from the run's seed
//! and the episode index, so any episode replays alone and byte for byte on any machine.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The generator of episode `episode` of a run seeded with `seed` (one ChaCha stream each).
pub fn episode_rng(seed: u64, episode: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(episode);
    rng
}

/// An independent generator split off `parent` (for the sensors, the movers, the teacher),
/// so one consumer drawing more numbers never shifts another's.
pub fn split(parent: &mut ChaCha8Rng) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(parent.gen())
}

/// A standard normal sample (Box–Muller; we write it ourselves so the numbers depend on
/// nothing but ChaCha's output).
pub fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Standard normal samples drawn in pairs (both outputs of Box–Muller), for the sensors' many
/// draws per tick.
pub struct Normal {
    pub rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Normal {
    pub fn new(rng: ChaCha8Rng) -> Normal {
        Normal { rng, spare: None }
    }

    pub fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1: f64 = 1.0 - self.rng.gen::<f64>();
        let u2: f64 = self.rng.gen();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_and_episode_give_the_same_numbers() {
        let a: Vec<u64> = (0..4).map(|_| episode_rng(7, 3).gen()).collect();
        let b: Vec<u64> = (0..4).map(|_| episode_rng(7, 3).gen()).collect();
        assert_eq!(a, b);
        assert_ne!(
            episode_rng(7, 3).gen::<u64>(),
            episode_rng(7, 4).gen::<u64>()
        );
    }

    #[test]
    fn paired_normals_have_zero_mean_unit_variance_and_no_correlation() {
        let mut n = Normal::new(episode_rng(2, 0));
        let xs: Vec<f64> = (0..20_000).map(|_| n.sample()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        let lag1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (xs.len() - 1) as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
        assert!(lag1.abs() < 0.03, "{lag1}");
    }

    #[test]
    fn gaussian_has_zero_mean_and_unit_variance() {
        let mut rng = episode_rng(1, 0);
        let xs: Vec<f64> = (0..20_000).map(|_| gaussian(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }
}
