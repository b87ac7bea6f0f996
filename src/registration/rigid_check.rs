//! Is the training data rigid? The least-squares rigid fit over the training points,
//! each site's residual, and the sites whose residual is beyond 3 robust standard
//! deviations of the others: a mis-seated touch, a wrong site position, or a part of the
//! work volume where the robot's own error bends the map.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::error::RegistrationError;
use super::training::{TrainingPoint, check_points, point_sites};
use crate::geometry::{DEGENERACY_TOLERANCE_MM, apply, kabsch};
use crate::stats::descriptive::median;

/// Sites with a robust z above this are named.
pub const OUTLIER_ROBUST_SDS: f64 = 3.0;

/// The MAD of a normal sample times this estimates its standard deviation.
pub const MAD_TO_SD: f64 = 1.4826;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiteResidual {
    pub site: String,
    /// |N − fit(R)| at the site (mm).
    pub residual_mm: f64,
    /// (residual − median) / (1.4826 · MAD), the scale floored at 1e-9 mm.
    pub robust_z: f64,
    pub outlier: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidCheck {
    /// One row per training point, in the given order.
    pub sites: Vec<SiteResidual>,
    pub median_mm: f64,
    /// Median absolute deviation of the residuals from their median (mm).
    pub mad_mm: f64,
    /// Sites with robust z above [`OUTLIER_ROBUST_SDS`], in the given order.
    pub outliers: Vec<String>,
}

/// The rigid check of `points` (one N position and mean R reading per site). The scale
/// 1.4826·MAD is floored at 1e-9 mm, so numerically exact data shows no outlier instead
/// of dividing rounding noise by zero. Needs 3 non-collinear sites, like the fit.
pub fn rigid_check(points: &[TrainingPoint]) -> Result<RigidCheck, RegistrationError> {
    check_points(points)?;
    if points.len() < 3 {
        return Err(RegistrationError::TooFewSites { method: "the rigid-body check", needed: 3, got: points.len(), sites: point_sites(points) });
    }
    let r: Vec<Vector3<f64>> = points.iter().map(|p| p.r).collect();
    let n: Vec<Vector3<f64>> = points.iter().map(|p| p.n).collect();
    let fit = kabsch(&r, &n).map_err(|source| RegistrationError::LeastSquares { sites: point_sites(points), source })?;
    let residuals: Vec<f64> = points.iter().map(|p| (p.n - apply(&fit, &p.r)).norm()).collect();
    let median_mm = median_of(&residuals);
    let mad_mm = median_of(&residuals.iter().map(|v| (v - median_mm).abs()).collect::<Vec<_>>());
    let scale = (MAD_TO_SD * mad_mm).max(DEGENERACY_TOLERANCE_MM);
    let sites: Vec<SiteResidual> = points
        .iter()
        .zip(&residuals)
        .map(|(p, &residual_mm)| {
            let robust_z = (residual_mm - median_mm) / scale;
            SiteResidual { site: p.site.clone(), residual_mm, robust_z, outlier: robust_z > OUTLIER_ROBUST_SDS }
        })
        .collect();
    let outliers = sites.iter().filter(|s| s.outlier).map(|s| s.site.clone()).collect();
    Ok(RigidCheck { sites, median_mm, mad_mm, outliers })
}

/// The median of the residuals, never empty here (at least 3 sites).
fn median_of(values: &[f64]) -> f64 {
    median(values).unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rigid_inverse, rotation_from_euler_zyx};
    use crate::random::Stream;

    /// A 4x3 grid of sites over a 750 x 525 board, read through a rigid motion with
    /// isotropic noise of `sigma` mm per coordinate.
    fn grid(sigma: f64, seed: u64) -> Vec<TrainingPoint> {
        let to_r = rigid_inverse(&rigid_from_parts(&rotation_from_euler_zyx(0.1, -0.05, 1.9), &Vector3::new(420.0, -610.0, 25.0)));
        let mut stream = Stream::for_node(seed, "rigid-check");
        (0..12)
            .map(|i| {
                let n = Vector3::new((i % 4) as f64 * 250.0, (i / 4) as f64 * 262.5, 0.0);
                let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * sigma;
                TrainingPoint { site: format!("S{i:02}"), n, r: apply(&to_r, &n) + noise }
            })
            .collect()
    }

    #[test]
    fn clean_rigid_data_has_no_outlier() {
        let exact = rigid_check(&grid(0.0, 1)).unwrap();
        assert!(exact.outliers.is_empty(), "{exact:?}");
        assert!(exact.sites.iter().all(|s| s.residual_mm < 1e-9 && s.robust_z.abs() < 1.0));
        let noisy = rigid_check(&grid(0.03, 1)).unwrap();
        assert!(noisy.outliers.is_empty(), "{noisy:?}");
        assert_eq!(noisy.sites.len(), 12);
        assert!(noisy.median_mm > 0.01 && noisy.median_mm < 0.1, "{}", noisy.median_mm);
    }

    #[test]
    fn one_corrupted_site_is_named() {
        let mut points = grid(0.03, 2);
        points[6].r += Vector3::new(1.2, -0.8, 0.5);
        let check = rigid_check(&points).unwrap();
        assert_eq!(check.outliers, ["S06"], "{check:?}");
        let worst = check.sites.iter().max_by(|a, b| a.residual_mm.total_cmp(&b.residual_mm)).unwrap();
        assert_eq!(worst.site, "S06");
        assert!(worst.robust_z > 10.0, "{}", worst.robust_z);
    }

    #[test]
    fn refuses_too_few_and_collinear_sites() {
        let points = grid(0.0, 3);
        assert!(matches!(rigid_check(&points[..2]), Err(RegistrationError::TooFewSites { got: 2, .. })));
        // S00..S03 lie on one line along x.
        let err = rigid_check(&points[..4]).unwrap_err();
        assert!(err.to_string().contains("S00, S01, S02, S03"), "{err}");
    }
}
