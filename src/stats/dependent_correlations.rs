//! Two correlations that share a variable, compared: Meng, Rosenthal & Rubin (1992,
//! Psychol. Bull. 111(1):172-175). r1 = r(y, x1) and r2 = r(y, x2) come from the same n
//! points and r_x = r(x1, x2):
//!
//!   z = (z1 − z2) sqrt((n − 3) / (2 (1 − r_x) h)),  z_i = atanh r_i,
//!   h = (1 − f r̄²) / (1 − r̄²),  f = min(1, (1 − r_x) / (2 (1 − r̄²))),  r̄² = (r1² + r2²) / 2,
//!
//! two-sided p from the standard normal. Section V uses it for "max error predicts
//! success better than mean error": both correlations are over the same variants.

use serde::{Deserialize, Serialize};

use super::distributions::normal_sf;
use super::error::StatsError;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DependentCorrelations {
    pub z: f64,
    /// Two-sided.
    pub p: f64,
}

fn check(what: &str, r: f64) -> Result<(), StatsError> {
    if (-1.0..=1.0).contains(&r) {
        Ok(())
    } else {
        Err(StatsError::BadParameter { what: what.into(), value: r.to_string(), expected: "a correlation in [-1, 1]".into() })
    }
}

/// The test of r1 = r2; `Ok(None)` where it is undefined: n <= 3 (no standard error),
/// |r1| or |r2| = 1 (Fisher's z is infinite) or r_x = 1 (x1 and x2 are one variable).
pub fn meng_rosenthal_rubin(r1: f64, r2: f64, r_x: f64, n: usize) -> Result<Option<DependentCorrelations>, StatsError> {
    check("first correlation", r1)?;
    check("second correlation", r2)?;
    check("correlation of the two predictors", r_x)?;
    if n <= 3 || r1.abs() == 1.0 || r2.abs() == 1.0 || r_x == 1.0 {
        return Ok(None);
    }
    let mean_sq = (r1 * r1 + r2 * r2) / 2.0;
    let f = ((1.0 - r_x) / (2.0 * (1.0 - mean_sq))).min(1.0);
    let h = (1.0 - f * mean_sq) / (1.0 - mean_sq);
    let z = (r1.atanh() - r2.atanh()) * ((n - 3) as f64 / (2.0 * (1.0 - r_x) * h)).sqrt();
    if !z.is_finite() {
        return Ok(None);
    }
    Ok(Some(DependentCorrelations { z, p: (2.0 * normal_sf(z.abs())).min(1.0) }))
}

/// The power of [`meng_rosenthal_rubin`] comparing strengths by simulation: the share of
/// `draws` samples of n points from a trivariate normal with corr(y, x1) = r1,
/// corr(y, x2) = r2 and corr(x1, x2) = r_x whose test of |r1| = |r2| (each sample's r's
/// folded to their magnitudes, r_x's sign flipped with either, as Section V applies it)
/// is significant at `alpha` in the direction of the true difference in strength (either
/// direction when |r1| = |r2|). A design figure: how often a study of this size would
/// decide, were the correlations these.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MrrPower {
    pub power: f64,
    pub draws: usize,
    /// sqrt(power (1 − power) / draws).
    pub monte_carlo_se: f64,
}

