//! Holm's (1979) step-down adjustment of m p-values for multiple comparisons: with the
//! p-values sorted ascending (ties in input order), the j-th (0-based) adjusted value is
//! max over i <= j of min(1, (m - i) p_(i)). Rejecting where the adjusted p is below a
//! controls the family-wise error rate at a.

use super::error::StatsError;

/// Holm-adjusted p-values, in the order of `p`. Each input must be in [0, 1].
pub fn holm(p: &[f64]) -> Result<Vec<f64>, StatsError> {
    for (index, &value) in p.iter().enumerate() {
        if !value.is_finite() {
            return Err(StatsError::NonFinite { what: "Holm adjustment p-values".into(), index, value });
        }
        if !(0.0..=1.0).contains(&value) {
            return Err(StatsError::BadParameter {
                what: format!("Holm adjustment p-value #{index}"),
                value: value.to_string(),
                expected: "a probability in [0, 1]".into(),
            });
        }
    }
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0f64;
    for (rank, &i) in order.iter().enumerate() {
        // The running maximum keeps the adjusted values monotone in the raw ones.
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    Ok(adjusted)
}

/// The confidence level of each hypothesis's interval in Holm's step-down procedure at
/// family-wise level `alpha` (sorted as [`holm`] sorts): the j-th smallest p is tested at
/// alpha / (m − j) while every smaller one was rejected; from the first hypothesis not
/// rejected (j*) on, every remaining one at alpha / (m − j*). An interval at this level
/// from the test behind p excludes the null value exactly when the Holm-adjusted p is
/// below `alpha`: before j* every (m − i) p_(i) < alpha, after it p_(j) ≥ p_(j*) ≥
/// alpha / (m − j*). The levels are those of the tests Holm runs (not simultaneous
/// intervals in the sense of Strassburger & Bretz 2008).
pub fn holm_levels(p: &[f64], alpha: f64) -> Result<Vec<f64>, StatsError> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(StatsError::BadParameter {
            what: "Holm family-wise level".into(),
            value: alpha.to_string(),
            expected: "a number in (0, 1), e.g. 0.05".into(),
        });
    }
    let adjusted = holm(p)?;
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let first_kept = order.iter().position(|&i| adjusted[i] >= alpha).unwrap_or(m);
    let mut levels = vec![0.0; m];
    for (rank, &i) in order.iter().enumerate() {
        levels[i] = 1.0 - alpha / (m - rank.min(first_kept)) as f64;
    }
    Ok(levels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close};

    #[test]
    fn matches_the_reference_implementation() {
        for case in &reference::load().holm {
            let got = holm(&case.p).unwrap();
            assert_eq!(got.len(), case.adjusted.len(), "{}", case.name);
            for (g, w) in got.iter().zip(&case.adjusted) {
                assert_close(&case.name, *g, *w, 1e-15);
            }
        }
    }

    #[test]
    fn exact_cases_and_bad_input() {
        // Sorted 0.01, 0.02, 0.03 with m = 3: 0.03, 0.04, max(0.04, 0.03) = 0.04.
        let got = holm(&[0.03, 0.01, 0.02]).unwrap();
        let want = [0.04, 0.03, 0.04];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-16, "{got:?}");
        }
        assert_eq!(holm(&[0.6, 0.5]).unwrap(), vec![1.0, 1.0]);
        assert_eq!(holm(&[]).unwrap(), Vec::<f64>::new());
        assert_eq!(holm(&[0.2]).unwrap(), vec![0.2]);
        assert!(matches!(holm(&[0.1, 1.5]), Err(StatsError::BadParameter { .. })));
        assert!(matches!(holm(&[f64::NAN]), Err(StatsError::NonFinite { .. })));
    }

    #[test]
    fn step_down_levels() {
        // Holm at 0.05 over 0.01, 0.02, 0.03: adjusted 0.03, 0.04, 0.04, all rejected.
        let levels = holm_levels(&[0.03, 0.01, 0.02], 0.05).unwrap();
        let want = [1.0 - 0.05, 1.0 - 0.05 / 3.0, 1.0 - 0.05 / 2.0];
        for (g, w) in levels.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{levels:?}");
        }
        // 0.001 rejected at 0.05/3; 0.04 is not (2 x 0.04 >= 0.05): it and every larger
        // p stay at 0.05/2.
        let levels = holm_levels(&[0.04, 0.001, 0.5], 0.05).unwrap();
        let want = [1.0 - 0.025, 1.0 - 0.05 / 3.0, 1.0 - 0.025];
        for (g, w) in levels.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{levels:?}");
        }
        assert_eq!(holm_levels(&[0.2], 0.05).unwrap(), vec![0.95]);
        assert!(holm_levels(&[0.2], 0.0).is_err());
    }

    #[test]
    fn monotone_capped_and_never_below_the_raw_value() {
        let p: Vec<f64> = (0..40).map(|i| ((i * 37 % 41) as f64 / 41.0).powi(3)).collect();
        let adjusted = holm(&p).unwrap();
        for (i, (&pi, &ai)) in p.iter().zip(&adjusted).enumerate() {
            assert!(ai >= pi && ai <= 1.0, "#{i}");
            for (&pj, &aj) in p.iter().zip(&adjusted) {
                if pi < pj {
                    assert!(ai <= aj, "#{i}: not monotone");
                }
            }
        }
    }
}
