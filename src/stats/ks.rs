//! Two-sample Kolmogorov-Smirnov test, two-sided, with the semantics of
//! `scipy.stats.ks_2samp(method="auto")` (Table II):
//! - exact when both sizes are <= 10 000, asymptotic above;
//! - exact: the statistic is snapped to h / lcm(n1, n2); n1 == n2 uses the closed
//!   alternating series, otherwise Hodges' lattice-path "inside" recursion computing
//!   the outside probability directly (Viehmann 2021);
//! - an exact result that is not a probability falls back to the asymptotic path;
//! - asymptotic: `kstwo.sf(d, round(n1 n2 / (n1 + n2)))`.
//!
//! Ties are handled by evaluating both empirical CDFs at every pooled value.

use serde::Serialize;

use super::descriptive::check_sample;
use super::error::StatsError;
use super::kolmogorov_distribution::kstwo_sf;

/// Largest sample size for which "auto" computes the exact p-value (scipy's MAX_AUTO_N).
pub const MAX_EXACT_N: usize = 10_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KsMethod {
    Exact,
    Asymp,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KsResult {
    pub statistic: f64,
    pub p: f64,
    pub method: KsMethod,
    /// Pooled value at which the ECDF difference is largest.
    pub statistic_location: f64,
    /// +1 when the first sample's ECDF is above there, -1 when below.
    pub statistic_sign: i8,
}

/// Two-sided two-sample KS test. Errors for empty or non-finite samples.
pub fn ks_2samp(x: &[f64], y: &[f64]) -> Result<KsResult, StatsError> {
    check_sample("KS first sample", x, 1)?;
    check_sample("KS second sample", y, 1)?;
    let mut a = x.to_vec();
    let mut b = y.to_vec();
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (n1, n2) = (a.len(), b.len());

    let (mut min_diff, mut min_at) = (f64::INFINITY, 0.0);
    let (mut max_diff, mut max_at) = (f64::NEG_INFINITY, 0.0);
    for &v in a.iter().chain(b.iter()) {
        let diff = count_at_most(&a, v) as f64 / n1 as f64 - count_at_most(&b, v) as f64 / n2 as f64;
        if diff < min_diff {
            (min_diff, min_at) = (diff, v);
        }
        if diff > max_diff {
            (max_diff, max_at) = (diff, v);
        }
    }
    let min_s = (-min_diff).clamp(0.0, 1.0);
    let (d, location, sign) = if min_s > max_diff { (min_s, min_at, -1) } else { (max_diff, max_at, 1) };

    if n1.max(n2) <= MAX_EXACT_N {
        if let Some((d_exact, p)) = exact_two_sided(n1 as u64, n2 as u64, d) {
            return Ok(KsResult { statistic: d_exact, p, method: KsMethod::Exact, statistic_location: location, statistic_sign: sign });
        }
        let d_snapped = snapped(n1 as u64, n2 as u64, d).0;
        return Ok(asymptotic(n1, n2, d_snapped, location, sign));
    }
    Ok(asymptotic(n1, n2, d, location, sign))
}

/// Number of values <= v in a sorted slice (numpy's searchsorted side="right").
fn count_at_most(sorted: &[f64], v: f64) -> usize {
    sorted.partition_point(|&s| s <= v)
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The statistic as an integer h on the lattice of step 1/lcm, and h / lcm.
fn snapped(n1: u64, n2: u64, d: f64) -> (f64, u64) {
    let lcm = (n1 / gcd(n1, n2)) * n2;
    let h = (d * lcm as f64).round_ties_even().max(0.0) as u64;
    (h as f64 / lcm as f64, h)
}

fn exact_two_sided(n1: u64, n2: u64, d: f64) -> Option<(f64, f64)> {
    let (d_snapped, h) = snapped(n1, n2, d);
    if h == 0 {
        return Some((d_snapped, 1.0));
    }
    let p = if n1 == n2 { prob_outside_square(n1, h) } else { outer_prob_inside_method(n1, n2, gcd(n1, n2), h) };
    (p.is_finite() && (0.0..=1.0).contains(&p)).then_some((d_snapped, p))
}

/// P(D_{n,n} >= h/n) = 2 sum_k (-1)^k binom(2n, n-kh)/binom(2n, n), in Horner form.
fn prob_outside_square(n: u64, h: u64) -> f64 {
    let mut total = 0.0;
    let mut k = (n / h) as i64;
    let (n, h) = (n as i64, h as i64);
    while k >= 0 {
        let mut p1 = 1.0;
        for j in 0..h {
            p1 = (n - k * h - j) as f64 * p1 / (n + k * h + j + 1) as f64;
        }
        total = p1 * (1.0 - total);
        k -= 1;
    }
    2.0 * total
}

/// Share of lattice paths (0,0)->(m,n) that leave the band |x/m - y/n| < h/lcm, by
/// Hodges' inside method carried as 1 - proportion column by column.
fn outer_prob_inside_method(m: u64, n: u64, g: u64, h: u64) -> f64 {
    let (m, n) = if m < n { (n, m) } else { (m, n) };
    let (m, n, g, h) = (m as i64, n as i64, g as i64, h as i64);
    let (mg, ng) = (m / g, n / g);
    let ceil_div = |a: i64, b: i64| -(-a).div_euclid(b);
    let mut minj: i64 = 0;
    let mut maxj: i64 = ceil_div(h, mg).min(n + 1);
    let mut curlen = maxj - minj;
    let len_a = (2 * maxj + 2).min(n + 1).max(1) as usize;
    let mut a = vec![1.0f64; len_a];
    for slot in a.iter_mut().take(maxj.max(0) as usize) {
        *slot = 0.0;
    }
    for i in 1..=m {
        let (last_minj, last_len) = (minj, curlen);
        minj = ((ng * i - h).div_euclid(mg) + 1).max(0).min(n);
        maxj = ceil_div(ng * i + h, mg).min(n + 1);
        if maxj <= minj {
            return 1.0;
        }
        let mut val = if minj == 0 { 0.0 } else { 1.0 };
        for jj in 0..(maxj - minj) {
            let j = jj + minj;
            let previous = a.get((jj + minj - last_minj) as usize).copied().unwrap_or(1.0);
            val = (previous * i as f64 + val * j as f64) / (i + j) as f64;
            if let Some(slot) = a.get_mut(jj as usize) {
                *slot = val;
            }
        }
        curlen = maxj - minj;
        if last_len > curlen {
            let start = curlen as usize;
            let end = (last_len as usize).min(len_a);
            for slot in a.iter_mut().take(end).skip(start) {
                *slot = 1.0;
            }
        }
    }
    a.get((maxj - minj - 1) as usize).copied().unwrap_or(f64::NAN)
}

fn asymptotic(n1: usize, n2: usize, d: f64, location: f64, sign: i8) -> KsResult {
    let (big, small) = if n1 >= n2 { (n1 as f64, n2 as f64) } else { (n2 as f64, n1 as f64) };
    let en = (big * small / (big + small)).round_ties_even() as u64;
    let p = kstwo_sf(d, en).clamp(0.0, 1.0);
    KsResult { statistic: d, p, method: KsMethod::Asymp, statistic_location: location, statistic_sign: sign }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_close, assert_p_close};

    #[test]
    fn matches_scipy_ks_2samp_auto() {
        for case in &reference::load().ks_2samp {
            let (x, y) = case.samples();
            let got = ks_2samp(&x, &y).unwrap();
            assert_close(&case.name, got.statistic, case.statistic, STATISTIC_RELATIVE);
            assert_p_close(&case.name, got.p, case.p);
            let method = match got.method {
                KsMethod::Exact => "exact",
                KsMethod::Asymp => "asymp",
            };
            assert_eq!(method, case.method, "{}", case.name);
        }
    }

    #[test]
    fn exact_small_cases() {
        // Disjoint samples of 2 and 2: D = 1, P = 2 / C(4, 2) = 1/3.
        let got = ks_2samp(&[0.0, 1.0], &[5.0, 6.0]).unwrap();
        assert_eq!(got.statistic, 1.0);
        assert!((got.p - 1.0 / 3.0).abs() < 1e-15);
        // Disjoint samples of 1 and 3: P = 2 / C(4, 1) = 1/2.
        let got = ks_2samp(&[10.0], &[0.0, 1.0, 2.0]).unwrap();
        assert!((got.p - 0.5).abs() < 1e-15);
        assert_eq!(got.statistic_sign, -1);
        // Identical samples: D = 0, p = 1.
        let got = ks_2samp(&[0.2, 0.1], &[0.1, 0.2]).unwrap();
        assert_eq!((got.statistic, got.p), (0.0, 1.0));
        assert!(ks_2samp(&[], &[1.0]).is_err());
        assert!(ks_2samp(&[f64::NAN], &[1.0]).is_err());
    }
}
