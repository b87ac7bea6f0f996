//! Spearman's rank correlation (`scipy.stats.spearmanr`): Pearson's r of the average
//! ranks (ties share the mean of their ranks), two-sided p from Student's t with n - 2
//! degrees of freedom, as scipy computes it.

use super::error::StatsError;
use super::pearson::{PearsonResult, pearson};

/// Average ranks, 1-based, in input order.
pub fn average_ranks(xs: &[f64]) -> Vec<f64> {
    let (mut order, mut ranks) = (Vec::new(), Vec::new());
    average_ranks_into(xs, &mut order, &mut ranks);
    ranks
}

/// [`average_ranks`] into `ranks`, with `order` as the sort's buffer: a caller that ranks
/// many samples (a bootstrap) reuses both.
pub fn average_ranks_into(xs: &[f64], order: &mut Vec<usize>, ranks: &mut Vec<f64>) {
    order.clear();
    order.extend(0..xs.len());
    // Unstable is enough: equal values share one rank whatever their order.
    order.sort_unstable_by(|&a, &b| xs[a].total_cmp(&xs[b]));
    ranks.clear();
    ranks.resize(xs.len(), 0.0);
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && xs[order[end]] == xs[order[start]] {
            end += 1;
        }
        // Ranks start+1 ..= end share their mean.
        let shared = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = shared;
        }
        start = end;
    }
}

/// Spearman's rho and its p, as a [`PearsonResult`] of the ranks (`None` with a reason
/// when either variable is constant).
pub fn spearman(x: &[f64], y: &[f64]) -> Result<PearsonResult, StatsError> {
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch { what: "Spearman correlation".into(), x_len: x.len(), y_len: y.len() });
    }
    super::descriptive::check_sample("Spearman correlation x", x, 2)?;
    super::descriptive::check_sample("Spearman correlation y", y, 2)?;
    pearson(&average_ranks(x), &average_ranks(y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_opt_close, assert_opt_p_close};

    #[test]
    fn ties_share_their_mean_rank() {
        assert_eq!(average_ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }

    #[test]
    fn matches_scipy() {
        for case in &reference::load().spearman {
            let got = spearman(&case.x, &case.y).unwrap();
            assert_opt_close(&case.name, got.r, case.rho, STATISTIC_RELATIVE);
            assert_opt_p_close(&case.name, got.p, case.p);
        }
    }
}
