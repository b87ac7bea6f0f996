//! Conclusion 3 read over a sweep's patterns: Spearman's rho between each pattern's
//! diagonal and its held-out mean, one value per pattern, with a site-block bootstrap.
//! The patterns of a size are all scored at the same sites, so neither the fits nor the
//! patterns are independent: the bootstrap resamples the scored sites (with
//! replacement), recomputes every pattern's held-out mean from the resampled sites and
//! correlates again. Size-wise readings are Holm-adjusted over the sweep's sizes.
//!
//! A resample's pattern means are one pass over the targets it drew, adding each target's
//! column of sums to every pattern's (each pattern's sum still runs over the targets in
//! order, as the point estimate adds them), and their ranks a counting sort
//! (`stats::spearman::average_ranks_into`).

use rayon::prelude::*;

use super::result::{RankReading, SpearmanSummary};
use super::working::Pattern;
use crate::random::Stream;
use crate::stats::spearman::{RankBuffers, ascending, average_ranks, average_ranks_into as ranks_into};
use crate::stats::{StatsError, holm, quantile_linear, spearman};

/// The patterns' (diagonals, held-out means) where they have held-out seatings, each
/// site of `weights` counted that many times (the point estimate: once each).
fn pattern_means(patterns: &[Pattern], weights: &[u32]) -> (Vec<f64>, Vec<f64>) {
    let mut diagonals = Vec::with_capacity(patterns.len());
    let mut means = Vec::with_capacity(patterns.len());
    for p in patterns {
        let (mut sum, mut n) = (0.0, 0u64);
        for (&(s, k), &w) in p.per_target.iter().zip(weights) {
            if w > 0 && k > 0 {
                sum += w as f64 * s;
                n += w as u64 * k as u64;
            }
        }
        if n > 0 {
            diagonals.push(p.diagonal_mm);
            means.push(sum / n as f64);
        }
    }
    (diagonals, means)
}

/// rho of one set of weights; `None` below three patterns or where rho is undefined.
fn rho_of(patterns: &[Pattern], weights: &[u32]) -> Result<Option<f64>, StatsError> {
    let (diagonals, means) = pattern_means(patterns, weights);
    if means.len() < 3 {
        return Ok(None);
    }
    Ok(spearman(&diagonals, &means)?.r)
}

/// Pearson's r of two rank vectors (the ranks of n values sum to n (n + 1) / 2, so both
/// means are (n + 1) / 2); `None` where either is constant.
fn rank_r(x: &[f64], y: &[f64]) -> Option<f64> {
    let centre = (x.len() as f64 + 1.0) / 2.0;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - centre, b - centre);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// Below this many patterns the sums of `rank_r` are exact in any order (see
/// `rank_r_sorted`).
const EXACT_RANK_SUMS: usize = 100_000;

