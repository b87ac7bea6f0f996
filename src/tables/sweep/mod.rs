//! Sweeps over training sites (`docs/methods.md`, "Sweeps"): one method fitted on every
//! subset of a site pool (or a seeded sample of them, per size), each fit scored only at
//! the evaluation seatings of the sites it did not train on. Per size: the spread of the
//! fits' held-out means, the best and worst pattern with an honest figure by nested
//! leave-one-site-out, and whether larger patterns do better; for three-point sweeps,
//! how much the order of the three points matters.

mod fit;
pub mod frame;
pub mod order;
mod subsets;
mod summary;

use serde::{Deserialize, Serialize};

use crate::data::model::{Seating, Site};
use crate::registration::SweepMethod;

pub use order::{OrderEffect, OrderRule, OrderSet};
pub use summary::{Knee, PatternScore, SizeSummary, SpearmanSummary, SweepSummary};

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
    /// Each row's hull area and predicted error, which only the written rows show: an
    /// ensemble member keeps the summary alone and leaves them out (zero and `None`).
    pub row_details: bool,
}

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

pub use fit::sweep;

#[cfg(test)]
mod tests;
