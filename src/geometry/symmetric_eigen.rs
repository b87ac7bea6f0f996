//! Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations: a handful
//! of plane rotations, each zeroing one off-diagonal entry, converge quadratically and
//! keep small eigenvalues accurate, so rank-deficient scatter matrices of planar point
//! sets (eigenvalue 0) come out right. nalgebra's SVD with vectors can return wrong
//! values for such matrices (dimforge/nalgebra#1172), so scatter matrices (3x3) and
//! Horn's quaternion matrix of the rigid fit (4x4) go through this.

use nalgebra::{Matrix3, SMatrix, SVector};

use super::GeometryError;

/// `m = vectors · diag(values) · vectorsᵀ` for symmetric `m` (its lower triangle is
/// used), values in descending order, vectors orthonormal columns.
pub struct SymmetricEigen<const N: usize> {
    pub values: SVector<f64, N>,
    pub vectors: SMatrix<f64, N, N>,
}

pub type SymmetricEigen3 = SymmetricEigen<3>;

pub fn symmetric_eigen3(m: &Matrix3<f64>) -> Result<SymmetricEigen3, GeometryError> {
    symmetric_eigen(m)
}

/// The pivot pairs (p, q), p < q, in row-cyclic order: (0, 1), (0, 2), (1, 2) for 3x3.
fn pivots<const N: usize>() -> impl Iterator<Item = (usize, usize)> {
    (0..N).flat_map(|p| (p + 1..N).map(move |q| (p, q)))
}

/// The plane rotation of (x, y) by (c, s): the two entries of a row of Jᵀ·m, or of a
/// column of m·J, that J changes, rounded as in the dense product (whose other terms
/// are exact zeros).
fn rotate(x: f64, y: f64, c: f64, s: f64) -> (f64, f64) {
    (c * x - s * y, s * x + c * y)
}

/// The decomposition of a symmetric NxN matrix, N = 3 for scatter matrices and N = 4 for
/// Horn's quaternion matrix; errors on a non-finite entry (index 0).
pub fn symmetric_eigen<const N: usize>(m: &SMatrix<f64, N, N>) -> Result<SymmetricEigen<N>, GeometryError> {
    let mut vectors: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    let a = jacobi(m, Some(&mut vectors))?;
    let order = descending(&a);
    Ok(SymmetricEigen { values: SVector::from_fn(|k, _| a[order[k]][order[k]]), vectors: SMatrix::from_fn(|i, k| vectors[i][order[k]]) })
}

/// The eigenvalues of `symmetric_eigen`, to the bit, without the vectors (which the
/// rotations of the matrix never read).
pub fn symmetric_eigenvalues3(m: &Matrix3<f64>) -> Result<SVector<f64, 3>, GeometryError> {
    let a = jacobi(m, None)?;
    let order = descending(&a);
    Ok(SVector::from_fn(|k, _| a[order[k]][order[k]]))
}

/// A lower bound on the middle eigenvalue λ₁ of a symmetric positive semi-definite 3x3
/// matrix (its lower triangle): with trace t and c the sum of its principal 2x2 minors,
/// c = λ₀λ₁ + λ₂(λ₀ + λ₁) ≤ 3λ₀λ₁ and λ₀ ≤ t, so λ₁ ≥ c / 3t. For a planar set's scatter
/// (λ₂ = 0) that is λ₀λ₁ / 3(λ₀ + λ₁), at least λ₁ / 6: enough to tell a well spread set
/// without the rotations. Rounding moves it by a few ε·t.
pub fn middle_eigenvalue_lower_bound(m: &Matrix3<f64>) -> f64 {
    let (a, b, c) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let (ab, ac, bc) = (m[(1, 0)], m[(2, 0)], m[(2, 1)]);
    let trace = a + b + c;
    let minors = (a * b - ab * ab) + (a * c - ac * ac) + (b * c - bc * bc);
    if trace > 0.0 { minors / (3.0 * trace) } else { f64::NEG_INFINITY }
}

