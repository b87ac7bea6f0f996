//! The experiment's links across the members (`summary.json` `"links"` and
//! `"link_pairs"`, SPEC §24): each link's mean inter-robot error in sample, left out and
//! true, and for every two links between the same two robots how often one is the lower,
//! member by member (the same testbed, so the comparison is paired).

use super::context::{EnsembleContext, LinkShape};
use super::member::{LinkRecord, MemberRecord};
use super::summary::rate;
use super::sweeps::quantiles;
use crate::formats::ensemble_summary::{LinkEnsemble, LinkPairEnsemble};
use crate::stats::quantile_linear;

fn figures(records: &[MemberRecord], link: usize, figure: fn(&LinkRecord) -> Option<f64>) -> Vec<Option<f64>> {
    records.iter().map(|r| r.links.get(link).and_then(figure)).collect()
}

pub fn summarize(context: &EnsembleContext, records: &[MemberRecord]) -> (Vec<LinkEnsemble>, Vec<LinkPairEnsemble>) {
    let known = |values: Vec<Option<f64>>| quantiles(&values.into_iter().flatten().collect::<Vec<_>>());
    let links = context
        .links
        .iter()
        .enumerate()
        .map(|(k, l)| LinkEnsemble {
            link: l.id.clone(),
            method: l.method.clone(),
            from: l.from.clone(),
            to: l.to.clone(),
            from_robot: l.from_robot.clone(),
            to_robot: l.to_robot.clone(),
            in_sample_mean_mm: known(figures(records, k, |r| r.in_sample_mean_mm)),
            loso_mean_mm: known(figures(records, k, |r| r.loso_mean_mm)),
            true_mean_mm: known(figures(records, k, |r| r.true_mean_mm)),
        })
        .collect();
    let same_robots = |a: &LinkShape, b: &LinkShape| {
        let (x, y) = ([&a.from_robot, &a.to_robot], [&b.from_robot, &b.to_robot]);
        x == y || x == [y[1], y[0]]
    };
    let mut pairs = Vec::new();
    for (i, a) in context.links.iter().enumerate() {
        for (j, b) in context.links.iter().enumerate().skip(i + 1) {
            if !same_robots(a, b) {
                continue;
            }
            let paired = |figure: fn(&LinkRecord) -> Option<f64>| -> Vec<f64> {
                figures(records, i, figure).into_iter().zip(figures(records, j, figure)).filter_map(|(x, y)| Some(x? - y?)).collect()
            };
            let lower = |differences: &[f64]| rate(differences.iter().filter(|d| **d < 0.0).count() as i64, differences.len() as i64, context.confidence);
            let median = |differences: &[f64]| quantile_linear(differences, 0.5).ok();
            let (loso, truth) = (paired(|r| r.loso_mean_mm), paired(|r| r.true_mean_mm));
            pairs.push(LinkPairEnsemble {
                a: a.id.clone(),
                b: b.id.clone(),
                a_lower_loso: lower(&loso),
                a_lower_true: lower(&truth),
                median_loso_difference_mm: median(&loso),
                median_true_difference_mm: median(&truth),
            });
        }
    }
    (links, pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(a: (f64, f64), b: (f64, f64)) -> MemberRecord {
        let link = |(loso, truth): (f64, f64)| LinkRecord {
            in_sample_mean_mm: Some(loso / 2.0),
            in_sample_max_mm: Some(loso),
            loso_mean_mm: Some(loso),
            true_mean_mm: Some(truth),
            true_max_mm: Some(truth),
        };
        MemberRecord {
            member: 0,
            seed: 0,
            parameters: Vec::new(),
            variants: Vec::new(),
            verdicts: Vec::new(),
            sweeps: Vec::new(),
            truths: Vec::new(),
            budget: Vec::new(),
            links: vec![link(a), link(b)],
        }
    }

    fn shape(id: &str, from_robot: &str, to_robot: &str) -> LinkShape {
        LinkShape { id: id.into(), method: "direct".into(), from: "x".into(), to: "y".into(), from_robot: from_robot.into(), to_robot: to_robot.into() }
    }

    #[test]
    fn links_between_the_same_robots_are_compared_member_by_member() {
        let records = [record((1.0, 0.5), (2.0, 0.4)), record((1.0, 0.5), (0.5, 0.6)), record((1.0, 0.5), (3.0, 0.7))];
        let mut context = EnsembleContext {
            id: "t".into(),
            title: "t".into(),
            ensemble_file: "t.toml".into(),
            testbed: "t".into(),
            experiment: "t".into(),
            regpipe_version: "0".into(),
            fingerprint: String::new(),
            members: 3,
            seeds: crate::formats::ensemble_summary::Seeds { first: 1, count: 3 },
            grid: Vec::new(),
            confidence: 0.95,
            variants: Vec::new(),
            table2_order: Vec::new(),
            conclusions: Vec::new(),
            published: None,
            sweeps: Vec::new(),
            tuned: Vec::new(),
            budget: Vec::new(),
            budget_members: 0,
            peg_trials: false,
            links: vec![shape("ab", "a", "b"), shape("ba", "b", "a")],
        };
        let (links, pairs) = summarize(&context, &records);
        assert_eq!(links.len(), 2);
        assert_eq!(links[1].loso_mean_mm.as_ref().unwrap().q50, 2.0);
        assert_eq!(pairs.len(), 1);
        let pair = &pairs[0];
        assert_eq!((pair.a.as_str(), pair.b.as_str()), ("ab", "ba"));
        assert_eq!((pair.a_lower_loso.count, pair.a_lower_loso.of), (2, 3));
        assert_eq!((pair.a_lower_true.count, pair.a_lower_true.of), (2, 3));
        assert_eq!(pair.median_loso_difference_mm, Some(-1.0));
        context.links[1] = shape("ac", "a", "c");
        assert!(summarize(&context, &records).1.is_empty());
    }
}
