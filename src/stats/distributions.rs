//! Tail probabilities of the reference distributions, written as regularized
//! incomplete beta functions so that small p-values keep their relative precision
//! (no `1 - cdf` cancellation).

use statrs::function::beta::checked_beta_reg;
use statrs::function::erf::erfc_inv;
use statrs::function::gamma::ln_gamma;

use super::erf::{erf, erfc};
use super::error::StatsError;
use super::memo::Memo;

fn beta_reg(what: &str, a: f64, b: f64, x: f64) -> Result<f64, StatsError> {
    checked_beta_reg(a, b, x.clamp(0.0, 1.0)).map_err(|e| StatsError::Numerical { what: what.to_string(), detail: e.to_string() })
}

/// Two-sided p of Student's t: P(|T| >= |t|) = I_{df/(df+t^2)}(df/2, 1/2).
pub fn student_t_two_sided(t: f64, df: f64) -> Result<f64, StatsError> {
    if t.is_infinite() {
        return Ok(0.0);
    }
    let x = df / (df + t * t);
    beta_reg("Student t tail", df / 2.0, 0.5, x)
}

/// Upper tail of Fisher's F: P(F >= f) = I_{d2/(d2+d1 f)}(d2/2, d1/2).
pub fn fisher_f_sf(f: f64, d1: f64, d2: f64) -> Result<f64, StatsError> {
    if f <= 0.0 {
        return Ok(1.0);
    }
    if f.is_infinite() {
        return Ok(0.0);
    }
    let x = d2 / (d2 + d1 * f);
    beta_reg("F tail", d2 / 2.0, d1 / 2.0, x)
}

/// Two-sided p of Pearson's r under the null, as scipy's beta(n/2-1, n/2-1) on [-1, 1]:
/// 2 * I_{(1-|r|)/2}(a, a) with a = n/2 - 1.
pub fn pearson_two_sided(r: f64, n: usize) -> Result<f64, StatsError> {
    let a = n as f64 / 2.0 - 1.0;
    let x = (1.0 - r.abs()) / 2.0;
    if x <= 0.0 {
        return Ok(0.0);
    }
    Ok((2.0 * beta_reg("Pearson r tail", a, a, x)?).min(1.0))
}

/// Regularized incomplete beta I_x(a, b), exposed for the Clopper-Pearson bound.
pub fn regularized_beta(a: f64, b: f64, x: f64) -> Result<f64, StatsError> {
    beta_reg("incomplete beta", a, b, x)
}

/// Standard normal CDF Φ(x), as scipy's `ndtr`: erf near 0, erfc in the tails so that
/// Φ(-8) keeps its relative precision.
pub fn normal_cdf(x: f64) -> f64 {
    let z = x * std::f64::consts::FRAC_1_SQRT_2;
    if z.abs() < std::f64::consts::FRAC_1_SQRT_2 {
        0.5 + 0.5 * erf(z)
    } else if z > 0.0 {
        1.0 - 0.5 * erfc(z)
    } else {
        0.5 * erfc(-z)
    }
}

/// Standard normal survival function 1 - Φ(x) = Φ(-x).
pub fn normal_sf(x: f64) -> f64 {
    normal_cdf(-x)
}

fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal quantile Φ⁻¹(p) for p in (0, 1): the erfc inverse as a start, then
/// Newton steps on the lower tail (1 - p is exact for p >= 1/2, so the upper half is
/// the mirror image).
pub fn normal_quantile(p: f64) -> Result<f64, StatsError> {
    if !(p > 0.0 && p < 1.0) {
        return Err(bad_probability("normal quantile", p));
    }
    if p > 0.5 {
        return Ok(-normal_quantile(1.0 - p)?);
    }
    let mut x = -std::f64::consts::SQRT_2 * erfc_inv(2.0 * p);
    for _ in 0..8 {
        let step = (normal_cdf(x) - p) / normal_pdf(x);
        if !step.is_finite() {
            break;
        }
        x -= step;
        if step.abs() <= 4.0 * f64::EPSILON * x.abs() {
            break;
        }
    }
    Ok(x)
}

fn student_t_pdf(t: f64, df: f64) -> f64 {
    let log_norm = ln_gamma((df + 1.0) / 2.0) - ln_gamma(df / 2.0) - 0.5 * (df * std::f64::consts::PI).ln();
    (log_norm - (df + 1.0) / 2.0 * (t * t / df).ln_1p()).exp()
}

