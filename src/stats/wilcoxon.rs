//! Wilcoxon signed-rank test of paired samples, two-sided, with the semantics of
//! `scipy.stats.wilcoxon(x, y)` at its defaults in scipy 1.17.1 (`zero_method="wilcox"`,
//! `correction=False`, `method="auto"`, read from `scipy/stats/_wilcoxon.py`):
//!
//! - d = x - y; zero differences are dropped before ranking; the |d| left get average
//!   ranks; r+ and r- are the rank sums of the positive and negative d; the statistic
//!   reported is min(r+, r-).
//! - n (the number of pairs, zeros included) > 50: normal approximation.
//! - otherwise, no ties among |d| and no zero: the exact null distribution of r+.
//! - otherwise n <= 13: scipy's exact permutation test over all 2^n sign flips (its
//!   9999 default resamples exceed 2^13), i.e. the exact conditional distribution of r+
//!   given the tied ranks; zeros flip to themselves and cancel from the p-value.
//! - otherwise: normal approximation with the tie correction, no continuity correction.
//!
//! Exact p-values are 2 min(P(R+ <= r+), P(R+ >= r+)), capped at 1, from subset-sum
//! counts of the (doubled, hence integral) ranks by dynamic programming.

use serde::Serialize;

use super::distributions::normal_sf;
use super::error::StatsError;

/// Largest n scipy's `method="auto"` treats exactly.
const EXACT_MAX_N: usize = 50;
/// Largest n whose 2^n sign flips scipy's default permutation test enumerates.
const PERMUTATION_MAX_N: usize = 13;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WilcoxonMethod {
    /// Exact null distribution of r+ (no ties, no zeros, n <= 50).
    Exact,
    /// Exact distribution of r+ over all sign flips of the tied ranks (n <= 13).
    Permutation,
    /// Normal approximation of r+ with the tie correction.
    Asymptotic,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WilcoxonResult {
    /// Pairs, zeros included.
    pub n: usize,
    /// Pairs with x = y, left out of the ranking.
    pub n_zero: usize,
    pub method: WilcoxonMethod,
    /// min(r+, r-), as scipy reports it for the two-sided test.
    pub statistic: f64,
    /// The rank sums of the positive and the negative differences: which side the test
    /// leans to (r+ > r-: x tends to exceed y).
    pub r_plus: f64,
    pub r_minus: f64,
    /// `None` (with `reason`) when every difference is 0 and n > 13: the normal
    /// approximation is 0/0 (scipy: nan). With n <= 13 scipy's permutation path gives 1.
    pub p: Option<f64>,
    /// (r+ - mean) / sd of the normal approximation; `None` on the exact paths.
    pub z: Option<f64>,
    pub reason: Option<String>,
}

/// Wilcoxon signed-rank test of `x` against `y` (same length, finite, non-empty).
pub fn wilcoxon(x: &[f64], y: &[f64]) -> Result<WilcoxonResult, StatsError> {
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch { what: "Wilcoxon signed-rank test".into(), x_len: x.len(), y_len: y.len() });
    }
    super::descriptive::check_sample("Wilcoxon signed-rank test first sample", x, 1)?;
    super::descriptive::check_sample("Wilcoxon signed-rank test second sample", y, 1)?;
    let n = x.len();
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).filter(|&v| v != 0.0).collect();
    let n_zero = n - d.len();
    let ranked = SignedRanks::of(&d);
    let method = if n > EXACT_MAX_N {
        WilcoxonMethod::Asymptotic
    } else if !ranked.has_ties && n_zero == 0 {
        WilcoxonMethod::Exact
    } else if n <= PERMUTATION_MAX_N {
        WilcoxonMethod::Permutation
    } else {
        WilcoxonMethod::Asymptotic
    };
    let r_plus = ranked.doubled_plus as f64 / 2.0;
    let r_minus = ranked.doubled_minus as f64 / 2.0;
    let statistic = r_plus.min(r_minus);
    let mut result = WilcoxonResult { n, n_zero, method, statistic, r_plus, r_minus, p: None, z: None, reason: None };
    match method {
        WilcoxonMethod::Exact | WilcoxonMethod::Permutation => {
            result.p = Some(ranked.exact_two_sided_p());
        }
        WilcoxonMethod::Asymptotic => {
            // scipy's expressions, in its order: mean m(m+1)/4, variance
            // (m(m+1)(2m+1) - sum(t^3 - t)/2) / 24 over tie groups of size t.
            let m = d.len() as f64;
            let mean = m * (m + 1.0) * 0.25;
            let se = ((m * (m + 1.0) * (2.0 * m + 1.0) - ranked.tie_correction / 2.0) / 24.0).sqrt();
            if se > 0.0 {
                let z = (r_plus - mean) / se;
                result.z = Some(z);
                result.p = Some(2.0 * normal_sf(z.abs()));
            } else {
                result.reason = Some("every difference is 0: the normal approximation is 0/0".into());
            }
        }
    }
    Ok(result)
}

