//! A backward-stable SVD of a 3x3 matrix. nalgebra's `Matrix3` SVD goes through the
//! eigenvectors of MᵀM, which loses precision for the rank-deficient cross-covariances
//! of planar point sets and for near-rotations; the general Golub-Kahan path does not.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::GeometryError;

/// `m = u · diag(singular_values) · v_t`, singular values in descending order.
pub struct Svd3 {
    pub u: Matrix3<f64>,
    pub singular_values: Vector3<f64>,
    pub v_t: Matrix3<f64>,
}

pub fn svd3(m: &Matrix3<f64>) -> Result<Svd3, GeometryError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(GeometryError::NonFinite { index: 0 });
    }
    let dynamic = DMatrix::from_column_slice(3, 3, m.as_slice());
    let svd = nalgebra::SVD::try_new(dynamic, true, true, f64::EPSILON, 10_000).ok_or(GeometryError::NoConvergence)?;
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(GeometryError::NoConvergence);
    };
    Ok(Svd3 {
        u: Matrix3::from_column_slice(u.as_slice()),
        singular_values: Vector3::from_column_slice(svd.singular_values.as_slice()),
        v_t: Matrix3::from_column_slice(v_t.as_slice()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reconstructs_a_rank_deficient_matrix() {
        let m = Matrix3::new(3.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0);
        let s = svd3(&m).unwrap();
        let back = s.u * Matrix3::from_diagonal(&s.singular_values) * s.v_t;
        assert!((back - m).norm() < 1e-14);
        assert!(s.singular_values[0] >= s.singular_values[1] && s.singular_values[1] >= s.singular_values[2]);
        assert!(s.singular_values[2].abs() < 1e-15);
    }

    #[test]
    fn refuses_non_finite_entries() {
        let mut m = Matrix3::identity();
        m[(1, 2)] = f64::INFINITY;
        assert!(matches!(svd3(&m), Err(GeometryError::NonFinite { .. })));
    }
}
