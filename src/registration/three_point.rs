//! The minimum 3-point registration of eqs. (1)-(5).

use nalgebra::{Matrix4, Vector3};

use super::Registration;
use super::error::RegistrationError;
use super::fitted::{Fitted, FittedKind, Method, Pose};
use super::training::{TrainingPoint, check_points, point_sites};
use crate::geometry::{GeometryError, apply, smallest_altitude, three_point_transform};

#[derive(Debug, Clone, PartialEq)]
pub struct ThreePoint {
    sites: Vec<String>,
    matrix: Matrix4<f64>,
}

impl ThreePoint {
    /// Eq. (1) from exactly three training points, in the order given (p1 is the frame
    /// origin, p2 fixes x). Points whose triangle (in N or R) has a smallest altitude
    /// below `min_altitude_mm` are refused as collinear.
    pub fn fit(points: &[TrainingPoint], min_altitude_mm: f64) -> Result<ThreePoint, RegistrationError> {
        if points.len() != 3 {
            return Err(RegistrationError::WrongSiteCount { method: Method::ThreePoint.as_str(), expected: 3, got: points.len(), sites: point_sites(points) });
        }
        check_min_altitude(min_altitude_mm)?;
        check_points(points)?;
        let n = [&points[0].n, &points[1].n, &points[2].n];
        let r = [&points[0].r, &points[1].r, &points[2].r];
        let matrix = checked_transform(n, r, min_altitude_mm).map_err(|refusal| match refusal {
            Refusal::Collinear { frame, altitude_mm } => RegistrationError::CollinearSites { sites: point_sites(points), frame, altitude_mm, min_altitude_mm },
            Refusal::Degenerate(source) => RegistrationError::DegenerateSites { sites: point_sites(points), frame: "N or R", source },
        })?;
        Ok(ThreePoint { sites: points.iter().map(|p| p.site.clone()).collect(), matrix })
    }
}

/// Why three points give no transform.
enum Refusal {
    Collinear { frame: &'static str, altitude_mm: f64 },
    Degenerate(GeometryError),
}

/// Eq. (1) from three (N, R) pairs in fit order, after the collinearity guard in N, then R.
fn checked_transform(n: [&Vector3<f64>; 3], r: [&Vector3<f64>; 3], min_altitude_mm: f64) -> Result<Matrix4<f64>, Refusal> {
    for (frame, [a, b, c]) in [("N", n), ("R", r)] {
        let altitude_mm = smallest_altitude(a, b, c);
        if altitude_mm < min_altitude_mm {
            return Err(Refusal::Collinear { frame, altitude_mm });
        }
    }
    three_point_transform(n, r).map_err(Refusal::Degenerate)
}

/// The matrix `ThreePoint::fit` gives for three points of distinct sites at these N and R
/// positions, or `None` where it refuses them: for the many fits of a sweep, which keep
/// no names.
pub fn three_point_matrix(n: [&Vector3<f64>; 3], r: [&Vector3<f64>; 3], min_altitude_mm: f64) -> Option<Matrix4<f64>> {
    let finite = n.iter().chain(&r).all(|p| p.iter().all(|v| v.is_finite()));
    (finite && check_min_altitude(min_altitude_mm).is_ok()).then(|| checked_transform(n, r, min_altitude_mm).ok()).flatten()
}

pub(crate) fn check_min_altitude(min_altitude_mm: f64) -> Result<(), RegistrationError> {
    if min_altitude_mm.is_finite() && min_altitude_mm >= 0.0 {
        Ok(())
    } else {
        Err(RegistrationError::InvalidParameter { name: "min_altitude_mm", value: min_altitude_mm.to_string(), expected: "a finite length >= 0 mm" })
    }
}

impl Registration for ThreePoint {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        Fitted::new(self.sites.clone(), FittedKind::ThreePoint { pose: Pose::of(&self.matrix) })
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        Some(self.matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::DEFAULT_MIN_ALTITUDE_MM;

    fn point(site: &str, x: f64, y: f64) -> TrainingPoint {
        let n = Vector3::new(x, y, 0.0);
        TrainingPoint { site: site.into(), n, r: n + Vector3::new(10.0, 20.0, 30.0) }
    }

    /// Eqs. (1)-(5) written out with 4x4 frames and a general inverse, as in the paper.
    fn paper_three_point(n: [Vector3<f64>; 3], r: [Vector3<f64>; 3]) -> Matrix4<f64> {
        let frame = |p: [Vector3<f64>; 3]| {
            let x = (p[1] - p[0]) / (p[1] - p[0]).norm();
            let y_raw = x.cross(&(p[2] - p[0]));
            let y = y_raw / y_raw.norm();
            let z = x.cross(&y);
            Matrix4::new(x.x, y.x, z.x, p[0].x, x.y, y.y, z.y, p[0].y, x.z, y.z, z.z, p[0].z, 0.0, 0.0, 0.0, 1.0)
        };
        frame(n) * frame(r).try_inverse().unwrap()
    }

    #[test]
    fn matches_the_straight_line_computation_on_noisy_points() {
        let n = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(250.0, 0.0, 0.0), Vector3::new(0.0, 175.0, 0.0)];
        let r = [Vector3::new(-790.3, 102.1, 15.07), Vector3::new(-540.2, 101.93, 15.11), Vector3::new(-790.28, 277.2, 14.96)];
        let points: Vec<_> = (0..3).map(|i| TrainingPoint { site: format!("S{i}"), n: n[i], r: r[i] }).collect();
        let fit = ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).unwrap();
        assert!((fit.matrix().unwrap() - paper_three_point(n, r)).norm() < 1e-9);
    }

    #[test]
    fn refuses_wrong_counts_and_collinear_sites_by_name() {
        let err = ThreePoint::fit(&[point("A", 0.0, 0.0), point("B", 1.0, 0.0)], 10.0).unwrap_err();
        assert!(matches!(err, RegistrationError::WrongSiteCount { got: 2, .. }));
        let err = ThreePoint::fit(&[point("A", 0.0, 0.0), point("B", 100.0, 0.0), point("C", 200.0, 5.0)], 10.0).unwrap_err();
        let message = err.to_string();
        assert!(message.contains("A, B, C") && message.contains("collinear"), "{message}");
        let err = ThreePoint::fit(&[point("A", 0.0, 0.0), point("B", 0.0, 0.0), point("C", 200.0, 5.0)], 0.0).unwrap_err();
        assert!(matches!(err, RegistrationError::DegenerateSites { .. }), "{err}");
        assert!(ThreePoint::fit(&[point("A", 0.0, 0.0), point("B", 1.0, 0.0), point("C", 0.0, 1.0)], f64::NAN).is_err());
    }
}
