//! Two-sample t-tests, two-sided: Student's with pooled variance and Welch's with
//! Welch-Satterthwaite degrees of freedom (`scipy.stats.ttest_ind(equal_var=...)`);
//! the mean star of Table II.

use serde::Serialize;

use super::descriptive::{check_sample, mean, sample_variance};
use super::distributions::student_t_two_sided;
use super::error::StatsError;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TTestKind {
    Student,
    Welch,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TTestResult {
    pub kind: TTestKind,
    /// `None` when both samples have zero variance (the standard error is 0), or when
    /// a sample has fewer than 2 values (its variance is undefined).
    pub statistic: Option<f64>,
    pub p: Option<f64>,
    pub df: Option<f64>,
    pub reason: Option<String>,
}

/// t-test of equal means of `x` and `y`.
pub fn ttest_ind(x: &[f64], y: &[f64], kind: TTestKind) -> Result<TTestResult, StatsError> {
    check_sample("t-test first sample", x, 1)?;
    check_sample("t-test second sample", y, 1)?;
    let undefined = |reason: &str| TTestResult { kind, statistic: None, p: None, df: None, reason: Some(reason.to_string()) };
    let (Some(v1), Some(v2)) = (sample_variance(x), sample_variance(y)) else {
        return Ok(undefined("a sample has one value: its variance needs n >= 2"));
    };
    let (m1, m2) = (mean(x).unwrap_or_default(), mean(y).unwrap_or_default());
    let (n1, n2) = (x.len() as f64, y.len() as f64);
    let (df, standard_error) = match kind {
        TTestKind::Student => {
            let df = n1 + n2 - 2.0;
            let pooled = ((n1 - 1.0) * v1 + (n2 - 1.0) * v2) / df;
            (df, (pooled * (1.0 / n1 + 1.0 / n2)).sqrt())
        }
        TTestKind::Welch => {
            let (a, b) = (v1 / n1, v2 / n2);
            let df = (a + b) * (a + b) / (a * a / (n1 - 1.0) + b * b / (n2 - 1.0));
            (df, (a + b).sqrt())
        }
    };
    if standard_error == 0.0 {
        return Ok(undefined("both samples have zero variance: the standard error is 0"));
    }
    let t = (m1 - m2) / standard_error;
    Ok(TTestResult { kind, statistic: Some(t), p: Some(student_t_two_sided(t, df)?), df: Some(df), reason: None })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_opt_close, assert_opt_p_close};

    #[test]
    fn matches_scipy_ttest_ind() {
        for case in &reference::load().ttest {
            let kind = if case.equal_var { TTestKind::Student } else { TTestKind::Welch };
            let got = ttest_ind(&case.x, &case.y, kind).unwrap();
            let name = format!("{} ({kind:?})", case.name);
            assert_opt_close(&name, got.statistic, case.statistic, STATISTIC_RELATIVE);
            assert_opt_p_close(&name, got.p, case.p);
            assert_opt_close(&name, got.df, case.df, STATISTIC_RELATIVE);
        }
    }

    #[test]
    fn exact_case_and_degenerate_input() {
        // Means 2 and 5, both variances 1, n = 3: Student t = -3 / sqrt(2/3), df 4.
        let got = ttest_ind(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], TTestKind::Student).unwrap();
        assert!((got.statistic.unwrap() + 3.0 / (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(got.df, Some(4.0));
        let welch = ttest_ind(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], TTestKind::Welch).unwrap();
        assert_eq!(welch.statistic, got.statistic);
        assert!(ttest_ind(&[1.0], &[2.0, 3.0], TTestKind::Welch).unwrap().p.is_none());
        assert!(ttest_ind(&[], &[2.0, 3.0], TTestKind::Welch).is_err());
    }
}
