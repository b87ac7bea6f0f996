//! Rotations from near-rotations: the projection onto SO(3), the chordal mean
//! (Moakher 2002, the alternative to eq. (6) the paper names) and the angle of a rotation.

use nalgebra::{Matrix3, Vector3};

use super::GeometryError;
use super::svd::svd3;

/// The rotation nearest to `m` in the Frobenius norm: `U·diag(1, 1, det(UVᵀ))·Vᵀ`.
/// The sign fix keeps the result proper when `m` is close to a reflection.
pub fn nearest_rotation(m: &Matrix3<f64>) -> Result<Matrix3<f64>, GeometryError> {
    let svd = svd3(m)?;
    let sign = (svd.u * svd.v_t).determinant().signum();
    Ok(svd.u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, sign)) * svd.v_t)
}

/// The chordal L2 mean of rotations: their element-wise mean projected onto SO(3).
pub fn chordal_mean<'a>(rotations: impl IntoIterator<Item = &'a Matrix3<f64>>) -> Result<Matrix3<f64>, GeometryError> {
    let mut sum = Matrix3::zeros();
    let mut count = 0usize;
    for r in rotations {
        sum += r;
        count += 1;
    }
    if count == 0 {
        return Err(GeometryError::TooFewPoints { got: 0, needed: 1 });
    }
    nearest_rotation(&(sum / count as f64))
}

/// The angle (rad, in [0, π]) of a rotation, from both its trace and its skew part so it
/// stays accurate near 0 and near π.
pub fn rotation_angle(r: &Matrix3<f64>) -> f64 {
    let cos = (r.trace() - 1.0) / 2.0;
    let skew = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    (skew.norm() / 2.0).atan2(cos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{orthogonality_defect, rotation_from_euler_zyx};

    #[test]
    fn projection_of_a_rotation_is_itself() {
        let r = rotation_from_euler_zyx(2.0, -0.3, 0.9);
        assert!((nearest_rotation(&r).unwrap() - r).norm() < 1e-14);
    }

    #[test]
    fn projection_matches_newton_polar_iteration() {
        // Independent path: the orthogonal polar factor by X ← (X + X⁻ᵀ)/2.
        let m = rotation_from_euler_zyx(0.4, 0.1, -0.8) + Matrix3::new(0.02, -0.01, 0.0, 0.005, 0.03, -0.02, 0.0, 0.01, -0.015);
        let mut x = m;
        for _ in 0..50 {
            x = (x + x.try_inverse().unwrap().transpose()) / 2.0;
        }
        let p = nearest_rotation(&m).unwrap();
        assert!((p - x).norm() < 1e-13, "{}", (p - x).norm());
        assert!(orthogonality_defect(&p) < 1e-14 && (p.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn chordal_mean_of_symmetric_pair_is_the_middle() {
        let a = rotation_from_euler_zyx(0.0, 0.0, 0.3);
        let b = rotation_from_euler_zyx(0.0, 0.0, -0.3);
        let mean = chordal_mean([&a, &b]).unwrap();
        assert!((mean - Matrix3::identity()).norm() < 1e-14);
        assert!(matches!(chordal_mean(std::iter::empty()), Err(GeometryError::TooFewPoints { .. })));
    }

    #[test]
    fn angle_is_accurate_small_and_large() {
        for &angle in &[0.0, 1e-9, 0.5, 3.0, std::f64::consts::PI] {
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5)), angle);
            assert!((rotation_angle(r.matrix()) - angle).abs() < 1e-12, "{angle}");
        }
    }
}