/// Average ranks of |d| (d without zeros), doubled so that half ranks are integers.
struct SignedRanks {
    doubled: Vec<u64>,
    doubled_plus: u64,
    doubled_minus: u64,
    has_ties: bool,
    /// sum of t^3 - t over the tie groups.
    tie_correction: f64,
}

impl SignedRanks {
    fn of(d: &[f64]) -> Self {
        let mut order: Vec<usize> = (0..d.len()).collect();
        order.sort_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()));
        let mut doubled = vec![0u64; d.len()];
        let (mut doubled_plus, mut doubled_minus, mut has_ties, mut tie_correction) = (0u64, 0u64, false, 0.0);
        let mut start = 0;
        while start < order.len() {
            let value = d[order[start]].abs();
            let end = start + order[start..].iter().take_while(|&&i| d[i].abs() == value).count();
            let size = (end - start) as u64;
            // Positions start..end (0-based) share the rank (start + 1 + end) / 2.
            let rank2 = start as u64 + end as u64 + 1;
            for &i in &order[start..end] {
                doubled[i] = rank2;
                if d[i] > 0.0 {
                    doubled_plus += rank2;
                } else {
                    doubled_minus += rank2;
                }
            }
            if size > 1 {
                has_ties = true;
                let t = size as f64;
                tie_correction += t * t * t - t;
            }
            start = end;
        }
        SignedRanks { doubled, doubled_plus, doubled_minus, has_ties, tie_correction }
    }

    /// 2 min(P(R+ <= r+), P(R+ >= r+)) under independent fair signs, capped at 1.
    /// Counts stay below 2^50 (n <= 50), so they and the p-value are exact in f64.
    fn exact_two_sided_p(&self) -> f64 {
        let total: u64 = self.doubled.iter().sum();
        let mut counts = vec![0u64; total as usize + 1];
        counts[0] = 1;
        let mut reach = 0usize;
        for &r in &self.doubled {
            let r = r as usize;
            for s in (0..=reach).rev() {
                counts[s + r] += counts[s];
            }
            reach += r;
        }
        let observed = self.doubled_plus as usize;
        let at_most: u64 = counts[..=observed].iter().sum();
        let at_least: u64 = counts[observed..].iter().sum();
        let flips = (self.doubled.len() as f64).exp2();
        (2.0 * at_most.min(at_least) as f64 / flips).min(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close, assert_opt_p_close};

    #[test]
    fn matches_scipy_wilcoxon() {
        for case in &reference::load().wilcoxon {
            let got = wilcoxon(&case.x, &case.y).unwrap();
            let method = serde_json::to_value(got.method).unwrap();
            assert_eq!(method.as_str(), Some(case.method.as_str()), "{}", case.name);
            assert_close(&case.name, got.statistic, case.statistic, 1e-12);
            assert_opt_p_close(&case.name, got.p, case.p);
        }
    }

    #[test]
    fn exact_small_cases() {
        // n = 5, all positive: r+ = 15 is the single most extreme of 32 sign patterns.
        let got = wilcoxon(&[1.0, 2.0, 3.0, 4.0, 5.0], &[0.0; 5]).unwrap();
        assert_eq!((got.method, got.statistic, got.p), (WilcoxonMethod::Exact, 0.0, Some(2.0 / 32.0)));
        // n = 3, d = 1, -2, 3: r+ = 4, r- = 2. Subset sums of {1,2,3}: 0,1,2,3,3,4,5,6,
        // P(R+ >= 4) = 3/8, so p = 6/8.
        let got = wilcoxon(&[1.0, -2.0, 3.0], &[0.0; 3]).unwrap();
        assert_eq!((got.statistic, got.p), (2.0, Some(0.75)));
        // Which side it leans to: r+ = 4 of 6.
        assert_eq!((got.r_plus, got.r_minus), (4.0, 2.0));
        // Ties: |d| = 1, 1, 2 get ranks 1.5, 1.5, 3; d = +1, +1, -2: r+ = 3, r- = 3.
        let got = wilcoxon(&[1.0, 1.0, -2.0], &[0.0; 3]).unwrap();
        assert_eq!((got.method, got.statistic, got.p), (WilcoxonMethod::Permutation, 3.0, Some(1.0)));
        // A zero is dropped from the ranking: same r+ and p as without it.
        let with_zero = wilcoxon(&[1.0, 2.0, 3.0, 0.5], &[0.0, 0.0, 0.0, 0.5]).unwrap();
        let without = wilcoxon(&[1.0, 2.0, 3.0], &[0.0; 3]).unwrap();
        assert_eq!((with_zero.method, with_zero.n_zero), (WilcoxonMethod::Permutation, 1));
        assert_eq!((with_zero.statistic, with_zero.p), (without.statistic, without.p));
    }

    #[test]
    fn symmetric_in_the_samples_and_degenerate_input() {
        let x = [0.3, 1.2, 0.8, 0.45, 1.9, 0.05, 0.6];
        let y = [0.5, 0.7, 0.2, 0.4, 1.0, 0.3, 0.9];
        let (a, b) = (wilcoxon(&x, &y).unwrap(), wilcoxon(&y, &x).unwrap());
        assert_eq!((a.statistic, a.p), (b.statistic, b.p));
        let same = wilcoxon(&x, &x).unwrap();
        assert_eq!((same.statistic, same.p), (0.0, Some(1.0)));
        let long: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let same = wilcoxon(&long, &long).unwrap();
        assert!(same.p.is_none() && same.reason.is_some());
        assert!(matches!(wilcoxon(&[1.0], &[]), Err(StatsError::LengthMismatch { .. })));
        assert!(matches!(wilcoxon(&[], &[]), Err(StatsError::EmptySample { .. })));
        assert!(wilcoxon(&[1.0, f64::INFINITY], &[0.0, 0.0]).is_err());
    }

    #[test]
    fn exact_distribution_is_symmetric_and_sums_to_one() {
        // p = 1 at the centre of the distribution for every n <= 50 with n(n+1)/4 whole.
        for n in [3usize, 4, 7, 8, 11, 12, 15, 16, 19, 20, 23, 24, 48] {
            let total = n * (n + 1) / 2;
            // Pick signs so that r+ = total / 2 (greedy from the largest rank).
            let mut want = total / 2;
            let d: Vec<f64> = (1..=n)
                .rev()
                .map(|r| {
                    if r <= want {
                        want -= r;
                        r as f64
                    } else {
                        -(r as f64)
                    }
                })
                .collect();
            let got = wilcoxon(&d, &vec![0.0; n]).unwrap();
            assert_eq!((got.method, got.statistic, got.p), (WilcoxonMethod::Exact, (total / 2) as f64, Some(1.0)), "n = {n}");
        }
    }
}
