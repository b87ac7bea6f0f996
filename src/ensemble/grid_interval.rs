//! Monte Carlo intervals of each grid point's joint typicality (docs/methods.md, "Joint
//! typicality"): a percentile bootstrap over the point's members. Every point uses the same
//! seeds (common random numbers), so one resample draws seed positions and every point
//! takes the members of those seeds: the points' intervals move together as their members
//! do. The resamples come from a fixed ChaCha stream, so the intervals are the same bytes
//! on every run.

use rayon::prelude::*;

use super::member::MemberRecord;
use super::percentiles::{self, PaperNumber};
use crate::random::Stream;
use crate::stats::bootstrap::quantile_linear;

/// Bootstrap resamples of each point's members.
pub const RESAMPLES: usize = 1000;
/// The seed and stream the resamples are drawn from.
pub const SEED: u64 = 2018;
pub const STREAM: &str = "ensemble/grid-joint-typicality";

/// `RESAMPLES` draws of `n` positions with replacement, the same for every point.
pub fn resamples(n: usize) -> Vec<Vec<usize>> {
    let mut stream = Stream::for_node(SEED, STREAM);
    (0..RESAMPLES).map(|_| (0..n).map(|_| stream.below(n as u64) as usize).collect()).collect()
}

/// The percentile interval at `confidence` of the joint typicality of the paper's Table II
/// means among `members` (one grid point, in seed order) over `draws`; `None` without a
/// joint typicality.
pub fn interval(numbers: &[PaperNumber], members: &[&MemberRecord], draws: &[Vec<usize>], confidence: f64) -> Option<[f64; 2]> {
    let (paper, means) = percentiles::table2_means(numbers, members);
    if means.len() != members.len() {
        // A member without every mean: positions would not be seeds.
        return None;
    }
    let values: Vec<f64> = draws
        .par_iter()
        .filter_map(|draw| {
            let sample: Vec<Vec<f64>> = draw.iter().filter_map(|&i| means.get(i).cloned()).collect();
            percentiles::joint_typicality(&paper, &sample)
        })
        .collect();
    if values.is_empty() {
        return None;
    }
    let tail = (1.0 - confidence) / 2.0;
    Some([quantile_linear(&values, tail).ok()?, quantile_linear(&values, 1.0 - tail).ok()?])
}

/// Do two intervals overlap?
pub fn overlap(a: [f64; 2], b: [f64; 2]) -> bool {
    a[0] <= b[1] && b[0] <= a[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resamples_are_fixed_and_in_range() {
        let a = resamples(5);
        assert_eq!(a, resamples(5));
        assert_eq!(a.len(), RESAMPLES);
        assert!(a.iter().all(|d| d.len() == 5 && d.iter().all(|&i| i < 5)));
        // Not every draw is the identity.
        assert!(a.iter().any(|d| d != &[0, 1, 2, 3, 4]));
    }

    #[test]
    fn overlap_is_closed() {
        assert!(overlap([0.1, 0.3], [0.3, 0.5]));
        assert!(overlap([0.2, 0.25], [0.1, 0.5]));
        assert!(!overlap([0.1, 0.2], [0.21, 0.5]));
    }
}
