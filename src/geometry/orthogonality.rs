//! How far a 3x3 block is from a rotation: the orthogonality defect ‖RᵀR − I‖_F.

use nalgebra::Matrix3;

/// Below this defect a 3x3 block is taken as the rotation it is to rounding: projecting
/// it would only add rounding, and the forms that assume |R·x| = |x| hold to rounding.
pub const EXACT_ROTATION_DEFECT: f64 = 1e-14;

/// ‖RᵀR − I‖_F; zero for an exact rotation. The element-wise means of eqs. (6) and
/// (16) are not rotations, and this measures by how much.
pub fn orthogonality_defect(r: &Matrix3<f64>) -> f64 {
    (r.transpose() * r - Matrix3::identity()).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation_from_euler_zyx;

    #[test]
    fn rotation_has_no_defect_and_a_scaled_one_does() {
        let r = rotation_from_euler_zyx(0.5, 0.2, -1.0);
        assert!(orthogonality_defect(&r) < 1e-15);
        // (1.1² − 1)·√3 for a uniform scale of 1.1.
        let expected = (1.21f64 - 1.0) * 3f64.sqrt();
        assert!((orthogonality_defect(&(r * 1.1)) - expected).abs() < 1e-12);
    }
}
