//! Paired t-test, two-sided (`scipy.stats.ttest_rel(x, y)`): the one-sample t-test of
//! the differences x_i - y_i against 0, with n - 1 degrees of freedom. Used on per-site
//! mean errors of two variants scored at the same sites.

use serde::Serialize;

use super::descriptive::{check_sample, mean, sample_variance};
use super::distributions::{student_t_quantile, student_t_two_sided};
use super::error::StatsError;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedTTestResult {
    pub n: usize,
    /// Mean of x_i - y_i.
    pub mean_difference: f64,
    /// `None` (with `reason`) where scipy gives nan or an infinite t: one pair (the
    /// variance of the differences needs n >= 2), or every difference equal, so the
    /// standard error is 0 (scipy: t = +-inf with p = 0, or nan when all are 0).
    pub statistic: Option<f64>,
    pub p: Option<f64>,
    pub df: Option<f64>,
    /// s_d / sqrt(n), the scale of the t interval; `None` with the statistic.
    pub standard_error: Option<f64>,
    pub reason: Option<String>,
}

impl PairedTTestResult {
    /// The t interval of the mean difference at `confidence`
    /// (`scipy.stats.ttest_rel(x, y).confidence_interval(confidence)`): it excludes 0
    /// exactly when `p` < 1 − confidence. `None` where the test is undefined.
    pub fn interval(&self, confidence: f64) -> Result<Option<[f64; 2]>, StatsError> {
        match (self.standard_error, self.df) {
            (Some(se), Some(df)) => t_interval(self.mean_difference, se, df, confidence).map(Some),
            _ => Ok(None),
        }
    }
}

/// mean ∓ t(1 − a/2, df) se, a = 1 − confidence.
pub fn t_interval(mean: f64, standard_error: f64, df: f64, confidence: f64) -> Result<[f64; 2], StatsError> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(StatsError::BadConfidence(confidence));
    }
    let half = student_t_quantile(1.0 - (1.0 - confidence) / 2.0, df)? * standard_error;
    Ok([mean - half, mean + half])
}

/// Paired t-test of `x` against `y` (same length, finite, non-empty).
pub fn ttest_rel(x: &[f64], y: &[f64]) -> Result<PairedTTestResult, StatsError> {
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch { what: "paired t-test".into(), x_len: x.len(), y_len: y.len() });
    }
    check_sample("paired t-test first sample", x, 1)?;
    check_sample("paired t-test second sample", y, 1)?;
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let n = d.len();
    let mean_difference = mean(&d).unwrap_or_default();
    let undefined = |reason: String| PairedTTestResult { n, mean_difference, statistic: None, p: None, df: None, standard_error: None, reason: Some(reason) };
    let Some(variance) = sample_variance(&d) else {
        return Ok(undefined("one pair: the variance of the differences needs n >= 2".into()));
    };
    if variance == 0.0 {
        return Ok(undefined(format!("every difference is {mean_difference}: the standard error is 0 and t is undefined")));
    }
    // scipy's order of operations: (mean - 0) / sqrt(var / n).
    let standard_error = (variance / n as f64).sqrt();
    let t = mean_difference / standard_error;
    let df = (n - 1) as f64;
    Ok(PairedTTestResult {
        n,
        mean_difference,
        statistic: Some(t),
        p: Some(student_t_two_sided(t, df)?),
        df: Some(df),
        standard_error: Some(standard_error),
        reason: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_close, assert_opt_close, assert_opt_p_close};
    use crate::stats::ttest::{TTestKind, ttest_ind};

    #[test]
    fn matches_scipy_ttest_rel() {
        for case in &reference::load().ttest_rel {
            let got = ttest_rel(&case.x, &case.y).unwrap();
            assert_opt_close(&case.name, got.statistic, case.statistic, STATISTIC_RELATIVE);
            assert_opt_p_close(&case.name, got.p, case.p);
            assert_opt_close(&case.name, got.df, case.df, STATISTIC_RELATIVE);
            assert_eq!(got.reason.is_some(), case.p.is_none(), "{}", case.name);
        }
    }

    #[test]
    fn intervals_match_scipy_and_exclude_zero_exactly_when_p_is_below_the_level() {
        let cases = &reference::load().paired_t_interval;
        assert!(cases.len() >= 6);
        for case in cases {
            let got = ttest_rel(&case.x, &case.y).unwrap();
            match (got.interval(case.confidence).unwrap(), case.interval) {
                (Some([lo, hi]), Some([want_lo, want_hi])) => {
                    assert_close(&case.name, lo, want_lo, 1e-9);
                    assert_close(&case.name, hi, want_hi, 1e-9);
                    let p = got.p.unwrap();
                    assert_eq!(lo > 0.0 || hi < 0.0, p < 1.0 - case.confidence, "{}: p {p}, [{lo}, {hi}]", case.name);
                }
                (None, None) => {}
                other => panic!("{}: {other:?}", case.name),
            }
        }
    }

    #[test]
    fn exact_case_and_bad_input() {
        // Differences 1, 2, 3: mean 2, variance 1, t = 2 / sqrt(1/3), df 2.
        let got = ttest_rel(&[2.0, 4.0, 6.0], &[1.0, 2.0, 3.0]).unwrap();
        assert!((got.statistic.unwrap() - 2.0 * 3f64.sqrt()).abs() < 1e-14);
        assert_eq!((got.df, got.mean_difference), (Some(2.0), 2.0));
        // Swapping the samples flips t and keeps p.
        let swapped = ttest_rel(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]).unwrap();
        assert_eq!(swapped.statistic.map(|t| -t), got.statistic);
        assert_eq!(swapped.p, got.p);
        assert!(ttest_rel(&[1.0], &[0.0]).unwrap().p.is_none());
        assert!(ttest_rel(&[1.0, 2.0], &[0.0, 1.0]).unwrap().statistic.is_none());
        assert!(matches!(ttest_rel(&[1.0], &[1.0, 2.0]), Err(StatsError::LengthMismatch { .. })));
        assert!(matches!(ttest_rel(&[], &[]), Err(StatsError::EmptySample { .. })));
        assert!(ttest_rel(&[f64::NAN, 1.0], &[0.0, 1.0]).is_err());
    }

    #[test]
    fn pairing_removes_the_shared_site_effect() {
        // Large between-site spread, a constant-ish shift: paired sees it, unpaired not.
        let x = [0.2, 0.9, 0.4, 1.6, 0.7, 1.1];
        let shift = [0.05, 0.06, 0.04, 0.05, 0.07, 0.05];
        let y: Vec<f64> = x.iter().zip(shift).map(|(a, s)| a + s).collect();
        let paired = ttest_rel(&x, &y).unwrap().p.unwrap();
        let unpaired = ttest_ind(&x, &y, TTestKind::Student).unwrap().p.unwrap();
        assert!(paired < 1e-4 && unpaired > 0.8, "paired {paired}, unpaired {unpaired}");
    }
}