/// Pearson's r of the diagonals' ranks (less their mean, `centred`, with their sum of
/// squares `sxx`) and the ranks of the values `sorted` lists in ascending order with their
/// indices: `rank_r`, its sums taken in sorted order. Ranks and their mean (n + 1) / 2 are
/// multiples of 1/2, so every term is a multiple of 1/4 and every partial sum one below
/// n³ / 4: below 2^17 values each sum is exact whatever its order, the very value
/// `rank_r` adds up.
fn rank_r_sorted(sorted: &[(f64, u32)], centred: &[f64], sxx: f64) -> Option<f64> {
    let centre = (sorted.len() as f64 + 1.0) / 2.0;
    let (mut sxy, mut syy) = (0.0, 0.0);
    let mut start = 0;
    while start < sorted.len() {
        let mut end = start + 1;
        while end < sorted.len() && sorted[end].0 == sorted[start].0 {
            end += 1;
        }
        // Ranks start+1 ..= end share their mean.
        let dy = (start + 1 + end) as f64 / 2.0 - centre;
        for &(_, i) in &sorted[start..end] {
            sxy += centred[i as usize] * dy;
            syy += dy * dy;
        }
        start = end;
    }
    (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// What every resample of a size shares: its patterns target by target (entry
/// `t * patterns + p` is pattern p's sum of errors at target t and its seatings there; none
/// where it trained, and then a sum of 0) and their diagonals' ranks.
struct ByTarget {
    patterns: usize,
    sums: Vec<f64>,
    /// Whole numbers, as f64 to be added beside the sums.
    seatings: Vec<f64>,
    diagonals: Vec<f64>,
    diagonal_ranks: Vec<f64>,
    /// The diagonals' ranks less their mean, and the sum of their squares (as `rank_r`).
    centred: Vec<f64>,
    sxx: f64,
}

impl ByTarget {
    fn of(patterns: &[Pattern], targets: usize) -> ByTarget {
        let (mut sums, mut seatings) = (Vec::with_capacity(targets * patterns.len()), Vec::with_capacity(targets * patterns.len()));
        for t in 0..targets {
            for p in patterns {
                let (sum, k) = p.per_target[t];
                sums.push(if k > 0 { sum } else { 0.0 });
                seatings.push(k as f64);
            }
        }
        let diagonals: Vec<f64> = patterns.iter().map(|p| p.diagonal_mm).collect();
        let diagonal_ranks = average_ranks(&diagonals);
        let centre = (patterns.len() as f64 + 1.0) / 2.0;
        let centred: Vec<f64> = diagonal_ranks.iter().map(|r| r - centre).collect();
        let sxx = centred.iter().fold(0.0, |sum, dx| sum + dx * dx);
        ByTarget { patterns: patterns.len(), sums, seatings, diagonals, diagonal_ranks, centred, sxx }
    }

    fn target(&self, t: usize) -> (&[f64], &[f64]) {
        let at = t * self.patterns..(t + 1) * self.patterns;
        (&self.sums[at.clone()], &self.seatings[at])
    }
}

/// Buffers a thread reuses from one resample to the next.
#[derive(Default)]
struct Scratch {
    sums: Vec<f64>,
    seatings: Vec<f64>,
    diagonals: Vec<f64>,
    means: Vec<f64>,
    buffers: RankBuffers,
    ranks: Vec<f64>,
}

/// One resample's rho: Spearman's rho as `stats::spearman` computes it (Pearson's r of
/// average ranks) without its p, which a replicate does not need. Each pattern's sum runs
/// over the targets in order, as `pattern_means` adds them, one target's column at a time.
fn replicate(by_target: &ByTarget, weights: &[u32], scratch: &mut Scratch) -> Option<f64> {
    let Scratch { sums, seatings, diagonals, means, buffers, ranks } = scratch;
    sums.clear();
    sums.resize(by_target.patterns, 0.0);
    seatings.clear();
    seatings.resize(by_target.patterns, 0.0);
    for (t, &w) in weights.iter().enumerate() {
        // A target drawn no time would add 0 x (a finite sum) to each pattern's: nothing.
        if w == 0 {
            continue;
        }
        let w = w as f64;
        let (target_sums, target_seatings) = by_target.target(t);
        for ((sum, n), (&s, &k)) in sums.iter_mut().zip(seatings.iter_mut()).zip(target_sums.iter().zip(target_seatings)) {
            *sum += w * s;
            *n += w * k;
        }
    }
    means.clear();
    if seatings.iter().all(|&n| n > 0.0) {
        means.extend(sums.iter().zip(seatings.iter()).map(|(sum, n)| sum / n));
        if means.len() >= 3 && means.len() < EXACT_RANK_SUMS {
            return rank_r_sorted(ascending(means, buffers), &by_target.centred, by_target.sxx);
        }
        ranks_into(means, buffers, ranks);
        return (means.len() >= 3).then(|| rank_r(&by_target.diagonal_ranks, ranks)).flatten();
    }
    // Some patterns keep no held-out seating: rank the others' diagonals afresh.
    diagonals.clear();
    for ((&sum, &n), &diagonal) in sums.iter().zip(seatings.iter()).zip(&by_target.diagonals) {
        if n > 0.0 {
            diagonals.push(diagonal);
            means.push(sum / n);
        }
    }
    if means.len() < 3 {
        return None;
    }
    ranks_into(means, buffers, ranks);
    let of_means = std::mem::take(ranks);
    ranks_into(diagonals, buffers, ranks);
    let r = rank_r(ranks, &of_means);
    *ranks = of_means;
    r
}

/// The size's rank correlation with `resamples` site-block resamples drawn from `stream`
/// (resample b draws the targets' count of indices with `stream.below`, b = 0, 1, ...,
/// all drawn before any is scored, so the result does not depend on the thread count).
pub(super) fn rank_correlation(
    patterns: &[Pattern],
    targets: usize,
    resamples: usize,
    confidence: f64,
    stream: &mut Stream,
) -> Result<SpearmanSummary, StatsError> {
    let once = vec![1u32; targets];
    let (_, means) = pattern_means(patterns, &once);
    let rho = rho_of(patterns, &once)?;
    let mut summary = SpearmanSummary { patterns: means.len(), rho, ..SpearmanSummary::default() };
    if rho.is_none() || resamples == 0 || targets == 0 {
        return Ok(summary);
    }
    let draws: Vec<Vec<u32>> = (0..resamples)
        .map(|_| {
            let mut weights = vec![0u32; targets];
            for _ in 0..targets {
                weights[stream.below(targets as u64) as usize] += 1;
            }
            weights
        })
        .collect();
    let by_target = ByTarget::of(patterns, targets);
    let rhos: Vec<f64> =
        draws.par_iter().map_init(Scratch::default, |scratch, w| replicate(&by_target, w, scratch)).collect::<Vec<_>>().into_iter().flatten().collect();
    if rhos.is_empty() {
        return Ok(summary);
    }
    let a = 1.0 - confidence;
    summary.ci = Some([quantile_linear(&rhos, a / 2.0)?, quantile_linear(&rhos, 1.0 - a / 2.0)?]);
    let below = rhos.iter().filter(|&&r| r <= 0.0).count();
    let above = rhos.iter().filter(|&&r| r >= 0.0).count();
    summary.p_bootstrap = Some((2.0 * (below.min(above) + 1) as f64 / (rhos.len() + 1) as f64).min(1.0));
    Ok(summary)
}

/// Holm over the sizes that have a bootstrap p, and each size's reading at `alpha`.
pub(super) fn adjust_over_sizes(summaries: &mut [&mut SpearmanSummary], alpha: f64) -> Result<(), StatsError> {
    let tested: Vec<usize> = (0..summaries.len()).filter(|&i| summaries[i].p_bootstrap.is_some()).collect();
    let p: Vec<f64> = tested.iter().filter_map(|&i| summaries[i].p_bootstrap).collect();
    for (&i, adjusted) in tested.iter().zip(holm(&p)?) {
        summaries[i].p_holm = Some(adjusted);
    }
    for s in summaries.iter_mut() {
        s.reading = match (s.rho, s.p_holm) {
            (Some(rho), Some(p)) if p < alpha && rho < 0.0 => RankReading::LargerLower,
            (Some(rho), Some(p)) if p < alpha && rho > 0.0 => RankReading::LargerHigher,
            (Some(_), Some(_)) => RankReading::NotSignificant,
            _ => RankReading::NotTested,
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Per-order means of triples (`tests/fixtures/stats/reference.json`,
    /// `sweep_pattern_spearman`): averaged per triple here as the sweep averages them,
    /// then Spearman against scipy's on the averages computed by the script.
    #[test]
    fn per_pattern_rho_matches_scipy_on_averaged_orders() {
        let reference: serde_json::Value = serde_json::from_str(include_str!("../../../tests/fixtures/stats/reference.json")).unwrap();
        let cases = reference["sweep_pattern_spearman"].as_array().expect("sweep_pattern_spearman in reference.json");
        assert!(cases.len() >= 2);
        let numbers = |v: &serde_json::Value| v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<f64>>();
        for case in cases {
            let name = case["name"].as_str().unwrap();
            let diagonals = numbers(&case["diagonal_mm"]);
            // One target per order's mean: sum = mean, one seating, the same seatings per order.
            let patterns: Vec<Pattern> = case["order_means_mm"]
                .as_array()
                .unwrap()
                .iter()
                .zip(&diagonals)
                .map(|(orders, &diagonal_mm)| {
                    let orders = numbers(orders);
                    let count = orders.len() as f64;
                    Pattern { diagonal_mm, per_target: vec![(orders.iter().sum::<f64>() / count, 1)] }
                })
                .collect();
            let got = rank_correlation(&patterns, 1, 0, 0.95, &mut Stream::for_node(1, "unused")).unwrap();
            assert_eq!(got.patterns, diagonals.len(), "{name}");
            crate::stats::reference::assert_close(name, got.rho.unwrap(), case["rho"].as_f64().unwrap(), 1e-9);
            // The averages themselves, against numpy's.
            let (_, means) = pattern_means(&patterns, &[1]);
            for (m, want) in means.iter().zip(numbers(&case["pattern_means_mm"])) {
                crate::stats::reference::assert_close(name, *m, want, 1e-12);
            }
        }
    }

    /// Three sites, four patterns: the identity weights give the point estimate, the
    /// bootstrap is the same for the same stream, and Holm runs over the sizes.
    #[test]
    fn the_bootstrap_is_deterministic_and_holm_adjusts_over_sizes() {
        // Error falls with the diagonal overall, but not at every site alike.
        let wobble = [0.0, 0.9, -0.4, 0.7, -0.8, 0.3, 0.5, -0.6];
        let patterns: Vec<Pattern> = (0..8)
            .map(|i| Pattern {
                diagonal_mm: 100.0 * (i + 1) as f64,
                per_target: vec![(3.0 - 0.2 * i as f64 + wobble[i], 3), (2.0 - 0.1 * i as f64 - wobble[7 - i], 2), (4.0 + wobble[(3 * i) % 8], 4), (1.0, 1)],
            })
            .collect();
        let run = |seed| rank_correlation(&patterns, 4, 300, 0.95, &mut Stream::for_node(seed, "rank-test")).unwrap();
        let (a, b, c) = (run(3), run(3), run(4));
        assert_eq!(a, b);
        assert_ne!(a.ci, c.ci);
        assert_eq!(a.patterns, 8);
        let ci = a.ci.unwrap();
        assert!(ci[0] <= ci[1] && a.p_bootstrap.unwrap() > 0.0 && a.p_bootstrap.unwrap() <= 1.0);
        let (mut x, mut y, mut none) = (a.clone(), SpearmanSummary { p_bootstrap: Some(0.01), ..a.clone() }, SpearmanSummary::default());
        adjust_over_sizes(&mut [&mut x, &mut y, &mut none], 0.05).unwrap();
        let want = holm(&[a.p_bootstrap.unwrap(), 0.01]).unwrap();
        assert_eq!((x.p_holm, y.p_holm, none.p_holm), (Some(want[0]), Some(want[1]), None));
        // Error falls with the diagonal here: rho < 0.
        assert!(a.rho.unwrap() < 0.0);
        assert_eq!(y.reading, if want[1] < 0.05 { RankReading::LargerLower } else { RankReading::NotSignificant });
        assert_eq!(none.reading, RankReading::NotTested);
    }

    /// A replicate's rho is `stats::spearman`'s, with or without the diagonals' ranks
    /// computed once (a pattern without held-out seatings in a resample drops out).
    #[test]
    fn a_replicate_is_spearmans_rho() {
        let wobble = [0.0, 0.9, -0.4, 0.7, -0.8, 0.3, 0.5, -0.6];
        let patterns: Vec<Pattern> = (0..8)
            .map(|i| Pattern {
                diagonal_mm: [300.0, 500.0, 300.0, 640.0, 500.0, 720.0, 810.0, 300.0][i],
                per_target: vec![(2.0 + wobble[i], 2), (1.0 - wobble[7 - i], (i % 2) as u32)],
            })
            .collect();
        let by_target = ByTarget::of(&patterns, 2);
        for weights in [[1, 1], [2, 0], [0, 2]] {
            let want = rho_of(&patterns, &weights).unwrap();
            let got = replicate(&by_target, &weights, &mut Scratch::default());
            assert!((got.unwrap() - want.unwrap()).abs() < 1e-12, "{weights:?}: {got:?} against {want:?}");
        }
    }

    /// Pattern by pattern, as the bootstrap first computed it (each pattern's sum over its
    /// targets, a comparison sort for the ranks): the same rho to the last bit, for patterns
    /// that train at some targets and resamples that leave some patterns out.
    #[test]
    fn a_replicate_is_the_pattern_by_pattern_rho_bit_for_bit() {
        fn by_pattern(patterns: &[Pattern], weights: &[u32]) -> Option<f64> {
            let ranks_of = crate::stats::spearman::ranks_by_comparison;
            let (mut diagonals, mut means) = (Vec::new(), Vec::new());
            for p in patterns {
                let (mut sum, mut n) = (0.0, 0u64);
                for (&(s, k), &w) in p.per_target.iter().zip(weights) {
                    if k > 0 {
                        sum += w as f64 * s;
                        n += w as u64 * k as u64;
                    }
                }
                if n > 0 {
                    diagonals.push(p.diagonal_mm);
                    means.push(sum / n as f64);
                }
            }
            (means.len() >= 3).then(|| rank_r(&ranks_of(&diagonals), &ranks_of(&means))).flatten()
        }
        let mut stream = Stream::for_node(9, "by-pattern");
        let targets = 16;
        let patterns: Vec<Pattern> = (0..300)
            .map(|i| Pattern {
                diagonal_mm: [300.0, 500.0, 640.0, 720.0, 810.0][i % 5],
                // Pattern i trains at targets i, i + 1 (mod 16) and, for every third, i + 5.
                per_target: (0..targets)
                    .map(|t| {
                        let trains = t == i % targets || t == (i + 1) % targets || (i % 3 == 0 && t == (i + 5) % targets);
                        if trains { (0.0, 0) } else { (4.0 * (0.5 + stream.uniform()), 4) }
                    })
                    .collect(),
            })
            .collect();
        let by_target = ByTarget::of(&patterns, targets);
        let mut scratch = Scratch::default();
        let (mut all_kept, mut left_out) = (0, 0);
        // Three draws leave some patterns without a held-out seating; sixteen seldom do.
        for draws in [3, 16] {
            for _ in 0..300 {
                let mut weights = vec![0u32; targets];
                for _ in 0..draws {
                    weights[stream.below(targets as u64) as usize] += 1;
                }
                let want = by_pattern(&patterns, &weights);
                match patterns.iter().any(|p| p.per_target.iter().zip(&weights).all(|(&(_, k), &w)| k == 0 || w == 0)) {
                    true => left_out += 1,
                    false => all_kept += 1,
                }
                assert_eq!(replicate(&by_target, &weights, &mut scratch).map(f64::to_bits), want.map(f64::to_bits), "{weights:?}");
            }
        }
        assert!(left_out > 0 && all_kept > 0);
    }
}
