//! Seeded, value-stable random streams.
//!
//! Every stream is a ChaCha8 generator whose seed is derived from the experiment seed
//! and a stable node id, so adding a variant never changes another variant's numbers,
//! and the values do not depend on thread count or on the version of `rand`: only the
//! ChaCha8 keystream (a fixed algorithm) and the arithmetic below are used.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};

/// A seeded stream of uniform and Gaussian variates.
pub struct Stream {
    rng: ChaCha8Rng,
    spare_normal: Option<f64>,
}

/// The 32-byte seed of the stream for `node_id` under `experiment_seed`.
pub fn derive_seed(experiment_seed: u64, node_id: &str) -> [u8; 32] {
    let mut hasher = Sha256::new();
    hasher.update(b"regpipe-stream-v1\0");
    hasher.update(experiment_seed.to_le_bytes());
    hasher.update(node_id.as_bytes());
    hasher.finalize().into()
}

impl Stream {
    /// The stream for `node_id` under `experiment_seed`.
    pub fn for_node(experiment_seed: u64, node_id: &str) -> Self {
        Self::from_seed(derive_seed(experiment_seed, node_id))
    }

    pub fn from_seed(seed: [u8; 32]) -> Self {
        Stream { rng: ChaCha8Rng::from_seed(seed), spare_normal: None }
    }

    /// Uniform on [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on (0, 1]: safe to take the logarithm of.
    pub fn uniform_open0(&mut self) -> f64 {
        1.0 - self.uniform()
    }

    /// Uniform integer in 0..n, by rejection so every value is equally likely
    /// (`below(0)` is treated as `below(1)` and returns 0).
    pub fn below(&mut self, n: u64) -> u64 {
        let n = n.max(1);
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let v = self.rng.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }

    /// Standard normal variate (Box-Muller; the second value of each pair is kept).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        let radius = (-2.0 * self.uniform_open0().ln()).sqrt();
        let angle = std::f64::consts::TAU * self.uniform();
        self.spare_normal = Some(radius * angle.sin());
        radius * angle.cos()
    }

    /// Normal variate with the given mean and standard deviation.
    pub fn gaussian(&mut self, mean: f64, sd: f64) -> f64 {
        mean + sd * self.normal()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_independent_per_node() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut s = Stream::for_node(2018, "a");
                move |_| s.normal()
            })
            .collect();
        let a2: Vec<f64> = (0..4)
            .map({
                let mut s = Stream::for_node(2018, "a");
                move |_| s.normal()
            })
            .collect();
        let b: Vec<f64> = (0..4)
            .map({
                let mut s = Stream::for_node(2018, "b");
                move |_| s.normal()
            })
            .collect();
        assert_eq!(a, a2);
        assert_ne!(a, b);
    }

    #[test]
    fn normal_moments_are_close_to_standard() {
        let mut s = Stream::for_node(1, "moments");
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "var {var}");
    }

    #[test]
    fn below_stays_in_range() {
        let mut s = Stream::for_node(7, "below");
        assert!((0..10_000).all(|_| s.below(3) < 3));
    }
}
