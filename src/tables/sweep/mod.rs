//! Sweeps over training sites (`docs/methods.md`, "Sweeps"): one method fitted on every
//! subset of a site pool (or a seeded sample of them, per size), each fit scored only at
//! the evaluation seatings of the sites it did not train on. Per size: the spread of the
//! fits' held-out means, the best and worst pattern with an honest figure by nested
//! leave-one-site-out, and whether larger patterns do better; for three-point sweeps,
//! how much the order of the three points matters.

// The steps run fit -> summary -> order; the types they share are in `working` (while
// computing) and `result` (what a sweep gives).
mod fit;
pub mod frame;
mod order;
mod rank;
mod result;
pub mod subsets;
mod summary;
mod working;

use serde::Serialize;

use crate::data::model::{Seating, Site};
use crate::registration::SweepMethod;

pub use result::{
    CONSISTENT_BEST_FRACTION, ILL_CONDITIONED_RULE, Knee, OrderEffect, OrderRule, OrderSet, PatternScore, RankReading, SizeSummary, SpearmanSummary, Sweep,
    SweepRows, SweepSummary,
};

/// What a sweep computes from: its method and pool, every site and the seatings it
/// trains and scores on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepInput {
    pub id: String,
    pub method: SweepMethod,
    /// The pool sites, in pool order (a subset lists its sites in this order).
    pub pool: Vec<Site>,
    /// Every site of the dataset: the held-out sites of a subset are all scored sites
    /// outside it, in the pool or not.
    pub sites: Vec<Site>,
    /// The sweep's training selection at the pool sites.
    pub training: Vec<Seating>,
    /// The sweep's evaluation selection, every site.
    pub scored: Vec<Seating>,
    pub sizes: Vec<usize>,
    pub max_subsets: usize,
    /// Seeds the sample of subsets where a size has more than `max_subsets`.
    pub seed: u64,
    /// The pooled localisation error FLE² of the dataset's repeated seatings (SPEC §14),
    /// for each fit's predicted error; `None` without repeats.
    pub fle_sq_mm2: Option<f64>,
    /// Each row's hull area and predicted error, and the readings over patterns (the rank
    /// correlation with its interval, the honest figures of the best and worst pattern),
    /// which only the written outputs show: an ensemble member keeps each size's spread,
    /// best and worst pattern, knee and order effect, and leaves them out (zero, `None`,
    /// not tested).
    pub row_details: bool,
    /// Site-block bootstrap resamples of the rank correlation (0: none).
    pub resamples: usize,
    /// The level of its interval; α = 1 − confidence for the size-wise readings.
    pub confidence: f64,
}

pub use fit::sweep;

#[cfg(test)]
mod tests;
