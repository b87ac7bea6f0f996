//! Per size: the spread of the fits' held-out means, the best and worst pattern with
//! their honest figures, and the rank correlation of error with pattern size; the knee.

use rayon::prelude::*;

use super::SweepInput;
use super::order::order_effect;
use super::rank::{adjust_over_sizes, rank_correlation};
use super::result::{Knee, PatternScore, SizeSummary, SpearmanSummary, SweepRows, SweepSummary};
use super::working::{Honest, Prepared, RowOrders, SizeFits};
use crate::random::Stream;
use crate::stats::quantile_linear;
use crate::tables::TablesError;

/// A knee is a size whose median is within this fraction of the largest size's.
pub const KNEE_WITHIN: f64 = 0.05;

fn stats_error(id: &str, size: usize) -> impl Fn(crate::stats::StatsError) -> TablesError + '_ {
    move |source| TablesError::SweepStats { id: id.to_string(), size, source }
}

pub(super) fn summarise(
    input: &SweepInput,
    prepared: &Prepared,
    sizes: Vec<SizeFits>,
    rows: &SweepRows,
    orders: &RowOrders,
) -> Result<SweepSummary, TablesError> {
    // The interval is shown only with the written outputs (`row_details`).
    let resamples = if input.row_details { input.resamples } else { 0 };
    // Each size draws from its own stream: the sizes are summarised side by side, and the
    // first error in size order is the one reported.
    let summaries: Vec<Result<SizeSummary, TablesError>> = sizes.par_iter().map(|fits| size_summary(input, prepared, fits, rows, orders, resamples)).collect();
    let mut summaries = summaries.into_iter().collect::<Result<Vec<_>, _>>()?;
    adjust_over_sizes(&mut summaries.iter_mut().map(|s| &mut s.spearman_diagonal).collect::<Vec<_>>(), 1.0 - input.confidence)
        .map_err(|source| TablesError::SweepStats { id: input.id.clone(), size: 0, source })?;
    let largest = summaries.iter().rev().find_map(|s| s.median_mm);
    let knee = largest.and_then(|last| {
        summaries.iter().find(|s| s.median_mm.is_some_and(|m| (m - last).abs() <= KNEE_WITHIN * last)).map(|s| Knee { within: KNEE_WITHIN, size: s.size })
    });
    let order_effect = match (input.method, sizes.first()) {
        (crate::registration::SweepMethod::ThreePoint, Some(fits)) => order_effect(prepared, fits, rows, orders),
        _ => None,
    };
    Ok(SweepSummary {
        id: input.id.clone(),
        method: input.method.as_str().to_string(),
        pool: prepared.pool_ids.clone(),
        seed: input.seed,
        min_altitude_mm: input.method.min_altitude_mm(),
        resamples,
        confidence: input.confidence,
        sizes: summaries,
        knee,
        order_effect,
    })
}

fn size_summary(
    input: &SweepInput,
    prepared: &Prepared,
    fits: &SizeFits,
    rows: &SweepRows,
    orders: &RowOrders,
    resamples: usize,
) -> Result<SizeSummary, TablesError> {
    let error = || stats_error(&input.id, fits.size);
    let means: Vec<f64> = fits.valid.iter().map(|&r| rows.mean_mm[r]).collect();
    let quantile = |q| if means.is_empty() { Ok(None) } else { quantile_linear(&means, q).map(Some).map_err(error()) };
    let pick = |better: fn(f64, f64) -> bool| {
        fits.valid.iter().copied().fold(None::<usize>, |chosen, r| match chosen {
            Some(c) if !better(rows.mean_mm[r], rows.mean_mm[c]) => Some(c),
            _ => Some(r),
        })
    };
    let pattern = |row: Option<usize>, honest: Option<f64>| {
        row.map(|r| PatternScore { sites: prepared.site_names(&orders[r]), mean_mm: rows.mean_mm[r], honest_mean_mm: honest })
    };
    let spearman_diagonal = if input.row_details {
        let mut stream = Stream::for_node(input.seed, &format!("sweep/{}/size-{}/rank", input.id, fits.size));
        rank_correlation(&fits.patterns, prepared.targets.len(), resamples, input.confidence, &mut stream).map_err(error())?
    } else {
        SpearmanSummary::default()
    };
    Ok(SizeSummary {
        size: fits.size,
        subsets: fits.attempted,
        sampled: fits.sampled,
        degenerate: fits.degenerate,
        ill_conditioned: fits.ill_conditioned,
        median_mm: quantile(0.5)?,
        p05_mm: quantile(0.05)?,
        p95_mm: quantile(0.95)?,
        best: pattern(pick(|a, b| a < b), Honest::mean(&fits.honest.best)),
        worst: pattern(pick(|a, b| a > b), Honest::mean(&fits.honest.worst)),
        spearman_diagonal,
    })
}
