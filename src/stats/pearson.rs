//! Pearson's correlation coefficient with a two-sided p from Student's t with n - 2
//! degrees of freedom (`scipy.stats.pearsonr`); Table I and Section V.

use serde::Serialize;

use super::descriptive::{check_sample, mean};
use super::distributions::pearson_two_sided;
use super::error::StatsError;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PearsonResult {
    pub n: usize,
    /// `None` when x or y is constant (the coefficient is 0/0).
    pub r: Option<f64>,
    /// `None` when r is undefined, or when n = 2 (no degrees of freedom: r is +-1 by
    /// construction and carries no evidence; scipy prints p = 1 by convention).
    pub p: Option<f64>,
    pub reason: Option<String>,
}

/// Pearson r and its two-sided p. Errors for unequal lengths, n < 2 or non-finite values.
pub fn pearson(x: &[f64], y: &[f64]) -> Result<PearsonResult, StatsError> {
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch { what: "Pearson correlation".into(), x_len: x.len(), y_len: y.len() });
    }
    check_sample("Pearson correlation x", x, 2)?;
    check_sample("Pearson correlation y", y, 2)?;
    let n = x.len();
    let undefined = |reason: &str| PearsonResult { n, r: None, p: None, reason: Some(reason.to_string()) };
    if x.iter().all(|&v| v == x[0]) {
        return Ok(undefined("x is constant: the correlation is undefined"));
    }
    if y.iter().all(|&v| v == y[0]) {
        return Ok(undefined("y is constant: the correlation is undefined"));
    }
    let (Some(mx), Some(my)) = (mean(x), mean(y)) else {
        return Ok(undefined("empty sample"));
    };
    let xm: Vec<f64> = x.iter().map(|&v| v - mx).collect();
    let ym: Vec<f64> = y.iter().map(|&v| v - my).collect();
    let nx = scaled_norm(&xm);
    let ny = scaled_norm(&ym);
    let r = xm.iter().zip(&ym).map(|(a, b)| (a / nx) * (b / ny)).sum::<f64>().clamp(-1.0, 1.0);
    if n == 2 {
        return Ok(PearsonResult { n, r: Some(r.round()), p: None, reason: Some("n = 2: no degrees of freedom for a p-value".to_string()) });
    }
    Ok(PearsonResult { n, r: Some(r), p: Some(pearson_two_sided(r, n)?), reason: None })
}

/// Euclidean norm scaled by the largest magnitude, so that squares cannot overflow.
fn scaled_norm(v: &[f64]) -> f64 {
    let largest = v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    largest * v.iter().map(|a| (a / largest) * (a / largest)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_opt_close, assert_opt_p_close};

    #[test]
    fn matches_scipy_pearsonr() {
        for case in &reference::load().pearson {
            let got = pearson(&case.x, &case.y).unwrap();
            assert_opt_close(&case.name, got.r, case.r, STATISTIC_RELATIVE);
            assert_opt_p_close(&case.name, got.p, case.p);
            assert_eq!(got.reason.is_some(), case.p.is_none(), "{}", case.name);
        }
    }

    #[test]
    fn exact_cases_and_bad_input() {
        // y = 2x + 1 exactly: r = 1, p = 0.
        let got = pearson(&[1.0, 2.0, 3.0, 5.0], &[3.0, 5.0, 7.0, 11.0]).unwrap();
        assert_eq!((got.r, got.p), (Some(1.0), Some(0.0)));
        // Symmetric V shape: r = 0 exactly, and with n = 4 p = 1 - |r| = 1.
        let got = pearson(&[-1.0, 1.0, -2.0, 2.0], &[1.0, 1.0, 2.0, 2.0]).unwrap();
        assert!(got.r.unwrap().abs() < 1e-15 && (got.p.unwrap() - 1.0).abs() < 1e-12);
        assert!(matches!(pearson(&[1.0], &[1.0, 2.0]), Err(StatsError::LengthMismatch { .. })));
        assert!(matches!(pearson(&[1.0], &[1.0]), Err(StatsError::EmptySample { .. })));
        assert!(pearson(&[1.0, f64::INFINITY, 2.0], &[1.0, 2.0, 3.0]).is_err());
    }
}
