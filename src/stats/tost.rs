//! Equivalence of paired samples by two one-sided t-tests (Schuirmann's TOST) on the
//! differences d_i = x_i − y_i: H0 "mean ≤ −δ" against "mean > −δ", and H0 "mean ≥ δ"
//! against "mean < δ", each a one-sample t-test with n − 1 degrees of freedom. The
//! equivalence p is the larger of the two one-sided p's: below a, the mean difference is
//! shown to lie within ±δ. scipy has no TOST; the fixture script builds it from
//! `scipy.stats.t`'s one-sided tails.

use serde::Serialize;

use super::descriptive::{check_sample, mean, sample_variance};
use super::distributions::student_t_two_sided;
use super::error::StatsError;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TostResult {
    pub n: usize,
    pub mean_difference: f64,
    /// (mean + δ) / se and its p, P(T ≥ t).
    pub t_lower: Option<f64>,
    pub p_lower: Option<f64>,
    /// (mean − δ) / se and its p, P(T ≤ t).
    pub t_upper: Option<f64>,
    pub p_upper: Option<f64>,
    pub df: Option<f64>,
    /// max(p_lower, p_upper); `None` (with `reason`) for fewer than two differences or
    /// differences without spread (no standard error, as in the paired t-test).
    pub p: Option<f64>,
    pub reason: Option<String>,
}

/// P(T ≥ t) for Student's t with `df` degrees of freedom, from the two-sided tail so
/// that small upper tails keep their precision.
fn upper_tail(t: f64, df: f64) -> Result<f64, StatsError> {
    let two = student_t_two_sided(t, df)?;
    Ok(if t >= 0.0 { two / 2.0 } else { 1.0 - two / 2.0 })
}

/// TOST of the paired differences `d` at the margin ±`delta` (delta > 0, finite).
pub fn tost_paired(d: &[f64], delta: f64) -> Result<TostResult, StatsError> {
    check_sample("equivalence test of paired differences", d, 1)?;
    if !(delta.is_finite() && delta > 0.0) {
        return Err(StatsError::BadParameter { what: "equivalence margin".into(), value: delta.to_string(), expected: "a positive finite number".into() });
    }
    let n = d.len();
    let mean_difference = mean(d).unwrap_or_default();
    let undefined =
        |reason: String| TostResult { n, mean_difference, t_lower: None, p_lower: None, t_upper: None, p_upper: None, df: None, p: None, reason: Some(reason) };
    let Some(variance) = sample_variance(d) else {
        return Ok(undefined("one difference: its standard error needs n >= 2".into()));
    };
    if variance == 0.0 {
        return Ok(undefined(format!("every difference is {mean_difference}: the standard error is 0")));
    }
    let se = (variance / n as f64).sqrt();
    let df = (n - 1) as f64;
    let t_lower = (mean_difference + delta) / se;
    let t_upper = (mean_difference - delta) / se;
    let p_lower = upper_tail(t_lower, df)?;
    let p_upper = upper_tail(-t_upper, df)?;
    Ok(TostResult {
        n,
        mean_difference,
        t_lower: Some(t_lower),
        p_lower: Some(p_lower),
        t_upper: Some(t_upper),
        p_upper: Some(p_upper),
        df: Some(df),
        p: Some(p_lower.max(p_upper)),
        reason: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_opt_close, assert_opt_p_close};

    #[test]
    fn matches_the_reference_script() {
        let cases = &reference::load().tost_paired;
        assert!(cases.len() >= 5);
        for case in cases {
            let got = tost_paired(&case.d, case.delta).unwrap();
            assert_opt_close(&case.name, got.t_lower, case.t_lower, STATISTIC_RELATIVE);
            assert_opt_close(&case.name, got.t_upper, case.t_upper, STATISTIC_RELATIVE);
            assert_opt_p_close(&case.name, got.p_lower, case.p_lower);
            assert_opt_p_close(&case.name, got.p_upper, case.p_upper);
            assert_opt_p_close(&case.name, got.p, case.p);
        }
    }

    #[test]
    fn a_tight_small_difference_is_equivalent_and_a_large_one_is_not() {
        let tight = [0.01, -0.02, 0.015, 0.0, -0.005, 0.01, 0.02, -0.01];
        assert!(tost_paired(&tight, 0.05).unwrap().p.unwrap() < 0.001);
        let large = [0.3, 0.25, 0.4, 0.35, 0.28];
        assert!(tost_paired(&large, 0.05).unwrap().p.unwrap() > 0.99);
        // Symmetric in the sign of the differences.
        let negated: Vec<f64> = tight.iter().map(|x| -x).collect();
        assert_eq!(tost_paired(&negated, 0.05).unwrap().p, tost_paired(&tight, 0.05).unwrap().p);
    }

    #[test]
    fn undefined_cases_and_bad_input() {
        assert!(tost_paired(&[0.01], 0.05).unwrap().p.is_none());
        assert!(tost_paired(&[0.01, 0.01, 0.01], 0.05).unwrap().reason.is_some());
        assert!(tost_paired(&[], 0.05).is_err());
        assert!(tost_paired(&[0.1, f64::INFINITY], 0.05).is_err());
        assert!(tost_paired(&[0.1, 0.2], 0.0).is_err());
        assert!(tost_paired(&[0.1, 0.2], f64::NAN).is_err());
    }
}
