//! One-sided Clopper-Pearson lower confidence bound of a success probability, the PS of
//! Table III, eq. (18): the PS with F(m - 1; n, PS) = CL, where F is the binomial CDF.
//! Since F(m - 1; n, p) = 1 - I_p(m, n - m + 1), PS is the (1 - CL) quantile of
//! Beta(m, n - m + 1); PS = 0 when m = 0.

use super::distributions::regularized_beta;
use super::error::StatsError;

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
    let (a, b) = (successes as f64, (trials - successes + 1) as f64);
    let target = 1.0 - confidence;
    // I_p(a, b) increases in p: bisect until the bracket cannot shrink in f64.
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
