//! Seeded, value-stable random streams.
//!
//! Every stream is a ChaCha8 generator whose seed is derived from the experiment seed
//! and a stable node id, so adding a variant never changes another variant's numbers,
//! and the values do not depend on thread count or on the version of `rand`: only the
//! ChaCha8 keystream (a fixed algorithm) and the arithmetic below are used.

use sha2::{Digest, Sha256};

mod chacha;
mod ziggurat;
mod ziggurat_tables;

/// A seeded stream of uniform and Gaussian variates.
pub struct Stream {
    rng: chacha::Keystream,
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
        Stream { rng: chacha::Keystream::from_seed(seed), spare_normal: None }
    }

    /// The next 64 bits of the keystream.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// A second stream seeded from this one's next 256 bits, for draws whose number must
    /// not shift this stream's (the annealing's acceptance variates beside its proposals).
    pub fn split(&mut self) -> Stream {
        let mut seed = [0u8; 32];
        for chunk in seed.chunks_exact_mut(8) {
            chunk.copy_from_slice(&self.next_u64().to_le_bytes());
        }
        Stream::from_seed(seed)
    }

    /// Uniform on [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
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

    /// Two standard normal variates by the ziggurat from one 64-bit draw for most pairs
    /// (24 bits of position each), for the hot loops (the annealing's proposals).
    /// `normal` stays Box-Muller because the committed simulated datasets are its values.
    #[inline(always)]
    pub fn ziggurat_normal_pair(&mut self) -> (f64, f64) {
        ziggurat::standard_normal_pair(self)
    }

    /// Standard exponential variate (mean 1) by the ziggurat: −ln u without the logarithm.
    #[inline]
    pub fn exponential(&mut self) -> f64 {
        ziggurat::standard_exponential(self)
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

    /// The pairs' normals: Kolmogorov-Smirnov against Φ over 10⁶ variates, the
    /// frequencies beyond the base layer's R = 3.654 (the tail draws) and beyond 2 (wedges
    /// and layers), symmetry, and no correlation within a pair.
    #[test]
    fn ziggurat_normal_pairs_follow_the_standard_normal() {
        use crate::stats::distributions::normal_cdf;
        let mut s = Stream::for_node(2018, "ziggurat-pairs");
        let n = 1_000_000;
        let pairs: Vec<(f64, f64)> = (0..n / 2).map(|_| s.ziggurat_normal_pair()).collect();
        let within = pairs.iter().map(|(a, b)| a * b).sum::<f64>() / (n / 2) as f64;
        assert!(within.abs() < 4.0 / ((n / 2) as f64).sqrt(), "mean product within a pair {within}");
        let mut xs: Vec<f64> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        xs.sort_by(f64::total_cmp);
        let d = xs
            .iter()
            .enumerate()
            .map(|(i, &x)| (normal_cdf(x) - i as f64 / n as f64).abs().max((normal_cdf(x) - (i + 1) as f64 / n as f64).abs()))
            .fold(0.0, f64::max);
        // 1.95/√n is the 0.1 % critical value of D.
        assert!(d < 1.95 / (n as f64).sqrt(), "KS D = {d}");
        let beyond = |t: f64| xs.iter().filter(|x| x.abs() > t).count() as f64;
        for (t, expected) in [(2.0, 2.0 * normal_cdf(-2.0) * n as f64), (3.654_152_885_361_009, 2.0 * normal_cdf(-3.654_152_885_361_009) * n as f64)] {
            // Within 4 binomial standard deviations.
            assert!((beyond(t) - expected).abs() < 4.0 * expected.sqrt(), "|x| > {t}: {} against {expected}", beyond(t));
        }
        let (negative, positive) = (xs.iter().filter(|&&x| x < -3.0).count(), xs.iter().filter(|&&x| x > 3.0).count());
        assert!(negative.abs_diff(positive) < 200, "{negative} below -3, {positive} above 3");
    }

    /// Kolmogorov-Smirnov against 1 − e^(−x) over 10⁶ variates, the mean, and the
    /// frequency beyond the base layer's R = 7.697 (the tail).
    #[test]
    fn ziggurat_exponentials_follow_the_standard_exponential() {
        let mut s = Stream::for_node(2018, "exponential");
        let n = 1_000_000;
        let mut xs: Vec<f64> = (0..n).map(|_| s.exponential()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        assert!((mean - 1.0).abs() < 0.005, "mean {mean}");
        xs.sort_by(f64::total_cmp);
        let cdf = |x: f64| -(-x).exp_m1();
        let d = xs.iter().enumerate().map(|(i, &x)| (cdf(x) - i as f64 / n as f64).abs().max((cdf(x) - (i + 1) as f64 / n as f64).abs())).fold(0.0, f64::max);
        assert!(d < 1.95 / (n as f64).sqrt(), "KS D = {d}");
        let beyond = xs.iter().filter(|&&x| x > 7.697_117_470_131_05).count() as f64;
        let expected = (-7.697_117_470_131_05f64).exp() * n as f64;
        assert!((beyond - expected).abs() < 4.0 * expected.sqrt() + 1.0, "{beyond} beyond R against {expected}");
        assert!(xs[0] > 0.0);
    }

    /// The values are part of the results (the annealing's walks): a change here is a
    /// change of every annealed registration.
    #[test]
    fn ziggurat_values_are_pinned() {
        let mut s = Stream::for_node(2018, "ziggurat-pairs");
        let first: Vec<(f64, f64)> = (0..2).map(|_| s.ziggurat_normal_pair()).collect();
        assert_eq!(first, [(-0.9212269203340234, 0.5400414048685912), (0.173324619513712, 0.04712571556946258)]);
        // 10⁵ more pairs cover the wedges and a few tail draws.
        let sum: f64 = (0..100_000).map(|_| s.ziggurat_normal_pair()).map(|(a, b)| a + b).sum();
        assert_eq!(sum, -381.002906584828);
    }

    #[test]
    fn below_stays_in_range() {
        let mut s = Stream::for_node(7, "below");
        assert!((0..10_000).all(|_| s.below(3) < 3));
    }
}
