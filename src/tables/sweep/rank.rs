//! Conclusion 3 read over a sweep's patterns: Spearman's rho between each pattern's
//! diagonal and its held-out mean, one value per pattern, with a site-block bootstrap.
//! The patterns of a size are all scored at the same sites, so neither the fits nor the
//! patterns are independent: the bootstrap resamples the scored sites (with
//! replacement), recomputes every pattern's held-out mean from the resampled sites and
//! correlates again. Size-wise readings are Holm-adjusted over the sweep's sizes.
//!
//! Four resamples' pattern means are one pass over the targets, adding each target's
//! column of sums to every pattern's (each pattern's sum still runs over the targets in
//! order, as the point estimate adds them), and their ranks a radix sort
//! (`stats::spearman::ascending`).

use rayon::prelude::*;

use super::result::{RankReading, SpearmanSummary};
use super::working::Pattern;
use crate::random::Stream;
use crate::stats::spearman::{RankBuffers, ascending, average_ranks_into as ranks_into, tied_runs};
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
    r_of_sums(sxy, sxx, syy)
}

/// Pearson's r from the centred sums of products and squares; `None` where either
/// variable is constant.
fn r_of_sums(sxy: f64, sxx: f64, syy: f64) -> Option<f64> {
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
    if sorted.windows(2).all(|pair| pair[0].0 != pair[1].0) {
        // No ties (the usual case): value k has rank k + 1, and the ranks' sum of squares
        // about their mean is n (n² − 1) / 12, a multiple of 1/4 too.
        for (k, &(_, i)) in sorted.iter().enumerate() {
            sxy += centred[i as usize] * (k as f64 + 1.0 - centre);
        }
        let n = sorted.len() as f64;
        syy = n * (n * n - 1.0) / 12.0;
        return r_of_sums(sxy, sxx, syy);
    }
    for (shared, tied) in tied_runs(sorted) {
        let dy = shared - centre;
        for &(_, i) in tied {
            sxy += centred[i as usize] * dy;
            syy += dy * dy;
        }
    }
    r_of_sums(sxy, sxx, syy)
}

/// Resamples whose pattern sums are taken together: each target's column is read once
/// for all of them.
const TILE: usize = 4;

/// Patterns whose sums one vector register holds (the columns are padded to a multiple).
const WIDTH: usize = 4;

/// What every resample of a size shares: its patterns target by target (entry
/// `t * stride + p` is pattern p's sum of errors at target t and its seatings there; none
/// where it trained, and then a sum of 0; zeros beyond the patterns) and their diagonals'
/// ranks.
struct ByTarget {
    patterns: usize,
    stride: usize,
    targets: usize,
    sums: Vec<f64>,
    /// Whole numbers, as f64 to be added beside the sums.
    seatings: Vec<f64>,
    /// The patterns' diagonals with their patterns, in ascending order.
    by_diagonal: Vec<(f64, u32)>,
    diagonal_ranks: Vec<f64>,
    /// The diagonals' ranks less their mean, and the sum of their squares (as `rank_r`).
    centred: Vec<f64>,
    sxx: f64,
}

impl ByTarget {
    fn of(patterns: &[Pattern], targets: usize) -> ByTarget {
        let stride = patterns.len().next_multiple_of(WIDTH);
        let (mut sums, mut seatings) = (vec![0.0; targets * stride], vec![0.0; targets * stride]);
        for t in 0..targets {
            for (p, pattern) in patterns.iter().enumerate() {
                let (sum, k) = pattern.per_target[t];
                sums[t * stride + p] = if k > 0 { sum } else { 0.0 };
                seatings[t * stride + p] = k as f64;
            }
        }
        let diagonals: Vec<f64> = patterns.iter().map(|p| p.diagonal_mm).collect();
        let by_diagonal = ascending(&diagonals, &mut RankBuffers::default()).to_vec();
        let mut diagonal_ranks = Vec::new();
        let every: Vec<u32> = (0..patterns.len() as u32).collect();
        kept_diagonal_ranks(&by_diagonal, &every, patterns.len(), &mut diagonal_ranks);
        let centre = (patterns.len() as f64 + 1.0) / 2.0;
        let centred: Vec<f64> = diagonal_ranks.iter().map(|r| r - centre).collect();
        let sxx = centred.iter().fold(0.0, |sum, dx| sum + dx * dx);
        ByTarget { patterns: patterns.len(), stride, targets, sums, seatings, by_diagonal, diagonal_ranks, centred, sxx }
    }
}

