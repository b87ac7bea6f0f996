//! One-sided Clopper-Pearson lower confidence bound of a success probability, the PS of
//! Table III, eq. (18): the PS with F(m - 1; n, PS) = CL, where F is the binomial CDF.
//! Since F(m - 1; n, p) = 1 - I_p(m, n - m + 1), PS is the (1 - CL) quantile of
//! Beta(m, n - m + 1); PS = 0 when m = 0. Beside it, the two-sided exact interval.

use super::distributions::regularized_beta;
use super::error::StatsError;
use super::memo::Memo;

/// Float noise forgiven on the thousandths before rounding up (0.427000000000001 -> 0.427).
const DISPLAY_SLACK: f64 = 1e-9;

/// Lower bound PS for `successes` of `trials` at `confidence` (e.g. 0.95).
pub fn ps_lower_bound(trials: usize, successes: usize, confidence: f64) -> Result<f64, StatsError> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(StatsError::BadConfidence(confidence));
    }
    if trials == 0 || successes > trials {
        return Err(StatsError::BadCounts { trials, successes });
    }
    if successes == 0 {
        return Ok(0.0);
    }
    // Each bisection is some fifty incomplete beta functions.
    static KNOWN: Memo<(usize, usize, u64), f64> = Memo::new();
    KNOWN.get_or((trials, successes, confidence.to_bits()), || beta_quantile(successes as f64, (trials - successes + 1) as f64, 1.0 - confidence))
}

/// Two-sided Clopper-Pearson interval for `successes` of `trials` at `confidence`, as
/// `scipy.stats.binomtest(k, n).proportion_ci(confidence, method="exact")`: with
/// a = (1 - confidence) / 2, lo is the a quantile of Beta(k, n - k + 1) (0 when k = 0)
/// and hi the 1 - a quantile of Beta(k + 1, n - k) (1 when k = n), computed as
/// 1 - (a quantile of Beta(n - k, k + 1)) so that a small hi keeps its precision.
pub fn clopper_pearson_interval(trials: usize, successes: usize, confidence: f64) -> Result<[f64; 2], StatsError> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(StatsError::BadConfidence(confidence));
    }
    if trials == 0 || successes > trials {
        return Err(StatsError::BadCounts { trials, successes });
    }
    let tail = (1.0 - confidence) / 2.0;
    let (k, failures) = (successes as f64, (trials - successes) as f64);
    let lo = if successes == 0 { 0.0 } else { beta_quantile(k, failures + 1.0, tail)? };
    let hi = if successes == trials { 1.0 } else { 1.0 - beta_quantile(failures, k + 1.0, tail)? };
    Ok([lo, hi])
}

/// The p with I_p(a, b) = target: I_p increases in p, so bisect until the bracket
/// cannot shrink in f64 and keep the closer end.
fn beta_quantile(a: f64, b: f64, target: f64) -> Result<f64, StatsError> {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..2100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if regularized_beta(a, b, mid)? < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (f_lo, f_hi) = (regularized_beta(a, b, lo)?, regularized_beta(a, b, hi)?);
    Ok(if (target - f_lo).abs() <= (f_hi - target).abs() { lo } else { hi })
}

/// PS as the paper prints it: rounded UP to 3 decimals ("0.982" for 0.98145...).
pub fn ps_display(ps: f64) -> String {
    let thousandths = (ps.clamp(0.0, 1.0) * 1000.0 - DISPLAY_SLACK).ceil().max(0.0) as u64;
    format!("{}.{:03}", thousandths / 1000, thousandths % 1000)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close};

    #[test]
    fn matches_scipy_beta_ppf() {
        for case in &reference::load().clopper_pearson {
            let name = format!("{}/{} at {}", case.successes, case.trials, case.confidence);
            let got = ps_lower_bound(case.trials, case.successes, case.confidence).unwrap();
            assert_close(&name, got, case.ps, 1e-12);
            assert_eq!(ps_display(got), case.ps_display, "{name}");
        }
    }

    #[test]
    fn two_sided_matches_scipy_binomtest() {
        for case in &reference::load().clopper_pearson_two_sided {
            let name = format!("{}/{} at {}", case.successes, case.trials, case.confidence);
            let [lo, hi] = clopper_pearson_interval(case.trials, case.successes, case.confidence).unwrap();
            assert_close(&name, lo, case.binomtest_lo, 1e-9);
            assert_close(&name, hi, case.binomtest_hi, 1e-9);
            assert_close(&name, lo, case.lo, 1e-12);
            assert_close(&name, hi, case.hi, 1e-12);
        }
    }

    #[test]
    fn two_sided_closed_forms_and_bad_input() {
        // k = n: [(a/2)^(1/n), 1]; k = 0: [0, 1 - (a/2)^(1/n)].
        let [lo, hi] = clopper_pearson_interval(20, 20, 0.9).unwrap();
        assert!((lo - 0.05f64.powf(1.0 / 20.0)).abs() < 1e-15 && hi == 1.0);
        let [lo, hi] = clopper_pearson_interval(20, 0, 0.9).unwrap();
        assert!(lo == 0.0 && (hi - (1.0 - 0.05f64.powf(1.0 / 20.0))).abs() < 1e-15);
        // The two-sided lower end at CL is the one-sided bound at (1 + CL) / 2.
        let [lo, _] = clopper_pearson_interval(160, 139, 0.9).unwrap();
        assert!((lo - ps_lower_bound(160, 139, 0.95).unwrap()).abs() < 1e-15);
        assert!(clopper_pearson_interval(0, 0, 0.95).is_err());
        assert!(clopper_pearson_interval(5, 6, 0.95).is_err());
        assert!(clopper_pearson_interval(5, 2, 0.0).is_err());
    }

    #[test]
    fn closed_forms_display_and_bad_input() {
        // m = n: PS = (1 - CL)^(1/n).
        let got = ps_lower_bound(160, 160, 0.95).unwrap();
        assert!((got - 0.05f64.powf(1.0 / 160.0)).abs() < 1e-14);
        assert_eq!(ps_display(got), "0.982");
        assert_eq!(ps_display(0.427), "0.427");
        assert_eq!(ps_display(0.4270000000001), "0.427");
        assert_eq!(ps_display(0.4271), "0.428");
        assert_eq!(ps_display(0.0), "0.000");
        assert_eq!(ps_display(1.0), "1.000");
        assert_eq!(ps_lower_bound(10, 0, 0.95).unwrap(), 0.0);
        assert!(ps_lower_bound(10, 11, 0.95).is_err());
        assert!(ps_lower_bound(0, 0, 0.95).is_err());
        assert!(ps_lower_bound(10, 5, 1.0).is_err());
        assert!(ps_lower_bound(10, 5, f64::NAN).is_err());
    }
}
