//! The rotation of a rigid transform in the forms a controller takes: the unit
//! quaternion `[w, x, y, z]` (w ≥ 0), the rotation vector (axis · angle, rad) and a
//! Universal Robots pose `p[x, y, z, rx, ry, rz]` (metres and rotation vector), each
//! both ways. The matrices here are millimetres, like the rest of the crate.
//!
//! Every conversion goes through the quaternion, which Shepperd's branch choice keeps
//! accurate at every angle, so the rotation vector stays exact near 0 (no 0/0) and near
//! π (where the skew part of the matrix vanishes).

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::{EXACT_ROTATION_DEFECT, GeometryError, nearest_rotation, orthogonality_defect, rigid_from_parts, rotation_part, translation_part};

/// Millimetres per metre: the crate works in mm, a UR controller and ROS in m.
pub const MM_PER_M: f64 = 1000.0;

/// The proper rotation of a 4x4 transform: its 3x3 block projected onto SO(3), so the
/// element-wise means of eqs. (6) and (16), which are not exact rotations, export too.
/// A block that already is a rotation to rounding is returned unchanged.
pub fn proper_rotation(m: &Matrix4<f64>) -> Result<Matrix3<f64>, GeometryError> {
    let r = rotation_part(m);
    if r.iter().all(|v| v.is_finite()) && orthogonality_defect(&r) <= EXACT_ROTATION_DEFECT && r.determinant() > 0.0 {
        return Ok(r);
    }
    nearest_rotation(&r)
}

/// The unit quaternion `[w, x, y, z]` of a rotation matrix, canonical: w ≥ 0, and when
/// w = 0 (a half turn) the first non-zero of x, y, z is positive. `r` must be a proper
/// rotation (see [`proper_rotation`]).
pub fn quaternion_wxyz_from_rotation(r: &Matrix3<f64>) -> [f64; 4] {
    // Shepperd (1978): take the largest of 4w², 4x², 4y², 4z² from the diagonal and the
    // other three from off-diagonal sums, so nothing is divided by a small number.
    let (r00, r11, r22) = (r[(0, 0)], r[(1, 1)], r[(2, 2)]);
    let trace = r00 + r11 + r22;
    let q = if trace >= r00 && trace >= r11 && trace >= r22 {
        let w2 = 2.0 * (1.0 + trace).sqrt();
        [w2 / 4.0, (r[(2, 1)] - r[(1, 2)]) / w2, (r[(0, 2)] - r[(2, 0)]) / w2, (r[(1, 0)] - r[(0, 1)]) / w2]
    } else if r00 >= r11 && r00 >= r22 {
        let x2 = 2.0 * (1.0 + r00 - r11 - r22).sqrt();
        [(r[(2, 1)] - r[(1, 2)]) / x2, x2 / 4.0, (r[(0, 1)] + r[(1, 0)]) / x2, (r[(0, 2)] + r[(2, 0)]) / x2]
    } else if r11 >= r22 {
        let y2 = 2.0 * (1.0 - r00 + r11 - r22).sqrt();
        [(r[(0, 2)] - r[(2, 0)]) / y2, (r[(0, 1)] + r[(1, 0)]) / y2, y2 / 4.0, (r[(1, 2)] + r[(2, 1)]) / y2]
    } else {
        let z2 = 2.0 * (1.0 - r00 - r11 + r22).sqrt();
        [(r[(1, 0)] - r[(0, 1)]) / z2, (r[(0, 2)] + r[(2, 0)]) / z2, (r[(1, 2)] + r[(2, 1)]) / z2, z2 / 4.0]
    };
    canonical(normalised(q))
}

fn normalised(q: [f64; 4]) -> [f64; 4] {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / norm)
}

/// q and −q are the same rotation: keep the one with w ≥ 0 (and a fixed sign at w = 0).
/// Adding 0.0 turns a −0.0 into 0.0, so nothing prints as "-0".
fn canonical(q: [f64; 4]) -> [f64; 4] {
    let leading = q.iter().copied().find(|v| *v != 0.0).unwrap_or(1.0);
    let sign = if q[0] < 0.0 || (q[0] == 0.0 && leading < 0.0) { -1.0 } else { 1.0 };
    q.map(|v| sign * v + 0.0)
}

/// The rotation of a quaternion `[w, x, y, z]`, normalised first (printed digits need not
/// have unit norm exactly). Refuses a non-finite or zero quaternion.
pub fn rotation_from_quaternion_wxyz(q: &[f64; 4]) -> Result<Matrix3<f64>, GeometryError> {
    if let Some(index) = q.iter().position(|v| !v.is_finite()) {
        return Err(GeometryError::NonFinite { index });
    }
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm < f64::EPSILON {
        return Err(GeometryError::ZeroQuaternion { norm });
    }
    Ok(unit_quaternion_matrix(q.map(|v| v / norm)))
}