/// Whether the middle eigenvalue of a symmetric positive semi-definite 3x3 matrix is
/// clearly above `floor`: its lower bound is above twice the floor. A floor of at least
/// 64 ε of the trace makes that margin exceed the rounding of the bound and of the
/// eigenvalues, so "clearly above" is never wrong; `false` says only that the bound
/// cannot tell.
pub fn middle_eigenvalue_clearly_above(m: &Matrix3<f64>, floor: f64) -> bool {
    middle_eigenvalue_lower_bound(m) > 2.0 * floor
}

/// The diagonal's indices, largest value first.
fn descending<const N: usize>(a: &[[f64; N]; N]) -> [usize; N] {
    let mut order: [usize; N] = std::array::from_fn(|k| k);
    order.sort_by(|&x, &y| a[y][y].total_cmp(&a[x][x]));
    order
}

/// `m` rotated to diagonal form, the rotations accumulated into `vectors` when given.
fn jacobi<const N: usize>(m: &SMatrix<f64, N, N>, mut vectors: Option<&mut [[f64; N]; N]>) -> Result<[[f64; N]; N], GeometryError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(GeometryError::NonFinite { index: 0 });
    }
    let symmetric = SMatrix::<f64, N, N>::from_fn(|i, j| if i >= j { m[(i, j)] } else { m[(j, i)] });
    let scale = symmetric.norm();
    // Plain arrays, rows then columns: the rotations index them many times.
    let mut a: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| symmetric[(i, j)]));
    for _sweep in 0..64 {
        let off = pivots::<N>().fold(0.0, |sum, (p, q)| sum + a[q][p].powi(2));
        if off <= (f64::EPSILON * scale).powi(2) * 1e-4 || off == 0.0 {
            break;
        }
        for (p, q) in pivots::<N>() {
            let apq = a[q][p];
            if apq == 0.0 {
                continue;
            }
            // The rotation J(p, q, θ) with cot 2θ = (a_qq − a_pp) / 2a_pq zeroes a_pq;
            // t = tan θ is the smaller root, so |θ| ≤ π/4 (Golub & Van Loan, Alg. 8.5.1).
            let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
            // sqrt(1 + x²) directly (libm's hypot costs more than the rest of the rotation);
            // beyond 1e150, θ² would overflow and t = 1/(2θ) to the last bit.
            let t = if theta.abs() < 1e150 { theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt()) } else { 0.5 / theta };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // a ← Jᵀ·a·J and vectors ← vectors·J touch only rows and columns p and q.
            let (above, from_q) = a.split_at_mut(q);
            for (x, y) in above[p].iter_mut().zip(from_q[0].iter_mut()) {
                (*x, *y) = rotate(*x, *y, c, s);
            }
            for row in a.iter_mut().chain(vectors.iter_mut().flat_map(|v| v.iter_mut())) {
                (row[p], row[q]) = rotate(row[p], row[q], c, s);
            }
            a[q][p] = 0.0;
            a[p][q] = 0.0;
        }
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation_from_euler_zyx;
    use crate::random::Stream;
    use nalgebra::{Matrix4, Quaternion, Vector3, Vector4};

    fn check<const N: usize>(m: &SMatrix<f64, N, N>) -> SymmetricEigen<N> {
        let e = symmetric_eigen(m).unwrap();
        let back = e.vectors * SMatrix::from_diagonal(&e.values) * e.vectors.transpose();
        assert!((back - m).norm() <= 1e-14 * m.norm().max(1e-300), "{m} {back}");
        assert!((e.vectors.transpose() * e.vectors - SMatrix::<f64, N, N>::identity()).norm() < 1e-14);
        assert!((1..N).all(|k| e.values[k - 1] >= e.values[k]));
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
            assert_eq!(symmetric_eigenvalues3(&m).unwrap().map(f64::to_bits), e.values.map(f64::to_bits), "values alone differ for {m}");
            let mut sorted = [values[0], values[1], values[2]];
            sorted.sort_by(|a, b| b.total_cmp(a));
            for k in 0..3 {
                assert!((e.values[k] - sorted[k]).abs() < 1e-10 * sorted[0], "{} {sorted:?}", e.values);
            }
        }
        assert_eq!(symmetric_eigen3(&Matrix3::zeros()).unwrap().values, Vector3::zeros());
        assert!(symmetric_eigen3(&Matrix3::from_element(f64::NAN)).is_err());
        assert!(symmetric_eigenvalues3(&Matrix3::from_element(f64::NAN)).is_err());
    }

    /// Below the middle eigenvalue, by no more than rounding, over rotated spectra across
    /// twelve decades, planar and nearly collinear ones among them; at least a sixth of it
    /// for planar spectra.
    #[test]
    fn the_middle_eigenvalue_bound_stays_below_it() {
        let mut stream = Stream::for_node(17, "middle-eigenvalue-bound");
        for i in 0..20_000 {
            let q = rotation_from_euler_zyx(stream.uniform() * 6.0, stream.uniform() * 3.0 - 1.5, stream.uniform() * 6.0);
            let scale = 10f64.powf(stream.uniform() * 12.0 - 6.0);
            let mut values = Vector3::new(stream.uniform(), stream.uniform(), stream.uniform()) * scale;
            match i % 4 {
                1 => values[2] = 0.0,
                2 => values[1] = values[0] * 10f64.powf(-stream.uniform() * 16.0),
                3 => values = Vector3::new(values[0], values[0] * 1e-12, 0.0),
                _ => {}
            }
            let m = q * Matrix3::from_diagonal(&values) * q.transpose();
            let exact = symmetric_eigenvalues3(&m).unwrap();
            let bound = middle_eigenvalue_lower_bound(&m);
            assert!(bound <= exact[1] + 8.0 * f64::EPSILON * m.trace(), "{bound:e} above {:e} for {m}", exact[1]);
            if i % 4 == 1 {
                assert!(bound >= exact[1] / 6.0 * (1.0 - 1e-9) - 8.0 * f64::EPSILON * m.trace(), "{bound:e} below a sixth of {:e}", exact[1]);
            }
        }
        assert_eq!(middle_eigenvalue_lower_bound(&Matrix3::zeros()), f64::NEG_INFINITY);
        assert_eq!(middle_eigenvalue_lower_bound(&Matrix3::from_element(f64::NAN)), f64::NEG_INFINITY);
    }

    #[test]
    fn random_rotated_4x4_spectra_including_repeated_and_zero_values() {
        // Q = L(u)·R(v), the left and right multiplications by unit quaternions, spans SO(4).
        let mut stream = Stream::for_node(17, "symmetric-eigen-4");
        let mut unit = || Quaternion::new(stream.normal(), stream.normal(), stream.normal(), stream.normal()).normalize();
        for i in 0..500 {
            let (u, v) = (unit(), unit());
            let left = Matrix4::new(u.w, -u.i, -u.j, -u.k, u.i, u.w, -u.k, u.j, u.j, u.k, u.w, -u.i, u.k, -u.j, u.i, u.w);
            let right = Matrix4::new(v.w, -v.i, -v.j, -v.k, v.i, v.w, v.k, -v.j, v.j, -v.k, v.w, v.i, v.k, v.j, -v.i, v.w);
            let q = left * right;
            let mut values = Vector4::from_fn(|k, _| (k as f64 - 1.5) * 1e5 + (i as f64).sin() * 1e4);
            match i % 4 {
                1 => values[3] = 0.0,
                2 => values[1] = values[0],
                3 => values = Vector4::new(values[0], 0.0, 0.0, values[0]),
                _ => {}
            }
            let m = q * Matrix4::from_diagonal(&values) * q.transpose();
            let e = check(&m);
            let mut sorted = [values[0], values[1], values[2], values[3]];
            sorted.sort_by(|a, b| b.total_cmp(a));
            for k in 0..4 {
                assert!((e.values[k] - sorted[k]).abs() < 1e-10 * sorted[0].abs().max(sorted[3].abs()), "{} {sorted:?}", e.values);
            }
        }
    }
}
