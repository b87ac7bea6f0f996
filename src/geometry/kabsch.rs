//! The closed-form least-squares rigid fit (the Kabsch 1976 problem) by Horn's unit
//! quaternion (Horn 1987), from the pairs' moments.

use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3};

use super::moments::PointMoments;
use super::symmetric_eigen::{symmetric_eigen, symmetric_eigen3};
use super::{DEGENERACY_TOLERANCE_MM, GeometryError, rigid_from_parts};

/// The proper rigid transform T minimising Σ |to_i − T·from_i|²: [`rigid_fit`] on the
/// moments about the centroids, which need no centring (no digits cancel).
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
    rigid_fit(&PointMoments::from_pairs(centroid_from, centroid_to, from, to)?)
}

/// The proper rigid transform T minimising Σ |to_i − T·from_i|² over the pairs whose
/// moments are given. With the centred cross-covariance S = Σ from'·to'ᵀ, the rotation
/// is the unit quaternion of the largest eigenvalue of Horn's symmetric 4x4 matrix N(S)
/// (Horn 1987), never a reflection, and the translation maps the from centroid onto the
/// to centroid. Errors on fewer than 3 pairs, non-finite moments (index 0) and collinear
/// or coincident from or to points.
pub fn rigid_fit(moments: &PointMoments) -> Result<Matrix4<f64>, GeometryError> {
    if moments.count() < 3 {
        return Err(GeometryError::TooFewPoints { got: moments.count(), needed: 3 });
    }
    if !moments.is_finite() {
        return Err(GeometryError::NonFinite { index: 0 });
    }
    let count = moments.count() as f64;
    let (s, scatter_from, scatter_to) = moments.centred();
    require_two_dimensional_spread(&scatter_from, count)?;
    require_two_dimensional_spread(&scatter_to, count)?;
    let (sxx, sxy, sxz, syx, syy, syz, szx, szy, szz) = (s[(0, 0)], s[(0, 1)], s[(0, 2)], s[(1, 0)], s[(1, 1)], s[(1, 2)], s[(2, 0)], s[(2, 1)], s[(2, 2)]);
    #[rustfmt::skip]
    let horn = Matrix4::new(
        sxx + syy + szz, syz - szy,        szx - sxz,         sxy - syx,
        syz - szy,       sxx - syy - szz,  sxy + syx,         szx + sxz,
        szx - sxz,       sxy + syx,        -sxx + syy - szz,  syz + szy,
        sxy - syx,       szx + sxz,        syz + szy,         -sxx - syy + szz,
    );
    let q = symmetric_eigen(&horn)?.vectors.column(0).into_owned();
    let rotation = UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().into_inner();
    let (mean_from, mean_to) = moments.mean_offsets();
    let translation = (moments.origin_to() + mean_to) - rotation * (moments.origin_from() + mean_from);
    Ok(rigid_from_parts(&rotation, &translation))
}

/// Collinear or coincident points leave the rotation about their line undetermined:
/// the RMS spread across the principal line must be above the tolerance.
fn require_two_dimensional_spread(scatter: &Matrix3<f64>, count: f64) -> Result<(), GeometryError> {
    let values = symmetric_eigen3(scatter)?.values;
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

    #[test]
    fn moments_errors_name_the_problem() {
        let (from, to) = ([Vector3::new(0.0, 0.0, 0.0), Vector3::new(100.0, 0.0, 0.0), Vector3::new(0.0, 100.0, 0.0)], [Vector3::zeros(); 3]);
        let origin = Vector3::zeros();
        assert!(matches!(PointMoments::from_pairs(origin, origin, &from, &to[..2]), Err(GeometryError::LengthMismatch { left: 3, right: 2 })));
        let two = PointMoments::from_pairs(origin, origin, &from[..2], &from[..2]).unwrap();
        assert!(matches!(rigid_fit(&two), Err(GeometryError::TooFewPoints { got: 2, needed: 3 })));
        assert!(matches!(rigid_fit(&PointMoments::empty(origin, origin)), Err(GeometryError::TooFewPoints { got: 0, .. })));
        let mut bad = from;
        bad[1].y = f64::INFINITY;
        assert!(matches!(PointMoments::from_pairs(origin, origin, &bad, &from), Err(GeometryError::NonFinite { index: 1 })));
        assert!(matches!(PointMoments::from_pairs(Vector3::from_element(f64::NAN), origin, &from, &from), Err(GeometryError::NonFinite { index: 0 })));
        // Finite points whose products overflow.
        let huge = from.map(|p| p * 1e305);
        let overflowing = PointMoments::from_pairs(origin, origin, &huge, &huge).unwrap();
        assert!(matches!(rigid_fit(&overflowing), Err(GeometryError::NonFinite { index: 0 })));
        // Collinear on either side.
        let line = from.map(|p| Vector3::new(p.x + p.y, 0.0, 0.0));
        assert!(matches!(rigid_fit(&PointMoments::from_pairs(origin, origin, &from, &line).unwrap()), Err(GeometryError::RankDeficient { .. })));
        assert!(matches!(rigid_fit(&PointMoments::from_pairs(origin, origin, &line, &from).unwrap()), Err(GeometryError::RankDeficient { .. })));
        assert!(rigid_fit(&PointMoments::from_pairs(origin, origin, &from, &from).unwrap()).is_ok());
    }
}