/// Buffers a thread reuses from one tile of resamples to the next.
#[derive(Default)]
struct Scratch {
    /// Per target, each resample's count of it.
    weights: Vec<[f64; TILE]>,
    /// Resample r's pattern means at `r * stride`.
    tile_means: Vec<f64>,
    /// Each pattern's place among those a resample keeps, or `DROPPED`.
    slots: Vec<u32>,
    means: Vec<f64>,
    buffers: RankBuffers,
    ranks: Vec<f64>,
    mean_ranks: Vec<f64>,
}

/// Each pattern's held-out mean under each resample of `draws` (at most `TILE`), into
/// `scratch.tile_means`: NaN (0 / 0) where a resample leaves the pattern no held-out
/// seating.
fn tile_means(by_target: &ByTarget, draws: &[Vec<u32>], scratch: &mut Scratch) {
    scratch.weights.clear();
    scratch.weights.extend((0..by_target.targets).map(|t| std::array::from_fn(|r| draws.get(r).map_or(0.0, |w| w[t] as f64))));
    scratch.tile_means.resize(TILE * by_target.stride, 0.0);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: `tile_means_avx2` needs AVX2 and nothing else, and the processor has it.
        return unsafe { tile_means_avx2(by_target, &scratch.weights, &mut scratch.tile_means) };
    }
    tile_means_in_lanes(by_target, &scratch.weights, &mut scratch.tile_means);
}

/// `tile_means_in_lanes` compiled with AVX2: the same IEEE operations (AVX2 has no fused
/// multiply-add), so the same means to the bit, four patterns to a register.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn tile_means_avx2(by_target: &ByTarget, weights: &[[f64; TILE]], means: &mut [f64]) {
    tile_means_in_lanes(by_target, weights, means);
}

/// The means `WIDTH` patterns at a time, all resamples of the tile side by side in
/// registers while the targets go by in order: each pattern's sum adds its targets in
/// order, as `pattern_means` does. A target a resample draws no time adds 0 x (a finite
/// sum), which leaves the sum as it is: the same sum as skipping the target. Without a
/// held-out seating, the sum is 0 too.
#[inline(always)]
fn tile_means_in_lanes(by_target: &ByTarget, weights: &[[f64; TILE]], means: &mut [f64]) {
    let stride = by_target.stride;
    for start in (0..stride).step_by(WIDTH) {
        let (mut sum, mut seated) = ([[0.0; WIDTH]; TILE], [[0.0; WIDTH]; TILE]);
        for (t, w) in weights.iter().enumerate() {
            let at = t * stride + start..t * stride + start + WIDTH;
            let (s, k) = (&by_target.sums[at.clone()], &by_target.seatings[at]);
            for r in 0..TILE {
                for j in 0..WIDTH {
                    sum[r][j] += w[r] * s[j];
                    seated[r][j] += w[r] * k[j];
                }
            }
        }
        for r in 0..TILE {
            for (j, mean) in means[r * stride + start..][..WIDTH].iter_mut().enumerate() {
                *mean = sum[r][j] / seated[r][j];
            }
        }
    }
}

/// The rho of each resample of `draws` (at most `TILE`): Spearman's rho as
/// `stats::spearman` computes it (Pearson's r of average ranks) without its p, which a
/// replicate does not need.
fn replicates(by_target: &ByTarget, draws: &[Vec<u32>], scratch: &mut Scratch) -> Vec<Option<f64>> {
    tile_means(by_target, draws, scratch);
    (0..draws.len()).map(|r| rho_of_means(by_target, r, scratch)).collect()
}

/// The rho of resample r of the tile whose means `scratch` holds.
fn rho_of_means(by_target: &ByTarget, r: usize, scratch: &mut Scratch) -> Option<f64> {
    let Scratch { tile_means, slots, means, buffers, ranks, mean_ranks, .. } = scratch;
    let all = &tile_means[r * by_target.stride..][..by_target.patterns];
    if !all.iter().any(|m| m.is_nan()) {
        if all.len() >= 3 && all.len() < EXACT_RANK_SUMS {
            return rank_r_sorted(ascending(all, buffers), &by_target.centred, by_target.sxx);
        }
        ranks_into(all, buffers, ranks);
        return (all.len() >= 3).then(|| rank_r(&by_target.diagonal_ranks, ranks)).flatten();
    }
    // Some patterns keep no held-out seating: rank the others, their diagonals in the
    // diagonals' order found once.
    means.clear();
    slots.clear();
    for &mean in all {
        slots.push(if mean.is_nan() { DROPPED } else { means.len() as u32 });
        if !mean.is_nan() {
            means.push(mean);
        }
    }
    if means.len() < 3 {
        return None;
    }
    kept_diagonal_ranks(&by_target.by_diagonal, slots, means.len(), ranks);
    if means.len() < EXACT_RANK_SUMS {
        let centre = (means.len() as f64 + 1.0) / 2.0;
        ranks.iter_mut().for_each(|rank| *rank -= centre);
        let sxx = ranks.iter().fold(0.0, |sum, dx| sum + dx * dx);
        return rank_r_sorted(ascending(means, buffers), ranks, sxx);
    }
    ranks_into(means, buffers, mean_ranks);
    rank_r(ranks, mean_ranks)
}