fn unit_quaternion_matrix([w, x, y, z]: [f64; 4]) -> Matrix3<f64> {
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// The rotation vector (unit axis times angle in [0, π], rad) of a proper rotation.
/// At exactly π both signs are the same rotation; the canonical quaternion picks one.
pub fn rotation_vector_from_rotation(r: &Matrix3<f64>) -> Vector3<f64> {
    let [w, x, y, z] = quaternion_wxyz_from_rotation(r);
    let v = Vector3::new(x, y, z);
    let sin_half = v.norm();
    // angle = 2·atan2(|v|, w); angle/|v| → 2/w as |v| → 0, and w → 1 there.
    let scale = if sin_half < 1e-300 { 2.0 / w } else { 2.0 * sin_half.atan2(w) / sin_half };
    v * scale
}

/// The rotation of a rotation vector (any length; |v| is the angle in rad). A non-finite
/// vector gives a non-finite matrix; [`matrix_from_ur_pose`] checks its input.
pub fn rotation_from_rotation_vector(v: &Vector3<f64>) -> Matrix3<f64> {
    let angle = v.norm();
    // sin(θ/2)/θ, by its series where θ is so small that the quotient loses digits.
    let sin_half_over_angle = if angle < 1e-4 {
        let a2 = angle * angle;
        0.5 - a2 / 48.0 + a2 * a2 / 3840.0
    } else {
        (angle / 2.0).sin() / angle
    };
    let s = v * sin_half_over_angle;
    unit_quaternion_matrix([(angle / 2.0).cos(), s.x, s.y, s.z])
}

/// The canonical quaternion `[w, x, y, z]` of a 4x4 transform's (proper) rotation.
pub fn quaternion_wxyz(m: &Matrix4<f64>) -> Result<[f64; 4], GeometryError> {
    Ok(quaternion_wxyz_from_rotation(&proper_rotation(m)?))
}

/// The rotation vector (rad) of a 4x4 transform's (proper) rotation.
pub fn rotation_vector(m: &Matrix4<f64>) -> Result<Vector3<f64>, GeometryError> {
    Ok(rotation_vector_from_rotation(&proper_rotation(m)?))
}

/// `[x, y, z, rx, ry, rz]` of a transform whose translation is in mm: metres and the
/// rotation vector, the order a UR controller's `p[...]` takes.
pub fn ur_pose(m: &Matrix4<f64>) -> Result<[f64; 6], GeometryError> {
    let t = translation_part(m) / MM_PER_M;
    let v = rotation_vector(m)?;
    Ok([t.x, t.y, t.z, v.x, v.y, v.z])
}

/// The 4x4 transform (mm) of a quaternion `[w, x, y, z]` and a translation in mm.
pub fn matrix_from_quaternion_wxyz(q: &[f64; 4], translation_mm: &Vector3<f64>) -> Result<Matrix4<f64>, GeometryError> {
    Ok(rigid_from_parts(&rotation_from_quaternion_wxyz(q)?, translation_mm))
}

/// The 4x4 transform (mm) of a rotation vector (rad) and a translation in mm.
pub fn matrix_from_rotation_vector(v: &Vector3<f64>, translation_mm: &Vector3<f64>) -> Matrix4<f64> {
    rigid_from_parts(&rotation_from_rotation_vector(v), translation_mm)
}

/// The 4x4 transform (mm) of a UR pose `[x, y, z, rx, ry, rz]` (metres, rotation vector).
pub fn matrix_from_ur_pose(p: &[f64; 6]) -> Result<Matrix4<f64>, GeometryError> {
    if let Some(index) = p.iter().position(|v| !v.is_finite()) {
        return Err(GeometryError::NonFinite { index });
    }
    let translation = Vector3::new(p[0], p[1], p[2]) * MM_PER_M;
    Ok(matrix_from_rotation_vector(&Vector3::new(p[3], p[4], p[5]), &translation))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::random::Stream;
    use nalgebra::{Rotation3, Unit, UnitQuaternion};
    use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

    /// Random rigid transforms: uniform axes, angles over [0, π] with the awkward ends
    /// (exactly 0, 1e-15, 1e-9, π − 1e-9, π − 1e-15, π) forced in, translations up to 2 m.
    fn random_transforms(count: usize) -> Vec<Matrix4<f64>> {
        rigid_transforms(7, "pose-round-trip", &[0.0, 1e-15, 1e-9, 1e-5, PI - 1e-5, PI - 1e-9, PI - 1e-15, PI], count)
    }

    /// `count` random rigid transforms from the stream `(seed, id)`: uniform axes, angles over
    /// [0, π] with `special` angles first, translations up to 2 m.
    pub(crate) fn rigid_transforms(seed: u64, id: &str, special: &[f64], count: usize) -> Vec<Matrix4<f64>> {
        let mut stream = Stream::for_node(seed, id);
        (0..count)
            .map(|i| {
                let axis = Unit::new_normalize(Vector3::new(stream.normal(), stream.normal(), stream.normal()));
                let angle = if i < special.len() { special[i] } else { PI * stream.uniform() };
                let t = Vector3::new(stream.uniform(), stream.uniform(), stream.uniform()).map(|u| (2.0 * u - 1.0) * 2000.0);
                rigid_from_parts(Rotation3::from_axis_angle(&axis, angle).matrix(), &t)
            })
            .collect()
    }

    #[test]
    fn quaternion_round_trips_to_the_matrix() {
        for m in random_transforms(400) {
            let q = quaternion_wxyz(&m).unwrap();
            assert!(q[0] >= 0.0, "{q:?}");
            let back = matrix_from_quaternion_wxyz(&q, &translation_part(&m)).unwrap();
            assert!((back - m).abs().max() < 1e-12, "{m} {back}");
        }
    }

    #[test]
    fn rotation_vector_round_trips_to_the_matrix() {
        for m in random_transforms(400) {
            let v = rotation_vector(&m).unwrap();
            assert!(v.norm() <= PI + 1e-15, "{v}");
            let back = matrix_from_rotation_vector(&v, &translation_part(&m));
            assert!((back - m).abs().max() < 1e-12, "{m} {back}");
        }
    }

    #[test]
    fn ur_pose_round_trips_to_the_matrix() {
        for m in random_transforms(400) {
            let back = matrix_from_ur_pose(&ur_pose(&m).unwrap()).unwrap();
            assert!((back - m).abs().max() < 1e-12, "{m} {back}");
        }
    }

    #[test]
    fn forms_agree_with_nalgebra_and_keep_their_angle() {
        // An independent path: nalgebra's own quaternion, sign-fixed to w ≥ 0.
        for m in random_transforms(200).iter().skip(8) {
            let r = rotation_part(m);
            let reference = UnitQuaternion::from_matrix(&r);
            let sign = if reference.w < 0.0 { -1.0 } else { 1.0 };
            let [w, x, y, z] = quaternion_wxyz(m).unwrap();
            let diff = [w - sign * reference.w, x - sign * reference.i, y - sign * reference.j, z - sign * reference.k];
            assert!(diff.iter().all(|d| d.abs() < 1e-12), "{diff:?}");
            let v = rotation_vector(m).unwrap();
            assert!((v.norm() - reference.angle()).abs() < 1e-12);
        }
    }

    #[test]
    fn small_and_half_turn_angles_are_exact() {
        let axis = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
        for angle in [1e-300, 1e-15, 1e-9, PI - 1e-12, PI] {
            let r = Rotation3::from_axis_angle(&axis, angle);
            let v = rotation_vector_from_rotation(r.matrix());
            let expected = axis.into_inner() * angle;
            // At π the opposite axis is the same rotation.
            let error = (v - expected).norm().min((v + expected).norm());
            assert!(error <= 1e-15_f64.max(angle * 1e-14), "{angle}: {v} vs {expected}");
        }
        assert_eq!(rotation_vector_from_rotation(&Matrix3::identity()), Vector3::zeros());
        assert_eq!(quaternion_wxyz_from_rotation(&Matrix3::identity()), [1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn known_quarter_and_half_turns() {
        // 90° about z: q = (cos 45°, 0, 0, sin 45°), v = (0, 0, π/2).
        let rz = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let q = quaternion_wxyz_from_rotation(&rz);
        assert!((q[0] - FRAC_1_SQRT_2).abs() < 1e-15 && q[1] == 0.0 && q[2] == 0.0 && (q[3] - FRAC_1_SQRT_2).abs() < 1e-15);
        assert!((rotation_vector_from_rotation(&rz) - Vector3::new(0.0, 0.0, FRAC_PI_2)).norm() < 1e-15);
        // 180° about −y is 180° about +y: the canonical sign makes y positive.
        let half = Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert_eq!(quaternion_wxyz_from_rotation(&half), [0.0, 0.0, 1.0, 0.0]);
        assert!((rotation_vector_from_rotation(&half) - Vector3::new(0.0, PI, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn ur_pose_is_in_metres_and_a_near_rotation_is_made_proper() {
        let m = rigid_from_parts(&Matrix3::identity(), &Vector3::new(1500.0, -250.0, 12.5));
        let p = ur_pose(&m).unwrap();
        assert_eq!(p[..3], [1.5, -0.25, 0.0125]);
        assert!(p[3..].iter().all(|v| v.abs() < 1e-15), "{p:?}");
        // A scaled rotation (like an element-wise mean) exports as its nearest rotation.
        let r = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        let scaled = rigid_from_parts(&(r.matrix() * 0.98), &Vector3::zeros());
        assert!((rotation_vector(&scaled).unwrap() - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn refuses_zero_and_non_finite_input() {
        assert!(matches!(rotation_from_quaternion_wxyz(&[0.0; 4]), Err(GeometryError::ZeroQuaternion { .. })));
        assert!(matches!(rotation_from_quaternion_wxyz(&[1.0, f64::NAN, 0.0, 0.0]), Err(GeometryError::NonFinite { index: 1 })));
        assert!(matches!(matrix_from_ur_pose(&[0.0, 0.0, 0.0, 0.0, f64::INFINITY, 0.0]), Err(GeometryError::NonFinite { index: 4 })));
        let mut m = Matrix4::identity();
        m[(0, 1)] = f64::NAN;
        assert!(quaternion_wxyz(&m).is_err());
    }
}
