//! The experiment's sweeps across the members (`summary.json` `"sweeps"`): per size, the
//! 5/50/95 % quantiles of the members' median held-out means and the fraction of members
//! whose median fell from the previous size; where the knee falls.

use std::collections::BTreeMap;

use serde::Serialize;

use super::context::EnsembleContext;
use super::member::MemberRecord;
use super::summary::{Quantiles, Rate};
use crate::stats::quantile_linear;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepEnsemble {
    pub id: String,
    pub method: String,
    /// Fits per size in each member, at most.
    pub max_subsets: usize,
    pub sizes: Vec<SweepSizeEnsemble>,
    /// Fraction of members per knee size (members without a knee are left out).
    pub knee: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSizeEnsemble {
    pub size: usize,
    /// Members whose median is below the previous size's (`None` for the first size).
    pub fraction_lower: Option<Rate>,
    /// Quantiles of the members' medians; `None` when no member fitted this size.
    pub median_mm: Option<Quantiles>,
}

pub fn summarize(context: &EnsembleContext, records: &[MemberRecord]) -> Vec<SweepEnsemble> {
    context
        .sweeps
        .iter()
        .enumerate()
        .map(|(s, shape)| {
            let medians =
                |k: usize| -> Vec<Option<f64>> { records.iter().map(|r| r.sweeps.get(s).and_then(|x| x.medians.get(k).copied().flatten())).collect() };
            let sizes = shape
                .sizes
                .iter()
                .enumerate()
                .map(|(k, &size)| {
                    let here = medians(k);
                    let known: Vec<f64> = here.iter().flatten().copied().collect();
                    let q = |p| quantile_linear(&known, p).ok();
                    let median_mm = match (q(0.05), q(0.5), q(0.95)) {
                        (Some(q05), Some(q50), Some(q95)) => Some(Quantiles { q05, q50, q95 }),
                        _ => None,
                    };
                    let fraction_lower = (k > 0).then(|| {
                        let pairs: Vec<(f64, f64)> = medians(k - 1).into_iter().zip(&here).filter_map(|(a, b)| Some((a?, (*b)?))).collect();
                        let lower = pairs.iter().filter(|(a, b)| b < a).count();
                        Rate::new(lower as i64, pairs.len() as i64, context.confidence)
                    });
                    SweepSizeEnsemble { size, fraction_lower, median_mm }
                })
                .collect();
            let mut knee: BTreeMap<String, f64> = BTreeMap::new();
            for size in records.iter().filter_map(|r| r.sweeps.get(s).and_then(|x| x.knee)) {
                *knee.entry(format!("{size:02}")).or_default() += 1.0 / records.len() as f64;
            }
            SweepEnsemble { id: shape.id.clone(), method: shape.method.clone(), max_subsets: shape.max_subsets, sizes, knee }
        })
        .collect()
}
