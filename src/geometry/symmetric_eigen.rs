//! Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations: a handful
//! of plane rotations, each zeroing one off-diagonal entry, converge quadratically and
//! keep small eigenvalues accurate, so rank-deficient scatter matrices of planar point
//! sets (eigenvalue 0) come out right. nalgebra's SVD with vectors can return wrong
//! values for such matrices (dimforge/nalgebra#1172), so scatter matrices go through this.

use nalgebra::{Matrix3, Vector3};

use super::GeometryError;

/// `m = vectors · diag(values) · vectorsᵀ` for symmetric `m` (its lower triangle is
/// used), values in descending order, vectors orthonormal columns.
pub struct SymmetricEigen3 {
    pub values: Vector3<f64>,
    pub vectors: Matrix3<f64>,
}

pub fn symmetric_eigen3(m: &Matrix3<f64>) -> Result<SymmetricEigen3, GeometryError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(GeometryError::NonFinite { index: 0 });
    }
    let mut a = Matrix3::from_fn(|i, j| if i >= j { m[(i, j)] } else { m[(j, i)] });
    let mut vectors = Matrix3::identity();
    let scale = a.norm();
    for _sweep in 0..64 {
        let off = a[(1, 0)].powi(2) + a[(2, 0)].powi(2) + a[(2, 1)].powi(2);
        if off <= (f64::EPSILON * scale).powi(2) * 1e-4 || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = a[(q, p)];
            if apq == 0.0 {
                continue;
            }
            // The rotation J(p, q, θ) with cot 2θ = (a_qq − a_pp) / 2a_pq zeroes a_pq;
            // t = tan θ is the smaller root, so |θ| ≤ π/4 (Golub & Van Loan, Alg. 8.5.1).
            let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
            let t = theta.signum() / (theta.abs() + theta.hypot(1.0));
            let c = 1.0 / t.hypot(1.0);
            let s = t * c;
            let mut j = Matrix3::identity();
            j[(p, p)] = c;
            j[(q, q)] = c;
            j[(p, q)] = s;
            j[(q, p)] = -s;
            a = j.transpose() * a * j;
            a[(q, p)] = 0.0;
            a[(p, q)] = 0.0;
            vectors *= j;
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&x, &y| a[(y, y)].total_cmp(&a[(x, x)]));
    Ok(SymmetricEigen3 {
        values: Vector3::from_fn(|k, _| a[(order[k], order[k])]),
        vectors: Matrix3::from_columns(&order.map(|k| vectors.column(k).into_owned())),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation_from_euler_zyx;
    use crate::random::Stream;

    fn check(m: &Matrix3<f64>) -> SymmetricEigen3 {
        let e = symmetric_eigen3(m).unwrap();
        let back = e.vectors * Matrix3::from_diagonal(&e.values) * e.vectors.transpose();
        assert!((back - m).norm() <= 1e-14 * m.norm().max(1e-300), "{m} {back}");
        assert!((e.vectors.transpose() * e.vectors - Matrix3::identity()).norm() < 1e-14);
        assert!(e.values[0] >= e.values[1] && e.values[1] >= e.values[2]);
        e
    }

    #[test]
    fn the_planar_scatter_nalgebras_svd_gets_wrong() {
        // Rank 2; numpy gives eigenvalues 162929.007, 130566.877, ~0.
        let m = Matrix3::new(
            19441.493216692113,
            -48949.591449410815,
            -19307.920586227294,
            -48949.591449410815,
            144929.2633818175,
            -215.05064349615395,
            -19307.920586227294,
            -215.05064349615395,
            129125.12697134842,
        );
        let e = check(&m);
        assert!((e.values[0] - 162929.0065899263).abs() < 1e-8 && (e.values[1] - 130566.87697993155).abs() < 1e-8, "{}", e.values);
        assert!(e.values[2].abs() < 1e-9, "{}", e.values);
    }

    #[test]
    fn random_rotated_spectra_including_repeated_and_zero_values() {
        let mut stream = Stream::for_node(17, "symmetric-eigen");
        for i in 0..500 {
            let q = rotation_from_euler_zyx(stream.uniform() * 6.0, stream.uniform() * 3.0 - 1.5, stream.uniform() * 6.0);
            let mut values = Vector3::new(stream.uniform() * 1e5, stream.uniform() * 1e5, stream.uniform() * 1e5);
            match i % 4 {
                1 => values[2] = 0.0,
                2 => values[1] = values[0],
                3 => values = Vector3::new(values[0], 0.0, 0.0),
                _ => {}
            }
            let m = q * Matrix3::from_diagonal(&values) * q.transpose();
            let e = check(&m);
            let mut sorted = [values[0], values[1], values[2]];
            sorted.sort_by(|a, b| b.total_cmp(a));
            for k in 0..3 {
                assert!((e.values[k] - sorted[k]).abs() < 1e-10 * sorted[0], "{} {sorted:?}", e.values);
            }
        }
        assert_eq!(symmetric_eigen3(&Matrix3::zeros()).unwrap().values, Vector3::zeros());
        assert!(symmetric_eigen3(&Matrix3::from_element(f64::NAN)).is_err());
    }
}
