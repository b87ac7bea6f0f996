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
    fn undefined_cases_and_bad_input() {
        assert_eq!(meng_rosenthal_rubin(0.5, 0.2, 0.3, 3).unwrap(), None);
        assert_eq!(meng_rosenthal_rubin(1.0, 0.2, 0.3, 10).unwrap(), None);
        assert_eq!(meng_rosenthal_rubin(0.5, 0.2, 1.0, 10).unwrap(), None);
        assert!(meng_rosenthal_rubin(f64::NAN, 0.2, 0.3, 10).is_err());
        assert!(meng_rosenthal_rubin(0.5, 1.2, 0.3, 10).is_err());
        assert!(meng_rosenthal_rubin(0.5, 0.2, -1.5, 10).is_err());
    }
}
