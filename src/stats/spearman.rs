//! Spearman's rank correlation (`scipy.stats.spearmanr`): Pearson's r of the average
//! ranks (ties share the mean of their ranks), two-sided p from Student's t with n - 2
//! degrees of freedom, as scipy computes it.

use super::error::StatsError;
use super::pearson::{PearsonResult, pearson};

/// Average ranks, 1-based, in input order.
pub fn average_ranks(xs: &[f64]) -> Vec<f64> {
    let mut ranks = Vec::new();
    average_ranks_into(xs, &mut RankBuffers::default(), &mut ranks);
    ranks
}

/// What [`average_ranks_into`] sorts with: a caller that ranks many samples (a bootstrap)
/// keeps one and reuses it.
#[derive(Debug, Default)]
pub struct RankBuffers {
    /// The values with their index, in ascending order once sorted.
    sorted: Vec<(f64, u32)>,
    keys: Vec<u16>,
    /// Indices in the order of their keys' low bytes.
    by_low_byte: Vec<u32>,
}

/// [`average_ranks`] into `ranks`, sorting in `buffers`.
pub fn average_ranks_into(xs: &[f64], buffers: &mut RankBuffers, ranks: &mut Vec<f64>) {
    let sorted = ascending(xs, buffers);
    ranks.clear();
    ranks.resize(xs.len(), 0.0);
    for (shared, tied) in tied_runs(sorted) {
        for &(_, i) in tied {
            ranks[i as usize] = shared;
        }
    }
}

/// The runs of equal values of `sorted` (ascending, as [`ascending`] gives them), each with
/// the average rank its values share: a run after `before` values holds ranks
/// before+1 ..= before+len.
pub fn tied_runs(sorted: &[(f64, u32)]) -> impl Iterator<Item = (f64, &[(f64, u32)])> {
    let mut before = 0;
    sorted.chunk_by(|a, b| a.0 == b.0).map(move |tied| {
        let shared = (2 * before + 1 + tied.len()) as f64 / 2.0;
        before += tied.len();
        (shared, tied)
    })
}

/// Below this many values a comparison sort is as quick as the radix sort.
const FEW_VALUES: usize = 64;

/// `xs` with their indices, in ascending order (equal values in any order: they share one
/// rank), sorted in `buffers`. Values must not be NaN.
///
/// A radix sort, low byte then high byte, on each value's 16-bit key, its place between
/// the smallest and the largest value cut into 65 536 equal parts: `(x - lo) * scale`
/// rounds monotonically, so the keys come in the values' order and only values sharing a
/// key can be out of order. An insertion sort then puts those few in order; where the
/// values bunch into a few keys (one far outlier), it gives way to a comparison sort.
pub fn ascending<'a>(xs: &[f64], buffers: &'a mut RankBuffers) -> &'a [(f64, u32)] {
    let RankBuffers { sorted, keys, by_low_byte } = buffers;
    let n = xs.len();
    sorted.clear();
    let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    if n < FEW_VALUES || hi == lo {
        sorted.extend(xs.iter().enumerate().map(|(i, &x)| (x, i as u32)));
        sorted.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        return sorted;
    }
    let last = f64::from(u16::MAX);
    let scale = last / (hi - lo);
    keys.clear();
    keys.extend(xs.iter().map(|&x| ((x - lo) * scale).min(last) as u16));
    // Where each byte value's run starts, for both bytes in one pass.
    let (mut low, mut high) = ([0u32; 256], [0u32; 256]);
    for &key in keys.iter() {
        low[usize::from(key & 0xff)] += 1;
        high[usize::from(key >> 8)] += 1;
    }
    let (mut low_before, mut high_before) = (0, 0);
    for (l, h) in low.iter_mut().zip(high.iter_mut()) {
        (*l, low_before) = (low_before, low_before + *l);
        (*h, high_before) = (high_before, high_before + *h);
    }
    by_low_byte.resize(n, 0);
    for (i, &key) in keys.iter().enumerate() {
        let at = &mut low[usize::from(key & 0xff)];
        by_low_byte[*at as usize] = i as u32;
        *at += 1;
    }
    // Stable within a high byte: the keys come out in order.
    sorted.resize(n, (0.0, 0));
    for &i in by_low_byte.iter() {
        let at = &mut high[usize::from(keys[i as usize] >> 8)];
        sorted[*at as usize] = (xs[i as usize], i);
        *at += 1;
    }
    // Each shift moves one value past a larger one of its key; past a few per value the
    // keys are crowded and a comparison sort is the quicker way on.
    let mut shifts = 0;
    for i in 1..n {
        let value = sorted[i];
        if sorted[i - 1].0 <= value.0 {
            continue;
        }
        let mut j = i;
        while j > 0 && sorted[j - 1].0 > value.0 {
            sorted[j] = sorted[j - 1];
            j -= 1;
        }
        sorted[j] = value;
        shifts += i - j;
        if shifts > 8 * n {
            sorted.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            break;
        }
    }
    sorted
}

