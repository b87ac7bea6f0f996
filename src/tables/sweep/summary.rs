//! Per size: the spread of the fits' held-out means, the best and worst pattern with
//! their honest figures, and the rank correlation of error with pattern size; the knee.

use serde::{Deserialize, Serialize};

use super::fit::{Prepared, Scored};
use super::order::order_effect;
use super::{OrderEffect, SweepInput, SweepRows};
use crate::stats::{quantile_linear, spearman};
use crate::tables::TablesError;

/// A knee is a size whose median is within this fraction of the largest size's.
pub const KNEE_WITHIN: f64 = 0.05;

/// `tables/sweep-<id>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    pub id: String,
    pub method: String,
    pub pool: Vec<String>,
    pub seed: u64,
    pub sizes: Vec<SizeSummary>,
    pub knee: Option<Knee>,
    pub order_effect: Option<OrderEffect>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeSummary {
    pub size: usize,
    /// Fits attempted (three-point: ordered triples).
    pub subsets: usize,
    /// A seeded sample rather than every subset.
    pub sampled: bool,
    /// Fits skipped as degenerate (collinear sites).
    pub degenerate: usize,
    /// numpy's linear percentiles of the fits' held-out means; `None` when no fit of the
    /// size could be made.
    pub median_mm: Option<f64>,
    pub p05_mm: Option<f64>,
    pub p95_mm: Option<f64>,
    pub best: Option<PatternScore>,
    pub worst: Option<PatternScore>,
    pub spearman_diagonal: SpearmanSummary,
}

/// A pattern and its held-out mean. `honest_mean_mm`: the same choice (best or worst of
/// the size) made by nested leave-one-site-out, so that the figure is not the extreme of
/// many scored on the same sites.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatternScore {
    /// In fit order.
    pub sites: Vec<String>,
    pub mean_mm: f64,
    pub honest_mean_mm: Option<f64>,
}

/// Spearman's rho of the fits' held-out means against their pattern diagonals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpearmanSummary {
    pub rho: Option<f64>,
    pub p: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Knee {
    pub within: f64,
    pub size: usize,
}

/// One size's fits while they are folded.
pub(super) struct SizeFits {
    pub size: usize,
    pub sampled: bool,
    pub attempted: usize,
    pub degenerate: usize,
    /// Row indices of the fits made, in fit order.
    pub valid: Vec<usize>,
    /// The rows of each subset's fits, in order (up to six per triple for three-point).
    pub groups: Vec<Vec<usize>>,
    pub honest: Honest,
}

impl SizeFits {
    pub fn new(size: usize, sampled: bool, targets: usize) -> SizeFits {
        SizeFits { size, sampled, attempted: 0, degenerate: 0, valid: Vec::new(), groups: Vec::new(), honest: Honest::new(targets) }
    }
}

/// Nested leave-one-site-out, folded fit by fit: for each pool site s with scored
/// seatings, the fit without s whose mean over its other held-out seatings is lowest
/// (highest, for the worst), with its own mean error at s.
pub(super) struct Honest {
    /// Per target: (criterion, mean error at the target, row).
    best: Vec<Option<(f64, f64, usize)>>,
    worst: Vec<Option<(f64, f64, usize)>>,
}

impl Honest {
    pub fn new(targets: usize) -> Honest {
        Honest { best: vec![None; targets], worst: vec![None; targets] }
    }

    pub fn add(&mut self, prepared: &Prepared, fit: &Scored, row: usize) {
        for (t, &(sum_t, n_t)) in fit.per_target.iter().enumerate() {
            // Only pool sites the fit did not train on, and only when it scores elsewhere too.
            if n_t == 0 || prepared.targets[t].pool.is_none() || fit.n == n_t {
                continue;
            }
            let criterion = (fit.sum_mm - sum_t) / (fit.n - n_t) as f64;
            let at = sum_t / n_t as f64;
            if self.best[t].is_none_or(|(c, _, _)| criterion < c) {
                self.best[t] = Some((criterion, at, row));
            }
            if self.worst[t].is_none_or(|(c, _, _)| criterion > c) {
                self.worst[t] = Some((criterion, at, row));
            }
        }
    }

    fn mean(choices: &[Option<(f64, f64, usize)>]) -> Option<f64> {
        let at: Vec<f64> = choices.iter().flatten().map(|c| c.1).collect();
        (!at.is_empty()).then(|| at.iter().sum::<f64>() / at.len() as f64)
    }
}

fn stats_error(id: &str, size: usize) -> impl Fn(crate::stats::StatsError) -> TablesError + '_ {
    move |source| TablesError::SweepStats { id: id.to_string(), size, source }
}

pub(super) fn summarise(input: &SweepInput, prepared: &Prepared, sizes: Vec<SizeFits>, rows: &SweepRows) -> Result<super::SweepSummary, TablesError> {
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
