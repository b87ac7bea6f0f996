//! The experiment's sweeps across the members (`summary.json` `"sweeps"`): per size, the
//! 5/50/95 % quantiles of the members' median held-out means and the fraction of members
//! whose median fell from the previous size; where the knee falls.

use std::collections::BTreeMap;

use super::context::{EnsembleContext, SweepShape};
use super::member::MemberRecord;
use super::summary::rate;
use crate::formats::ensemble_summary::{Quantiles, RuleEnsemble, SweepEnsemble, SweepSizeEnsemble};
use crate::stats::quantile_linear;

/// 5/50/95 % (numpy's linear); `None` for no values.
pub fn quantiles(values: &[f64]) -> Option<Quantiles> {
    let q = |p| quantile_linear(values, p).ok();
    Some(Quantiles { q05: q(0.05)?, q50: q(0.5)?, q95: q(0.95)? })
}

pub fn summarize(context: &EnsembleContext, records: &[MemberRecord]) -> Vec<SweepEnsemble> {
    sweeps(&context.sweeps, context.confidence, records)
}

fn sweeps(shapes: &[SweepShape], confidence: f64, records: &[MemberRecord]) -> Vec<SweepEnsemble> {
    shapes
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
                    let median_mm = quantiles(&known);
                    let fraction_lower = (k > 0).then(|| {
                        let pairs: Vec<(f64, f64)> = medians(k - 1).into_iter().zip(&here).filter_map(|(a, b)| Some((a?, (*b)?))).collect();
                        let lower = pairs.iter().filter(|(a, b)| b < a).count();
                        rate(lower as i64, pairs.len() as i64, confidence)
                    });
                    SweepSizeEnsemble { size, fraction_lower, median_mm }
                })
                .collect();
            let mut counts: BTreeMap<usize, usize> = BTreeMap::new();
            for size in records.iter().filter_map(|r| r.sweeps.get(s).and_then(|x| x.knee)) {
                *counts.entry(size).or_default() += 1;
            }
            let knee = counts.into_iter().map(|(size, n)| (size, n as f64 / records.len() as f64)).collect();
            let rules = shape
                .rules
                .iter()
                .enumerate()
                .map(|(i, rule)| {
                    let shares: Vec<f64> = records.iter().filter_map(|r| r.sweeps.get(s).and_then(|x| x.rule_best_fractions.get(i).copied())).collect();
                    let consistent = shares.iter().filter(|&&f| f >= crate::tables::sweep::CONSISTENT_BEST_FRACTION).count();
                    RuleEnsemble { rule: rule.clone(), best_fraction: quantiles(&shares), consistent: rate(consistent as i64, shares.len() as i64, confidence) }
                })
                .collect();
            SweepEnsemble { id: shape.id.clone(), method: shape.method.clone(), max_subsets: shape.max_subsets, sizes, knee, rules }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::member::SweepRecord;

    fn member(medians: &[Option<f64>], knee: Option<usize>) -> MemberRecord {
        MemberRecord {
            member: 0,
            seed: 0,
            parameters: Vec::new(),
            variants: Vec::new(),
            verdicts: Vec::new(),
            sweeps: vec![SweepRecord { medians: medians.to_vec(), knee, rule_best_fractions: Vec::new() }],
            truths: Vec::new(),
            budget: Vec::new(),
            links: Vec::new(),
        }
    }

    #[test]
    fn fractions_lower_and_knees_count_members() {
        let shape = SweepShape { id: "ls".into(), method: "least-squares".into(), sizes: vec![3, 4, 5], max_subsets: 50, rules: Vec::new() };
        let records = [
            member(&[Some(1.0), Some(0.8), Some(0.7)], Some(4)),
            member(&[Some(1.0), Some(1.1), Some(0.9)], Some(5)),
            member(&[Some(0.9), None, Some(0.6)], Some(4)),
            member(&[Some(1.2), Some(0.9), Some(0.95)], None),
        ];
        let summary = &sweeps(&[shape], 0.95, &records)[0];
        assert!(summary.sizes[0].fraction_lower.is_none());
        // Size 4 against 3: members 1 and 4 lower, member 2 higher, member 3 not fitted.
        let four = summary.sizes[1].fraction_lower.as_ref().unwrap();
        assert_eq!((four.count, four.of), (2, 3));
        let five = summary.sizes[2].fraction_lower.as_ref().unwrap();
        assert_eq!((five.count, five.of), (2, 3));
        assert_eq!(summary.sizes[1].median_mm.unwrap().q50, 0.9);
        assert_eq!(summary.knee, BTreeMap::from([(4, 0.5), (5, 0.25)]));
    }
}
