//! The three-point operator H of eqs. (1)-(5): a frame from three points, and the
//! transform `N_H_R = N_H · (R_H)^-1` between two such frames.

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::{DEGENERACY_TOLERANCE_MM, GeometryError, rigid_from_parts};

/// The orthonormal axes (columns x, y, z) of the frame of eqs. (2)-(5), origin p1.
pub fn frame_axes(p1: &Vector3<f64>, p2: &Vector3<f64>, p3: &Vector3<f64>) -> Result<Matrix3<f64>, GeometryError> {
    let along = p2 - p1;
    let length = along.norm();
    if length.is_nan() || length <= DEGENERACY_TOLERANCE_MM {
        return Err(degenerate_or_non_finite(length, GeometryError::Coincident { first: 1, second: 2, distance_mm: length }));
    }
    let x = along / length; // eq. (3)
    let normal = x.cross(&(p3 - p1));
    let offset = normal.norm();
    if offset.is_nan() || offset <= DEGENERACY_TOLERANCE_MM {
        return Err(degenerate_or_non_finite(offset, GeometryError::Collinear { offset_mm: offset }));
    }
    let y = normal / offset; // eq. (4)
    let z = x.cross(&y); // eq. (5)
    Ok(Matrix3::from_columns(&[x, y, z]))
}

fn degenerate_or_non_finite(measure: f64, degenerate: GeometryError) -> GeometryError {
    if measure.is_finite() { degenerate } else { GeometryError::NonFinite { index: 0 } }
}

/// The homogeneous frame of eq. (2): axes from eqs. (3)-(5), origin p1.
pub fn frame_from_points(p1: &Vector3<f64>, p2: &Vector3<f64>, p3: &Vector3<f64>) -> Result<Matrix4<f64>, GeometryError> {
    Ok(rigid_from_parts(&frame_axes(p1, p2, p3)?, p1))
}

/// Eq. (1): the transform mapping R to N from three corresponding points. Computed as
/// `[F_N F_Rᵀ | p1_N − F_N F_Rᵀ p1_R]`, which is `N_H · (R_H)^-1` without a 4x4 inverse.
pub fn three_point_transform(n: [&Vector3<f64>; 3], r: [&Vector3<f64>; 3]) -> Result<Matrix4<f64>, GeometryError> {
    let frame_n = frame_axes(n[0], n[1], n[2])?;
    let frame_r = frame_axes(r[0], r[1], r[2])?;
    let rotation = frame_n * frame_r.transpose();
    Ok(rigid_from_parts(&rotation, &(n[0] - rotation * r[0])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{apply, rigid_inverse, rotation_from_euler_zyx};

    #[test]
    fn frame_is_identity_when_the_third_point_lies_below_the_x_axis_in_x_z() {
        // x × (p3 − p1) = (1,0,0) × (2,0,−3) = (0,3,0): y is +y and z = x × y is +z.
        let f = frame_from_points(&Vector3::zeros(), &Vector3::new(5.0, 0.0, 0.0), &Vector3::new(2.0, 0.0, -3.0)).unwrap();
        assert!((f - Matrix4::identity()).norm() < 1e-15);
    }

    #[test]
    fn y_axis_follows_eq4_orientation() {
        // x × (p3 − p1) with p3 above the x axis in the x-y plane points along +z, so the
        // frame's y axis is +z and its z axis (x × y) is −y.
        let f = frame_axes(&Vector3::zeros(), &Vector3::new(1.0, 0.0, 0.0), &Vector3::new(0.0, 1.0, 0.0)).unwrap();
        assert!((f.column(1) - Vector3::z()).norm() < 1e-15, "{f}");
        assert!((f.column(2) + Vector3::y()).norm() < 1e-15, "{f}");
    }

    #[test]
    fn transform_equals_frame_product_and_recovers_a_known_motion() {
        let truth = rigid_from_parts(&rotation_from_euler_zyx(0.2, -0.4, 1.7), &Vector3::new(300.0, -20.0, 55.0));
        let n = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(250.0, 0.0, 0.0), Vector3::new(0.0, 175.0, 0.0)];
        let r = n.map(|p| apply(&rigid_inverse(&truth), &p));
        let h = three_point_transform([&n[0], &n[1], &n[2]], [&r[0], &r[1], &r[2]]).unwrap();
        let by_frames = frame_from_points(&n[0], &n[1], &n[2]).unwrap() * rigid_inverse(&frame_from_points(&r[0], &r[1], &r[2]).unwrap());
        assert!((h - by_frames).norm() < 1e-12);
        assert!((h - truth).norm() < 1e-9);
    }

    #[test]
    fn refuses_coincident_collinear_and_non_finite_points() {
        let a = Vector3::new(1.0, 1.0, 1.0);
        let b = Vector3::new(2.0, 2.0, 2.0);
        assert!(matches!(frame_axes(&a, &a, &b), Err(GeometryError::Coincident { .. })));
        assert!(matches!(frame_axes(&a, &b, &(b * 3.0)), Err(GeometryError::Collinear { .. })));
        let nan = Vector3::new(f64::NAN, 0.0, 0.0);
        assert!(matches!(frame_axes(&a, &nan, &b), Err(GeometryError::NonFinite { .. })));
        assert!(matches!(frame_axes(&a, &b, &nan), Err(GeometryError::NonFinite { .. })));
    }
}
