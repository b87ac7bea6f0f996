//! Closed-form intervals and power: Fisher's z interval of a correlation, the power of
//! the two-sided Pearson test by the same approximation (Section V), and the t interval
//! of a mean that treats every value as independent.

use super::descriptive::{check_sample, mean, sample_variance};
use super::distributions::{normal_cdf, normal_quantile, student_t_quantile};
use super::error::StatsError;

fn check_confidence(confidence: f64) -> Result<(), StatsError> {
    if confidence > 0.0 && confidence < 1.0 { Ok(()) } else { Err(StatsError::BadConfidence(confidence)) }
}

fn check_correlation(r: f64) -> Result<(), StatsError> {
    if (-1.0..=1.0).contains(&r) {
        Ok(())
    } else {
        Err(StatsError::BadParameter { what: "correlation".into(), value: r.to_string(), expected: "a number in [-1, 1]".into() })
    }
}

/// z(1 - a/2) with a = 1 - confidence.
fn two_sided_z(confidence: f64) -> Result<f64, StatsError> {
    normal_quantile(1.0 - (1.0 - confidence) / 2.0)
}

/// Fisher's z interval of a correlation r from n points:
/// tanh(atanh r -+ z(1 - a/2) / sqrt(n - 3)), a = 1 - confidence.
/// `None` when n <= 3 (atanh r has no standard error). r = +-1 gives [r, r].
pub fn fisher_z_interval(r: f64, n: usize, confidence: f64) -> Result<Option<[f64; 2]>, StatsError> {
    check_correlation(r)?;
    check_confidence(confidence)?;
    if n <= 3 {
        return Ok(None);
    }
    let half = two_sided_z(confidence)? / ((n - 3) as f64).sqrt();
    let z = r.atanh();
    Ok(Some([(z - half).tanh(), (z + half).tanh()]))
}

/// Power of the two-sided test of zero correlation at level `level`, n points, when the
/// true correlation is r, by Fisher's z approximation:
/// Φ(atanh(r) sqrt(n - 3) - z(1 - a/2)) + Φ(-atanh(r) sqrt(n - 3) - z(1 - a/2)).
/// `None` when n <= 3. At r = 0 it is the level itself.
pub fn pearson_power(r: f64, n: usize, level: f64) -> Result<Option<f64>, StatsError> {
    check_correlation(r)?;
    if !(level > 0.0 && level < 1.0) {
        return Err(StatsError::BadParameter { what: "test level".into(), value: level.to_string(), expected: "a number in (0, 1), e.g. 0.05".into() });
    }
    if n <= 3 {
        return Ok(None);
    }
    let z = normal_quantile(1.0 - level / 2.0)?;
    let shift = r.atanh() * ((n - 3) as f64).sqrt();
    if shift.is_infinite() {
        return Ok(Some(1.0));
    }
    Ok(Some(normal_cdf(shift - z) + normal_cdf(-shift - z)))
}

/// mean -+ t(1 - a/2, n - 1) s / sqrt(n), a = 1 - confidence: the interval of a mean
/// when the values are independent. `None` when n < 2 (s is undefined).
pub fn t_interval_mean(x: &[f64], confidence: f64) -> Result<Option<[f64; 2]>, StatsError> {
    check_sample("t interval of a mean", x, 1)?;
    check_confidence(confidence)?;
    let (Some(m), Some(variance)) = (mean(x), sample_variance(x)) else {
        return Ok(None);
    };
    let n = x.len() as f64;
    let half = student_t_quantile(1.0 - (1.0 - confidence) / 2.0, n - 1.0)? * variance.sqrt() / n.sqrt();
    Ok(Some([m - half, m + half]))
}