/// Spearman's rho and its p, as a [`PearsonResult`] of the ranks (`None` with a reason
/// when either variable is constant).
pub fn spearman(x: &[f64], y: &[f64]) -> Result<PearsonResult, StatsError> {
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch { what: "Spearman correlation".into(), x_len: x.len(), y_len: y.len() });
    }
    super::descriptive::check_sample("Spearman correlation x", x, 2)?;
    super::descriptive::check_sample("Spearman correlation y", y, 2)?;
    pearson(&average_ranks(x), &average_ranks(y))
}

/// Average ranks by a comparison sort: what the radix sort is tested against.
#[cfg(test)]
pub(crate) fn ranks_by_comparison(xs: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..xs.len()).collect();
    order.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
    let mut ranks = vec![0.0; xs.len()];
    let mut start = 0;
    while start < order.len() {
        let end = (start..order.len()).find(|&e| xs[order[e]] != xs[order[start]]).unwrap_or(order.len());
        order[start..end].iter().for_each(|&i| ranks[i] = (start + 1 + end) as f64 / 2.0);
        start = end;
    }
    ranks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_opt_close, assert_opt_p_close};

    #[test]
    fn ties_share_their_mean_rank() {
        assert_eq!(average_ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }

    /// The ranks a comparison sort gives, for samples long enough for the radix sort:
    /// spread, bunched behind one outlier, with ties, constant, with both zeros, and more
    /// values than keys.
    #[test]
    fn the_radix_sort_ranks_as_a_comparison_sort_does() {
        let mut stream = crate::random::Stream::for_node(5, "ranks");
        let spread: Vec<f64> = (0..500).map(|_| stream.uniform()).collect();
        let outlier: Vec<f64> = (0..300).map(|i| if i == 17 { 1e9 } else { 1.0 + stream.uniform() * 1e-3 }).collect();
        let ties: Vec<f64> = (0..200).map(|_| (stream.uniform() * 40.0).floor() / 8.0).collect();
        let zeros: Vec<f64> = (0..100).map(|i| [0.0, -0.0, 1.0, -1.0][i % 4] * (i / 4) as f64).collect();
        let mut buffers = RankBuffers::default();
        let crowded: Vec<f64> = (0..100_000).map(|_| stream.uniform()).collect();
        for xs in [spread, outlier, ties, zeros, vec![2.5; 90], crowded] {
            let mut ranks = Vec::new();
            average_ranks_into(&xs, &mut buffers, &mut ranks);
            assert_eq!(ranks, ranks_by_comparison(&xs));
        }
    }

    #[test]
    fn matches_scipy() {
        for case in &reference::load().spearman {
            let got = spearman(&case.x, &case.y).unwrap();
            assert_opt_close(&case.name, got.r, case.rho, STATISTIC_RELATIVE);
            assert_opt_p_close(&case.name, got.p, case.p);
        }
    }
}
