//! Per size: the spread of the fits' held-out means, the best and worst pattern with
//! their honest figures, and the rank correlation of error with pattern size; the knee.

use super::SweepInput;
use super::order::order_effect;
use super::result::{Knee, PatternScore, SizeSummary, SpearmanSummary, SweepRows, SweepSummary};
use super::working::{Honest, Prepared, SizeFits};
use crate::stats::{quantile_linear, spearman};
use crate::tables::TablesError;

/// A knee is a size whose median is within this fraction of the largest size's.
pub const KNEE_WITHIN: f64 = 0.05;

fn stats_error(id: &str, size: usize) -> impl Fn(crate::stats::StatsError) -> TablesError + '_ {
    move |source| TablesError::SweepStats { id: id.to_string(), size, source }
}

pub(super) fn summarise(input: &SweepInput, prepared: &Prepared, sizes: Vec<SizeFits>, rows: &SweepRows) -> Result<SweepSummary, TablesError> {
    let mut summaries = Vec::with_capacity(sizes.len());
    for fits in &sizes {
        summaries.push(size_summary(input, fits, rows)?);
    }
    let largest = summaries.iter().rev().find_map(|s| s.median_mm);
    let knee = largest.and_then(|last| {
        summaries.iter().find(|s| s.median_mm.is_some_and(|m| (m - last).abs() <= KNEE_WITHIN * last)).map(|s| Knee { within: KNEE_WITHIN, size: s.size })
    });
    let order_effect = match (input.method, sizes.first()) {
        (crate::registration::SweepMethod::ThreePoint, Some(fits)) => order_effect(prepared, fits, rows),
        _ => None,
    };
    Ok(SweepSummary {
        id: input.id.clone(),
        method: input.method.as_str().to_string(),
        pool: prepared.pool_ids.clone(),
        seed: input.seed,
        sizes: summaries,
        knee,
        order_effect,
    })
}

fn size_summary(input: &SweepInput, fits: &SizeFits, rows: &SweepRows) -> Result<SizeSummary, TablesError> {
    let error = || stats_error(&input.id, fits.size);
    let means: Vec<f64> = fits.valid.iter().map(|&r| rows.mean_mm[r]).collect();
    let diagonals: Vec<f64> = fits.valid.iter().map(|&r| rows.diagonal_mm[r]).collect();
    let quantile = |q| if means.is_empty() { Ok(None) } else { quantile_linear(&means, q).map(Some).map_err(error()) };
    let pick = |better: fn(f64, f64) -> bool| {
        fits.valid.iter().copied().fold(None::<usize>, |chosen, r| match chosen {
            Some(c) if !better(rows.mean_mm[r], rows.mean_mm[c]) => Some(c),
            _ => Some(r),
        })
    };
    let pattern = |row: Option<usize>, honest: Option<f64>| {
        row.map(|r| PatternScore { sites: rows.sites[r].split(' ').map(String::from).collect(), mean_mm: rows.mean_mm[r], honest_mean_mm: honest })
    };
    let spearman_diagonal = if means.len() >= 3 {
        let s = spearman(&diagonals, &means).map_err(error())?;
        SpearmanSummary { rho: s.r, p: s.p }
    } else {
        SpearmanSummary { rho: None, p: None }
    };
    Ok(SizeSummary {
        size: fits.size,
        subsets: fits.attempted,
        sampled: fits.sampled,
        degenerate: fits.degenerate,
        median_mm: quantile(0.5)?,
        p05_mm: quantile(0.05)?,
        p95_mm: quantile(0.95)?,
        best: pattern(pick(|a, b| a < b), Honest::mean(&fits.honest.best)),
        worst: pattern(pick(|a, b| a > b), Honest::mean(&fits.honest.worst)),
        spearman_diagonal,
    })
}