/// Student's t quantile for p in (0, 1) and df > 0 (`scipy.stats.t.ppf`).
///
/// Solves P(T > t) = q (q = min(p, 1 - p) <= 1/2) by Newton steps on the upper tail,
/// kept inside a bracket that bisection shrinks whenever a step would leave it.
pub fn student_t_quantile(p: f64, df: f64) -> Result<f64, StatsError> {
    if !(p > 0.0 && p < 1.0) {
        return Err(bad_probability("Student t quantile", p));
    }
    if !(df > 0.0 && df.is_finite()) {
        return Err(StatsError::BadParameter { what: "Student t degrees of freedom".into(), value: df.to_string(), expected: "a finite number > 0".into() });
    }
    if p == 0.5 {
        return Ok(0.0);
    }
    // Each root is some ten incomplete beta functions.
    static KNOWN: Memo<(u64, u64), f64> = Memo::new();
    KNOWN.get_or((p.to_bits(), df.to_bits()), || student_t_root(p, df))
}

/// The root of `student_t_quantile` for p ≠ 0.5.
fn student_t_root(p: f64, df: f64) -> Result<f64, StatsError> {
    let q = if p > 0.5 { 1.0 - p } else { p };
    let upper_tail = |t: f64| student_t_two_sided(t, df).map(|two| 0.5 * two);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while upper_tail(hi)? > q {
        lo = hi;
        hi *= 2.0;
        if hi.is_infinite() {
            return Err(StatsError::Numerical { what: "Student t quantile".into(), detail: format!("no bracket for p = {p}") });
        }
    }
    let mut t = normal_quantile(1.0 - q)?.clamp(lo, hi);
    for _ in 0..200 {
        let f = upper_tail(t)? - q;
        if f == 0.0 {
            break;
        }
        // The tail decreases in t: a positive residual means the root is above t.
        if f > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t + f / student_t_pdf(t, df);
        let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        let step = (next - t).abs();
        t = next;
        if step <= 4.0 * f64::EPSILON * t.abs() {
            break;
        }
    }
    Ok(if p > 0.5 { t } else { -t })
}

fn bad_probability(what: &str, p: f64) -> StatsError {
    StatsError::BadParameter { what: format!("{what} probability"), value: p.to_string(), expected: "a number in (0, 1)".into() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close};

    #[test]
    fn quantiles_match_scipy_ppf() {
        let reference = reference::load();
        for case in &reference.normal_quantile {
            let got = normal_quantile(case.p).unwrap();
            assert_close(&format!("norm.ppf({})", case.p), got, case.x, 1e-12);
        }
        for case in &reference.student_t_quantile {
            let got = student_t_quantile(case.p, case.df).unwrap();
            assert_close(&format!("t.ppf({}, {})", case.p, case.df), got, case.t, 1e-12);
        }
        assert!(normal_quantile(0.0).is_err() && normal_quantile(f64::NAN).is_err());
        assert!(student_t_quantile(0.975, 0.0).is_err() && student_t_quantile(1.0, 3.0).is_err());
        assert_eq!(student_t_quantile(0.5, 3.0).unwrap(), 0.0);
    }

    #[test]
    fn normal_closed_forms() {
        assert_eq!(normal_cdf(0.0), 0.5);
        assert!((normal_cdf(1.0) + normal_cdf(-1.0) - 1.0).abs() < 1e-16);
        // t with 1 df is Cauchy: the 0.975 quantile is tan(0.475 pi).
        let want = (0.475 * std::f64::consts::PI).tan();
        assert!((student_t_quantile(0.975, 1.0).unwrap() - want).abs() < 1e-12 * want);
        // t with 2 df: the p quantile is (2p - 1) / sqrt(2 p (1 - p)).
        let p: f64 = 0.9;
        let want = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        assert!((student_t_quantile(p, 2.0).unwrap() - want).abs() < 1e-13 * want);
    }

    #[test]
    fn closed_forms() {
        // t with 1 df is Cauchy: P(|T| >= 1) = 1/2.
        assert!((student_t_two_sided(1.0, 1.0).unwrap() - 0.5).abs() < 1e-12);
        // t with 2 df: P(|T| >= t) = 1 - t / sqrt(2 + t^2).
        let t: f64 = 1.7;
        let want = 1.0 - t / (2.0 + t * t).sqrt();
        assert!((student_t_two_sided(t, 2.0).unwrap() - want).abs() < 1e-12);
        // F(2, 2): P(F >= f) = 1 / (1 + f).
        assert!((fisher_f_sf(3.0, 2.0, 2.0).unwrap() - 0.25).abs() < 1e-12);
        // n = 4: r has the uniform distribution on [-1, 1], so p = 1 - |r|.
        assert!((pearson_two_sided(0.3, 4).unwrap() - 0.7).abs() < 1e-12);
        assert_eq!(pearson_two_sided(1.0, 10).unwrap(), 0.0);
    }
}
