//! The closed-form least-squares rigid fit (Kabsch 1976 / Umeyama 1991 without scale).

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::svd::svd3;
use super::{DEGENERACY_TOLERANCE_MM, GeometryError, rigid_from_parts};

/// The proper rigid transform T minimising Σ |to_i − T·from_i|²: centroids, the
/// cross-covariance H = Σ from'·to'ᵀ = U S Vᵀ, and R = V·diag(1, 1, d)·Uᵀ with
/// d = sign det(V Uᵀ) so a reflection is never returned.
pub fn kabsch(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Result<Matrix4<f64>, GeometryError> {
    if from.len() != to.len() {
        return Err(GeometryError::LengthMismatch { left: from.len(), right: to.len() });
    }
    if from.len() < 3 {
        return Err(GeometryError::TooFewPoints { got: from.len(), needed: 3 });
    }
    if let Some(index) = from.iter().zip(to).position(|(a, b)| !(a.iter().chain(b.iter()).all(|v| v.is_finite()))) {
        return Err(GeometryError::NonFinite { index });
    }
    let count = from.len() as f64;
    let centroid_from = from.iter().sum::<Vector3<f64>>() / count;
    let centroid_to = to.iter().sum::<Vector3<f64>>() / count;
    let mut cross = Matrix3::zeros();
    let mut scatter_from = Matrix3::zeros();
    let mut scatter_to = Matrix3::zeros();
    for (a, b) in from.iter().zip(to) {
        let (a, b) = (a - centroid_from, b - centroid_to);
        cross += a * b.transpose();
        scatter_from += a * a.transpose();
        scatter_to += b * b.transpose();
    }
    require_two_dimensional_spread(&scatter_from, count)?;
    require_two_dimensional_spread(&scatter_to, count)?;
    let svd = svd3(&cross)?;
    let (u, v) = (svd.u, svd.v_t.transpose());
    let sign = (v * u.transpose()).determinant().signum();
    let rotation = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, sign)) * u.transpose();
    Ok(rigid_from_parts(&rotation, &(centroid_to - rotation * centroid_from)))
}

/// Collinear or coincident points leave the rotation about their line undetermined:
/// the RMS spread across the principal line must be above the tolerance.
fn require_two_dimensional_spread(scatter: &Matrix3<f64>, count: f64) -> Result<(), GeometryError> {
    let values = svd3(scatter)?.singular_values;
    if (values[1] / count).sqrt() > DEGENERACY_TOLERANCE_MM {
        Ok(())
    } else {
        Err(GeometryError::RankDeficient { singular_values: [values[0], values[1], values[2]] })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{apply, rotation_from_euler_zyx};

    #[test]
    fn recovers_a_known_transform_from_planar_points() {
        let truth = rigid_from_parts(&rotation_from_euler_zyx(-2.5, 0.7, 1.1), &Vector3::new(-800.0, 250.0, 40.0));
        let from: Vec<_> = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 400.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect();
        let to: Vec<_> = from.iter().map(|p| apply(&truth, p)).collect();
        let fit = kabsch(&from, &to).unwrap();
        assert!((fit - truth).norm() < 1e-9, "{}", (fit - truth).norm());
    }

    #[test]
    fn never_returns_a_reflection() {
        // Mirrored data: the best proper rotation, not the mirror.
        let from = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 0.0)];
        let to = from.map(|p| Vector3::new(-p.x, p.y, p.z));
        let fit = kabsch(&from, &to).unwrap();
        assert!((fit.fixed_view::<3, 3>(0, 0).determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_degenerate_sets() {
        let line: Vec<_> = (0..4).map(|i| Vector3::new(i as f64, 2.0 * i as f64, 0.0)).collect();
        assert!(matches!(kabsch(&line, &line), Err(GeometryError::RankDeficient { .. })));
        assert!(matches!(kabsch(&line[..2], &line[..2]), Err(GeometryError::TooFewPoints { .. })));
        assert!(matches!(kabsch(&line, &line[..3]), Err(GeometryError::LengthMismatch { .. })));
        let mut bad = line.clone();
        bad[2].z = f64::NAN;
        assert!(matches!(kabsch(&bad, &line), Err(GeometryError::NonFinite { index: 2 })));
    }
}
