//! The three-point order effect: eqs. (1)-(5) put the frame's origin at the first point
//! and its x axis toward the second, so the six orders of one triple are six different
//! registrations. Per triple, worst over best held-out mean; and six ordering rules by the
//! triangle's shape (which angle is the origin, which adjacent side is x), each scored by
//! how often it picks the triple's best order.

use super::result::{OrderEffect, OrderRule, OrderSet, PatternScore, SweepRows};
use super::subsets::TRIPLE_ORDERS;
use super::working::{Prepared, RowOrders, SizeFits};
use crate::stats::descriptive::median;

const ORIGINS: [&str; 3] = ["widest", "middle", "narrowest"];
const AXES: [&str; 2] = ["farther", "nearer"];

/// Relative tolerance for equal angles and sides (breadboard grids make many).
const SHAPE_TIE: f64 = 1e-9;

/// Which rules an order of the triangle (origin, x) satisfies: (origin rank, axis) for
/// every rank and axis class it ties into.
fn rules_of(n: &[nalgebra::Vector3<f64>; 3], order: [usize; 3]) -> Vec<(usize, usize)> {
    let angle = |v: usize| {
        let (a, b) = ((v + 1) % 3, (v + 2) % 3);
        (n[a] - n[v]).angle(&(n[b] - n[v]))
    };
    let angles = [angle(0), angle(1), angle(2)];
    let tie = |x: f64, y: f64| (x - y).abs() <= SHAPE_TIE * x.abs().max(y.abs()).max(1.0);
    // Ranks the origin's angle can take: 0 widest .. 2 narrowest, shared among ties.
    let origin = order[0];
    let wider = angles.iter().filter(|&&a| a > angles[origin] && !tie(a, angles[origin])).count();
    let equal = angles.iter().filter(|&&a| tie(a, angles[origin])).count();
    let ranks = wider..wider + equal;
    let (to_x, to_other) = ((n[order[1]] - n[origin]).norm(), (n[order[2]] - n[origin]).norm());
    let axes: Vec<usize> = if tie(to_x, to_other) {
        vec![0, 1]
    } else if to_x > to_other {
        vec![0]
    } else {
        vec![1]
    };
    ranks.flat_map(|r| axes.iter().map(move |&a| (r, a))).collect()
}

pub(super) fn order_effect(prepared: &Prepared, fits: &SizeFits, rows: &SweepRows, orders: &RowOrders) -> Option<OrderEffect> {
    let mut ratios = Vec::new();
    let mut largest: Option<OrderSet> = None;
    let mut rule_best = [[0.0f64; 2]; 3];
    let mut rule_ratios: [[Vec<f64>; 2]; 3] = Default::default();
    for group in fits.groups.iter().filter(|g| g.len() == TRIPLE_ORDERS.len()).map(|g| &fits.valid[g.clone()]) {
        let means: Vec<f64> = group.iter().map(|&r| rows.mean_mm[r]).collect();
        let (best, worst) = extremes(&means);
        let ratio = means[worst] / means[best];
        ratios.push(ratio);
        if largest.as_ref().is_none_or(|l| ratio > l.ratio) {
            let pattern = |r: usize| PatternScore { sites: prepared.site_names(&orders[r]), mean_mm: rows.mean_mm[r], honest_mean_mm: None };
            let mut in_pool_order = orders[group[0]].clone();
            in_pool_order.sort_unstable();
            largest = Some(OrderSet { sites: prepared.site_names(&in_pool_order), best: pattern(group[best]), worst: pattern(group[worst]), ratio });
        }
        // The triple's points in the order of its first fit (TRIPLE_ORDERS[0] is the identity).
        let first = &orders[group[0]];
        let [Some(a), Some(b), Some(c)] = [0, 1, 2].map(|k| first.get(k).map(|&i| i as usize)) else { continue };
        let n = [prepared.pool_n[a], prepared.pool_n[b], prepared.pool_n[c]];
        let mut matches: [[Vec<usize>; 2]; 3] = Default::default();
        for (i, order) in TRIPLE_ORDERS.iter().enumerate() {
            for (rank, axis) in rules_of(&n, *order) {
                matches[rank][axis].push(i);
            }
        }
        for rank in 0..3 {
            for axis in 0..2 {
                let m = &matches[rank][axis];
                if m.is_empty() {
                    continue;
                }
                if m.contains(&best) {
                    rule_best[rank][axis] += 1.0 / m.len() as f64;
                }
                let mean = m.iter().map(|&i| means[i]).sum::<f64>() / m.len() as f64;
                rule_ratios[rank][axis].push(mean / means[best]);
            }
        }
    }
    let sets = ratios.len();
    let rules = (0..3)
        .flat_map(|rank| (0..2).map(move |axis| (rank, axis)))
        .filter_map(|(rank, axis)| {
            Some(OrderRule {
                rule: format!("origin at the {} angle, x toward the {} vertex", ORIGINS[rank], AXES[axis]),
                best_fraction: rule_best[rank][axis] / sets as f64,
                median_ratio_to_best: median(&rule_ratios[rank][axis])?,
            })
        })
        .collect();
    Some(OrderEffect { sets, median_ratio: median(&ratios)?, max_ratio: ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max), largest: largest?, rules })
}

/// Indices of the lowest and highest value (first of ties).
fn extremes(values: &[f64]) -> (usize, usize) {
    let mut best = 0;
    let mut worst = 0;
    for (i, v) in values.iter().enumerate() {
        if *v < values[best] {
            best = i;
        }
        if *v > values[worst] {
            worst = i;
        }
    }
    (best, worst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn a_scalene_triangle_gives_each_order_one_rule() {
        // Angles: at 0 the right angle (widest), at 2 the narrowest (|01| = 300 < |02|... ).
        let n = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(300.0, 0.0, 0.0), Vector3::new(0.0, 500.0, 0.0)];
        let mut seen = Vec::new();
        for order in TRIPLE_ORDERS {
            let rules = rules_of(&n, order);
            assert_eq!(rules.len(), 1, "{order:?}: {rules:?}");
            seen.push(rules[0]);
        }
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 6);
        // Origin 0 (the right angle), x toward 2 (500 mm, the farther one).
        assert_eq!(rules_of(&n, [0, 2, 1]), vec![(0, 0)]);
    }

    #[test]
    fn an_isosceles_right_triangle_shares_rules() {
        let n = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(300.0, 0.0, 0.0), Vector3::new(0.0, 300.0, 0.0)];
        // At the right angle both legs are equal: both axis classes.
        assert_eq!(rules_of(&n, [0, 1, 2]), vec![(0, 0), (0, 1)]);
        // The two 45° angles tie for middle and narrowest.
        assert_eq!(rules_of(&n, [1, 0, 2]), vec![(1, 1), (2, 1)]);
    }
}
