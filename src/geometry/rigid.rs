//! Homogeneous 4x4 transforms: construction from a rotation and a translation, the
//! closed-form inverse of a rigid transform, and application to a point.

use nalgebra::{Matrix3, Matrix4, Vector3};

/// The homogeneous matrix `[R t; 0 1]`.
pub fn rigid_from_parts(rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(rotation);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(translation);
    m
}

/// The upper-left 3x3 block.
pub fn rotation_part(m: &Matrix4<f64>) -> Matrix3<f64> {
    m.fixed_view::<3, 3>(0, 0).into_owned()
}

/// The upper-right 3x1 block.
pub fn translation_part(m: &Matrix4<f64>) -> Vector3<f64> {
    m.fixed_view::<3, 1>(0, 3).into_owned()
}

/// Inverse of a rigid transform, `[Rᵀ  -Rᵀt; 0 1]`: exact for orthonormal R, no
/// general 4x4 inversion (which could fail or lose precision).
pub fn rigid_inverse(m: &Matrix4<f64>) -> Matrix4<f64> {
    let rt = rotation_part(m).transpose();
    let t = translation_part(m);
    rigid_from_parts(&rt, &(-(rt * t)))
}

/// `m · [p; 1]` without the homogeneous row: also right for the non-orthogonal
/// element-wise means of eqs. (6) and (16), whose last row stays `[0 0 0 1]`.
pub fn apply(m: &Matrix4<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    rotation_part(m) * p + translation_part(m)
}

/// A 4x4 matrix as rows, as the JSON outputs write it.
pub fn row_major(m: &nalgebra::Matrix4<f64>) -> [[f64; 4]; 4] {
    std::array::from_fn(|row| std::array::from_fn(|col| m[(row, col)]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation_from_euler_zyx;

    #[test]
    fn inverse_undoes_the_transform() {
        let r = rotation_from_euler_zyx(0.3, -1.1, 2.5);
        let t = Vector3::new(120.0, -45.5, 900.0);
        let m = rigid_from_parts(&r, &t);
        let p = Vector3::new(1.0, 2.0, 3.0);
        let back = apply(&rigid_inverse(&m), &apply(&m, &p));
        assert!((back - p).norm() < 1e-12, "{back}");
        let product = m * rigid_inverse(&m);
        assert!((product - Matrix4::identity()).norm() < 1e-12);
    }

    #[test]
    fn apply_matches_homogeneous_product() {
        let m = rigid_from_parts(&rotation_from_euler_zyx(0.1, 0.2, 0.3), &Vector3::new(1.0, -2.0, 3.0));
        let p = Vector3::new(-7.0, 0.5, 11.0);
        let h = m * p.push(1.0);
        assert!((apply(&m, &p) - h.xyz()).norm() < 1e-12);
        assert_eq!(h.w, 1.0);
    }
}