/// In `slots`, a pattern that keeps no held-out seating.
const DROPPED: u32 = u32::MAX;

/// The average ranks of the `kept` patterns' diagonals, each at its place among the kept
/// (`slots`, pattern by pattern), read off the diagonals in ascending order with their
/// patterns (`by_diagonal`): what `stats::spearman::average_ranks` gives for the kept
/// diagonals, without sorting them again.
fn kept_diagonal_ranks(by_diagonal: &[(f64, u32)], slots: &[u32], kept: usize, ranks: &mut Vec<f64>) {
    ranks.clear();
    ranks.resize(kept, 0.0);
    let mut before = 0;
    for tied in by_diagonal.chunk_by(|a, b| a.0 == b.0) {
        let count = tied.iter().filter(|&&(_, p)| slots[p as usize] != DROPPED).count();
        // Ranks before+1 ..= before+count share their mean.
        let shared = (2 * before + 1 + count) as f64 / 2.0;
        for &(_, p) in tied {
            // A dropped pattern's slot lies beyond the kept ones.
            if let Some(rank) = ranks.get_mut(slots[p as usize] as usize) {
                *rank = shared;
            }
        }
        before += count;
    }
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
    let draws: Vec<Vec<u32>> = (0..resamples).map(|_| resample_weights(stream, targets, targets)).collect();
    let by_target = ByTarget::of(patterns, targets);
    let rhos: Vec<f64> = draws
        .par_chunks(TILE)
        .map_init(Scratch::default, |scratch, tile| replicates(&by_target, tile, scratch))
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .flatten()
        .collect();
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

/// How many times each of `targets` targets is drawn in `draws` draws of `stream.below`:
/// one resample's weights (a site-block resample draws as many as there are targets).
fn resample_weights(stream: &mut Stream, targets: usize, draws: usize) -> Vec<u32> {
    let mut weights = vec![0u32; targets];
    for _ in 0..draws {
        weights[stream.below(targets as u64) as usize] += 1;
    }
    weights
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
            let got = replicates(&by_target, &[weights.to_vec()], &mut Scratch::default())[0];
            assert!((got.unwrap() - want.unwrap()).abs() < 1e-12, "{weights:?}: {got:?} against {want:?}");
        }
    }

    /// Pattern by pattern, as the bootstrap first computed it (each pattern's sum over its
    /// targets, a comparison sort for the ranks): the same rho to the last bit, for patterns
    /// that train at some targets and resamples that leave some patterns out, in full tiles
    /// and a last one of fewer resamples, with patterns that do not fill the last register,
    /// with and without tied means.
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
        let distinct: Vec<Pattern> = (0..301)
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
        // Ten patterns scored as others are: their means tie in every resample.
        let tied: Vec<Pattern> =
            distinct.iter().chain(&distinct[..10]).map(|p| Pattern { diagonal_mm: p.diagonal_mm, per_target: p.per_target.clone() }).collect();
        let mut scratch = Scratch::default();
        let (mut all_kept, mut left_out) = (0, 0);
        for patterns in [distinct, tied] {
            let by_target = ByTarget::of(&patterns, targets);
            // Three draws leave some patterns without a held-out seating; sixteen seldom do.
            for draws in [3, 16] {
                let resamples: Vec<Vec<u32>> = (0..299).map(|_| resample_weights(&mut stream, targets, draws)).collect();
                for tile in resamples.chunks(TILE) {
                    for (weights, got) in tile.iter().zip(replicates(&by_target, tile, &mut scratch)) {
                        match patterns.iter().any(|p| p.per_target.iter().zip(weights).all(|(&(_, k), &w)| k == 0 || w == 0)) {
                            true => left_out += 1,
                            false => all_kept += 1,
                        }
                        assert_eq!(got.map(f64::to_bits), by_pattern(&patterns, weights).map(f64::to_bits), "{weights:?}");
                    }
                }
            }
        }
        assert!(left_out > 0 && all_kept > 0);
    }
}