/// Lower Cholesky factor of the 3 x 3 correlation matrix of (y, x1, x2); `None` unless
/// positive definite.
fn cholesky(r1: f64, r2: f64, r_x: f64) -> Option<[[f64; 3]; 3]> {
    let c = [[1.0, r1, r2], [r1, 1.0, r_x], [r2, r_x, 1.0]];
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            let s: f64 = c[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 1e-12 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

/// Pearson's r of two equally long samples; `None` without spread.
fn sample_r(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (da, db) = (a - mx, b - my);
        sxy += da * db;
        sxx += da * da;
        syy += db * db;
    }
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then(|| r.clamp(-1.0, 1.0))
}

/// See [`MrrPower`]; `Ok(None)` where the three correlations are no valid correlation
/// matrix (not positive definite) or the test is undefined at n (n <= 3).
pub fn mrr_power(r1: f64, r2: f64, r_x: f64, n: usize, alpha: f64, draws: usize, stream: &mut crate::random::Stream) -> Result<Option<MrrPower>, StatsError> {
    check("first correlation", r1)?;
    check("second correlation", r2)?;
    check("correlation of the two predictors", r_x)?;
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(StatsError::BadParameter { what: "test level".into(), value: alpha.to_string(), expected: "a number in (0, 1), e.g. 0.05".into() });
    }
    if draws == 0 {
        return Err(StatsError::BadParameter { what: "power simulation draws".into(), value: "0".into(), expected: "at least 1".into() });
    }
    let Some(l) = cholesky(r1, r2, r_x) else { return Ok(None) };
    if n <= 3 {
        return Ok(None);
    }
    // f64::signum(0.0) is 1: equal correlations have no direction.
    let difference = r1.abs().atanh() - r2.abs().atanh();
    let direction = if difference == 0.0 { 0.0 } else { difference.signum() };
    let (mut y, mut x1, mut x2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut significant = 0usize;
    for _ in 0..draws {
        for i in 0..n {
            let e = [stream.normal(), stream.normal(), stream.normal()];
            y[i] = l[0][0] * e[0];
            x1[i] = l[1][0] * e[0] + l[1][1] * e[1];
            x2[i] = l[2][0] * e[0] + l[2][1] * e[1] + l[2][2] * e[2];
        }
        let (Some(a), Some(b), Some(c)) = (sample_r(&y, &x1), sample_r(&y, &x2), sample_r(&x1, &x2)) else { continue };
        let sign = |r: f64| if r < 0.0 { -1.0 } else { 1.0 };
        if let Some(t) = meng_rosenthal_rubin(a.abs(), b.abs(), sign(a) * sign(b) * c, n)?
            && t.p < alpha
            && (direction == 0.0 || t.z.signum() == direction)
        {
            significant += 1;
        }
    }
    let power = significant as f64 / draws as f64;
    Ok(Some(MrrPower { power, draws, monte_carlo_se: (power * (1.0 - power) / draws as f64).sqrt() }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_close, assert_p_close};

    #[test]
    fn matches_the_reference_script() {
        let cases = &reference::load().meng_rosenthal_rubin;
        assert!(cases.len() >= 5);
        for case in cases {
            let got = meng_rosenthal_rubin(case.r1, case.r2, case.r_x, case.n).unwrap();
            match (got, case.z, case.p) {
                (Some(g), Some(z), Some(p)) => {
                    // The script writes the formula out independently (numpy): 1e-9 relative.
                    assert_close(&case.name, g.z, z, 1e-9);
                    assert_p_close(&case.name, g.p, p);
                }
                (None, None, None) => {}
                other => panic!("{}: {other:?}", case.name),
            }
        }
    }

    #[test]
    fn equal_correlations_give_z_zero_and_swapping_flips_the_sign() {
        let same = meng_rosenthal_rubin(-0.6, -0.6, 0.5, 10).unwrap().unwrap();
        assert_eq!((same.z, same.p), (0.0, 1.0));
        let a = meng_rosenthal_rubin(0.7, 0.3, 0.4, 30).unwrap().unwrap();
        let b = meng_rosenthal_rubin(0.3, 0.7, 0.4, 30).unwrap().unwrap();
        assert_eq!(a.z, -b.z);
        assert_eq!(a.p, b.p);
        assert!(a.z > 0.0);
    }

    #[test]
    fn power_by_simulation_matches_the_reference_simulation() {
        let cases = &reference::load().mrr_power;
        assert!(cases.len() >= 4);
        for case in cases {
            let mut stream = crate::random::Stream::for_node(2018, &case.name);
            let got = mrr_power(case.r1, case.r2, case.r_x, case.n, case.alpha, 10_000, &mut stream).unwrap();
            match (got, case.power) {
                (Some(g), Some(want)) => {
                    // Both are simulations: within 4 standard errors of their difference.
                    let se = (g.monte_carlo_se.powi(2) + want * (1.0 - want) / case.draws as f64).sqrt().max(1e-3);
                    assert!((g.power - want).abs() < 4.0 * se, "{}: {} vs {want} (se {se})", case.name, g.power);
                    assert!(g.monte_carlo_se <= 0.005 + 1e-12, "{}", case.name);
                }
                (None, None) => {}
                other => panic!("{}: {other:?}", case.name),
            }
        }
        // The same stream, the same figure.
        let once = |seed| mrr_power(-0.805, -0.74, 0.95, 7, 0.05, 2000, &mut crate::random::Stream::for_node(seed, "p")).unwrap();
        assert_eq!(once(1), once(1));
    }

    #[test]
    fn power_is_the_level_or_below_when_the_correlations_are_equal_and_grows_with_n() {
        let mut s = crate::random::Stream::for_node(7, "equal");
        let equal = mrr_power(0.5, 0.5, 0.5, 30, 0.05, 10_000, &mut s).unwrap().unwrap();
        assert!((equal.power - 0.05).abs() < 4.0 * equal.monte_carlo_se.max(0.002), "{equal:?}");
        let mut s = crate::random::Stream::for_node(7, "n");
        let small = mrr_power(0.7, 0.3, 0.4, 20, 0.05, 4000, &mut s).unwrap().unwrap().power;
        let large = mrr_power(0.7, 0.3, 0.4, 200, 0.05, 4000, &mut s).unwrap().unwrap().power;
        assert!(small < large && large > 0.95, "{small} {large}");
        // No correlation matrix: no power.
        assert_eq!(mrr_power(0.9, -0.9, 0.9, 10, 0.05, 10, &mut s).unwrap(), None);
        assert_eq!(mrr_power(0.5, 0.2, 0.3, 3, 0.05, 10, &mut s).unwrap(), None);
        assert!(mrr_power(0.5, 0.2, 0.3, 10, 0.05, 0, &mut s).is_err());
    }

    #[test]
    fn undefined_cases_and_bad_input() {
        assert_eq!(meng_rosenthal_rubin(0.5, 0.2, 0.3, 3).unwrap(), None);
        assert_eq!(meng_rosenthal_rubin(1.0, 0.2, 0.3, 10).unwrap(), None);
        assert_eq!(meng_rosenthal_rubin(0.5, 0.2, 1.0, 10).unwrap(), None);
        assert!(meng_rosenthal_rubin(f64::NAN, 0.2, 0.3, 10).is_err());
        assert!(meng_rosenthal_rubin(0.5, 1.2, 0.3, 10).is_err());
        assert!(meng_rosenthal_rubin(0.5, 0.2, -1.5, 10).is_err());
    }
}