/// mean -+ t(1 - a/2, n - 1) s sqrt(1 + 1/n): where one more value from the same population
/// falls (a new site's mean error, from the sites' own). `None` when n < 2.
pub fn t_prediction_interval(x: &[f64], confidence: f64) -> Result<Option<[f64; 2]>, StatsError> {
    check_sample("t prediction interval", x, 1)?;
    check_confidence(confidence)?;
    let (Some(m), Some(variance)) = (mean(x), sample_variance(x)) else {
        return Ok(None);
    };
    let n = x.len() as f64;
    let half = student_t_quantile(1.0 - (1.0 - confidence) / 2.0, n - 1.0)? * (variance * (1.0 + 1.0 / n)).sqrt();
    Ok(Some([m - half, m + half]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close};

    const RELATIVE: f64 = 1e-9;

    #[test]
    fn fisher_z_matches_numpy_scipy() {
        for case in &reference::load().fisher_z {
            let name = format!("r = {} n = {} at {}", case.r, case.n, case.confidence);
            let [lo, hi] = fisher_z_interval(case.r, case.n, case.confidence).unwrap().unwrap();
            assert_close(&name, lo, case.lo, RELATIVE);
            assert_close(&name, hi, case.hi, RELATIVE);
            assert!(lo <= case.r && case.r <= hi, "{name}");
        }
    }

    #[test]
    fn power_matches_scipy_norm() {
        for case in &reference::load().pearson_power {
            let name = format!("r = {} n = {} level {}", case.r, case.n, case.level);
            let got = pearson_power(case.r, case.n, case.level).unwrap().unwrap();
            assert_close(&name, got, case.power, RELATIVE);
        }
    }

    #[test]
    fn t_interval_matches_scipy_t() {
        for case in &reference::load().t_interval {
            let [lo, hi] = t_interval_mean(&case.x, case.confidence).unwrap().unwrap();
            assert_close(&case.name, lo, case.lo, RELATIVE);
            assert_close(&case.name, hi, case.hi, RELATIVE);
            assert_close(&case.name, 0.5 * (lo + hi), case.mean, 1e-12);
        }
    }

    #[test]
    fn t_prediction_matches_scipy_t() {
        for case in &reference::load().t_prediction {
            let [lo, hi] = t_prediction_interval(&case.x, case.confidence).unwrap().unwrap();
            assert_close(&case.name, lo, case.lo, RELATIVE);
            assert_close(&case.name, hi, case.hi, RELATIVE);
        }
        // Wider than the mean's own interval by sqrt(n + 1).
        let x = [0.5, 0.7, 0.4, 0.9];
        let ([lo, hi], [mlo, mhi]) = (t_prediction_interval(&x, 0.95).unwrap().unwrap(), t_interval_mean(&x, 0.95).unwrap().unwrap());
        assert!(((hi - lo) / (mhi - mlo) - 5f64.sqrt()).abs() < 1e-12);
        assert_eq!(t_prediction_interval(&[0.4], 0.95).unwrap(), None);
    }

    #[test]
    fn closed_forms_and_degenerate_input() {
        // r = 0 is tested at its own level.
        assert!((pearson_power(0.0, 20, 0.05).unwrap().unwrap() - 0.05).abs() < 1e-15);
        assert_eq!(pearson_power(1.0, 7, 0.05).unwrap(), Some(1.0));
        assert_eq!(pearson_power(0.5, 3, 0.05).unwrap(), None);
        // Power grows with n at fixed r.
        let (p7, p30) = (pearson_power(-0.6, 7, 0.05).unwrap().unwrap(), pearson_power(-0.6, 30, 0.05).unwrap().unwrap());
        assert!(p7 < p30 && p30 < 1.0);
        assert_eq!(fisher_z_interval(1.0, 10, 0.95).unwrap(), Some([1.0, 1.0]));
        assert_eq!(fisher_z_interval(0.5, 3, 0.95).unwrap(), None);
        // r = 0: symmetric interval +-tanh(z / sqrt(n - 3)).
        let [lo, hi] = fisher_z_interval(0.0, 19, 0.95).unwrap().unwrap();
        assert!((lo + hi).abs() < 1e-16 && (hi - (1.959963984540054f64 / 4.0).tanh()).abs() < 1e-14);
        // n = 2, values 0 and 2: mean 1, s = sqrt(2), t(0.975, 1) = tan(0.475 pi).
        let [lo, hi] = t_interval_mean(&[0.0, 2.0], 0.95).unwrap().unwrap();
        let half = (0.475 * std::f64::consts::PI).tan();
        assert!((hi - 1.0 - half).abs() < 1e-12 * half && (1.0 - lo - half).abs() < 1e-12 * half);
        assert_eq!(t_interval_mean(&[0.4], 0.95).unwrap(), None);
        assert_eq!(t_interval_mean(&[0.5, 0.5, 0.5], 0.95).unwrap(), Some([0.5, 0.5]));
        assert!(matches!(fisher_z_interval(1.2, 10, 0.95), Err(StatsError::BadParameter { .. })));
        assert!(matches!(fisher_z_interval(f64::NAN, 10, 0.95), Err(StatsError::BadParameter { .. })));
        assert!(matches!(fisher_z_interval(0.2, 10, 1.0), Err(StatsError::BadConfidence(_))));
        assert!(matches!(pearson_power(0.2, 10, 0.0), Err(StatsError::BadParameter { .. })));
        assert!(matches!(t_interval_mean(&[], 0.95), Err(StatsError::EmptySample { .. })));
    }
}
