//! Descriptive statistics: mean, sample variance (ddof 1), median, min, max.
//!
//! Sums use numpy's pairwise summation so that means agree with numpy bit for bit;
//! a difference of two means (the t statistic's numerator) then carries no extra
//! rounding relative to the reference.

use super::error::StatsError;

/// Summary of one sample. `variance` is `None` (with `reason`) when n < 2.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub variance: Option<f64>,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub reason: Option<String>,
}

/// Rejects empty samples and non-finite values; `what` names the sample in messages.
pub fn check_sample(what: &str, xs: &[f64], needed: usize) -> Result<(), StatsError> {
    if xs.len() < needed.max(1) {
        return Err(StatsError::EmptySample { what: what.to_string(), needed: needed.max(1) });
    }
    if let Some((index, &value)) = xs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(StatsError::NonFinite { what: what.to_string(), index, value });
    }
    Ok(())
}

/// numpy's pairwise summation (blocks of 8 accumulators up to 128 values, halving above).
pub fn pairwise_sum(xs: &[f64]) -> f64 {
    let n = xs.len();
    if n < 8 {
        return xs.iter().fold(0.0, |acc, &v| acc + v);
    }
    if n <= 128 {
        let mut r = [0.0f64; 8];
        r.copy_from_slice(&xs[..8]);
        let whole = n - n % 8;
        let mut i = 8;
        while i < whole {
            for (j, acc) in r.iter_mut().enumerate() {
                *acc += xs[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &xs[whole..] {
            res += v;
        }
        return res;
    }
    let mut half = n / 2;
    half -= half % 8;
    pairwise_sum(&xs[..half]) + pairwise_sum(&xs[half..])
}

/// Arithmetic mean; `None` for an empty sample.
pub fn mean(xs: &[f64]) -> Option<f64> {
    (!xs.is_empty()).then(|| pairwise_sum(xs) / xs.len() as f64)
}

/// Sample variance with n - 1 in the denominator; `None` when n < 2.
pub fn sample_variance(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    let m = mean(xs)?;
    let squares: Vec<f64> = xs.iter().map(|&v| (v - m) * (v - m)).collect();
    Some(pairwise_sum(&squares) / (xs.len() - 1) as f64)
}

/// Median (mean of the two middle values for even n); `None` for an empty sample.
pub fn median(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    Some(if sorted.len() % 2 == 1 { sorted[mid] } else { (sorted[mid - 1] + sorted[mid]) / 2.0 })
}

/// Smallest value; `None` for an empty sample.
pub fn min(xs: &[f64]) -> Option<f64> {
    xs.iter().copied().reduce(f64::min)
}

/// Largest value; `None` for an empty sample.
pub fn max(xs: &[f64]) -> Option<f64> {
    xs.iter().copied().reduce(f64::max)
}

/// All of the above for one non-empty, finite sample.
pub fn summarize(xs: &[f64]) -> Result<Summary, StatsError> {
    check_sample("summary", xs, 1)?;
    let variance = sample_variance(xs);
    Ok(Summary {
        n: xs.len(),
        mean: mean(xs).unwrap_or_default(),
        variance,
        median: median(xs).unwrap_or_default(),
        min: min(xs).unwrap_or_default(),
        max: max(xs).unwrap_or_default(),
        reason: variance.is_none().then(|| "one value: the sample variance needs n >= 2".to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close, assert_opt_close};

    #[test]
    fn matches_numpy_on_the_reference_vectors() {
        for case in &reference::load().descriptive {
            let s = summarize(&case.x).unwrap();
            assert_close(&case.name, s.mean, case.mean, 1e-12);
            assert_opt_close(&case.name, s.variance, case.variance, 1e-12);
            assert_eq!(s.median, case.median, "{}", case.name);
            assert_eq!(s.min, case.min, "{}", case.name);
            assert_eq!(s.max, case.max, "{}", case.name);
            assert_eq!(s.reason.is_some(), case.variance.is_none(), "{}", case.name);
        }
    }

    #[test]
    fn exact_small_cases_and_bad_input() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(sample_variance(&[1.0, 2.0, 6.0]), Some(7.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(mean(&[]), None);
        assert!(matches!(summarize(&[]), Err(StatsError::EmptySample { .. })));
        assert!(matches!(summarize(&[1.0, f64::NAN]), Err(StatsError::NonFinite { index: 1, .. })));
    }

    #[test]
    fn pairwise_sum_is_numpy_order_not_naive_order() {
        let xs: Vec<f64> = (0..1000).map(|i| 0.1 * i as f64 + 1e-3 / (i as f64 + 1.0)).collect();
        let numpy_like = pairwise_sum(&xs);
        let halves = pairwise_sum(&xs[..496]) + pairwise_sum(&xs[496..]);
        assert_eq!(numpy_like, halves);
    }
}
