//! What a sweep gives: every fit's row (`tables/sweep-<id>.csv`) and the summary
//! (`tables/sweep-<id>.json`): per size, the spread of the fits' held-out means, the best
//! and worst pattern and the rank correlation with the pattern's size; the knee; for
//! three-point sweeps, the order effect and its ordering rules.

use serde::{Deserialize, Serialize};

/// Every fitted subset, one entry per row of `tables/sweep-<id>.csv`, in size order and
/// within a size in the order the subsets were fitted (lexicographic in pool order).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepRows {
    pub size: Vec<u32>,
    /// Site ids, space-separated, in fit order.
    pub sites: Vec<String>,
    /// How many scored sites lie outside the subset.
    pub held_out_sites: Vec<u32>,
    /// Held-out seatings scored.
    pub n: Vec<u32>,
    pub mean_mm: Vec<f64>,
    pub max_mm: Vec<f64>,
    /// Largest distance between two of the subset's sites in N.
    pub diagonal_mm: Vec<f64>,
    /// Area of their convex hull in their best-fit plane.
    pub hull_area_mm2: Vec<f64>,
    /// Eq. (46) plus FLE (SPEC §14), the RMS error expected of a held-out seating,
    /// averaged over the held-out sites.
    pub tre_pred_rms_mm: Vec<Option<f64>>,
    /// The pattern's sites are within `min_altitude_mm` of a line (`ILL_CONDITIONED_RULE`):
    /// the fit is kept here but left out of every statistic of the summary.
    #[serde(default)]
    pub ill_conditioned: Vec<bool>,
}

impl SweepRows {
    pub fn len(&self) -> usize {
        self.size.len()
    }

    pub fn is_empty(&self) -> bool {
        self.size.is_empty()
    }
}

/// A sweep's result: its summary (`tables/sweep-<id>.json`) and every fit's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    pub summary: SweepSummary,
    pub rows: SweepRows,
}

/// `tables/sweep-<id>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    pub id: String,
    pub method: String,
    pub pool: Vec<String>,
    pub seed: u64,
    /// The guard of `ill_conditioned` patterns: the three-point method's own (or the
    /// combinatorial sweep's `min_altitude_mm`).
    #[serde(default)]
    pub min_altitude_mm: f64,
    /// Site-block bootstrap resamples of each size's rank correlation.
    #[serde(default)]
    pub resamples: usize,
    #[serde(default)]
    pub confidence: f64,
    pub sizes: Vec<SizeSummary>,
    pub knee: Option<Knee>,
    pub order_effect: Option<OrderEffect>,
}

/// One size's fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeSummary {
    pub size: usize,
    /// Fits attempted (three-point: ordered triples).
    pub subsets: usize,
    /// A seeded sample rather than every subset.
    pub sampled: bool,
    /// Fits skipped as degenerate (collinear sites).
    pub degenerate: usize,
    /// Fits made on ill-conditioned patterns (`ILL_CONDITIONED_RULE`): in the rows, left
    /// out of this size's statistics (percentiles, best and worst, honest figures, rank
    /// correlation, order effect).
    #[serde(default)]
    pub ill_conditioned: usize,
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

/// Spearman's rho of the patterns' held-out means against their diagonals, one value
/// per pattern (a three-point triple's orders averaged: its six fits share their sites),
/// with a site-block bootstrap: the scored sites resampled with replacement and every
/// pattern's held-out mean recomputed from the resampled sites. The patterns are all
/// scored at the same sites, so no p over patterns or fits is given.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SpearmanSummary {
    /// Patterns correlated (well-conditioned, with at least one fit).
    #[serde(default)]
    pub patterns: usize,
    pub rho: Option<f64>,
    /// Percentile interval of rho over the resamples, at the sweep's confidence.
    #[serde(default)]
    pub ci: Option<[f64; 2]>,
    /// Two-sided bootstrap p of rho = 0: 2 min(#(rho* <= 0) + 1, #(rho* >= 0) + 1) / (B + 1),
    /// at most 1, over the B resamples that gave a rho.
    #[serde(default)]
    pub p_bootstrap: Option<f64>,
    /// `p_bootstrap` adjusted by Holm over the sweep's sizes.
    #[serde(default)]
    pub p_holm: Option<f64>,
    /// What `p_holm` against α = 1 − confidence and rho's sign say.
    #[serde(default)]
    pub reading: RankReading,
}

/// Whether larger patterns give lower held-out error at a size.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RankReading {
    /// rho < 0 with Holm p < α.
    LargerLower,
    /// rho > 0 with Holm p < α: against the paper's conclusion 3.
    LargerHigher,
    /// Holm p ≥ α.
    NotSignificant,
    /// No rho (fewer than three patterns, a constant variable) or no bootstrap.
    #[default]
    NotTested,
}

/// When a pattern is ill-conditioned, as `docs/methods.md` states it.
pub const ILL_CONDITIONED_RULE: &str =
    "a triple whose smallest altitude in N or R, or a larger set whose RMS distance from its line of largest spread, is below min_altitude_mm";

/// The smallest size whose median is within the fraction `within` of the largest size's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Knee {
    pub within: f64,
    pub size: usize,
}

/// How much the order of a triple's three points matters (three-point sweeps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderEffect {
    /// Triples with all six orders fitted.
    pub sets: usize,
    /// Median and largest, over the triples, of worst / best held-out mean.
    pub median_ratio: f64,
    pub max_ratio: f64,
    pub largest: OrderSet,
    pub rules: Vec<OrderRule>,
}

/// The triple whose order matters most.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderSet {
    /// The three sites in pool order.
    pub sites: Vec<String>,
    pub best: PatternScore,
    pub worst: PatternScore,
    pub ratio: f64,
}

/// One way of ordering a triangle's vertices by its shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderRule {
    /// e.g. "origin at the widest angle, x toward the farther vertex".
    pub rule: String,
    /// Mean over triples of the chance that the rule's order is the best of the six
    /// (1/6 by chance; a triangle with equal angles or sides gives the rule several
    /// orders, each counted by its share).
    pub best_fraction: f64,
    /// Median over triples of the rule's held-out mean over the best order's.
    pub median_ratio_to_best: f64,
}

/// A rule wins consistently when it picks the best order at least this often (three
/// times chance) and has the lowest median ratio of the rules.
pub const CONSISTENT_BEST_FRACTION: f64 = 0.5;

impl OrderEffect {
    /// The rule that wins consistently, if one does (`CONSISTENT_BEST_FRACTION`).
    pub fn winning_rule(&self) -> Option<&OrderRule> {
        let lowest = self.rules.iter().min_by(|a, b| a.median_ratio_to_best.total_cmp(&b.median_ratio_to_best))?;
        (lowest.best_fraction >= CONSISTENT_BEST_FRACTION).then_some(lowest)
    }
}
