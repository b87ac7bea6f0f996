//! The closed-form least-squares rigid fit over all training seatings (beyond the
//! paper): the optimum of eq. (9) the annealing searches for.

use nalgebra::{Matrix4, Vector3};

use super::Registration;
use super::error::{RegistrationError, site_list};
use super::fitted::{Fitted, FittedKind, LeastSquaresDetails, Method, Pose};
use super::seating_cost::direct_cost;
use super::training::{TrainingSeating, check_seatings, seating_sites};
use crate::geometry::{apply, kabsch};

#[derive(Debug, Clone, PartialEq)]
pub struct LeastSquares {
    sites: Vec<String>,
    matrix: Matrix4<f64>,
    details: LeastSquaresDetails,
}

impl LeastSquares {
    pub fn fit(seatings: &[TrainingSeating]) -> Result<LeastSquares, RegistrationError> {
        if seatings.is_empty() {
            return Err(RegistrationError::NoTrainingSeatings { method: Method::LeastSquares.as_str() });
        }
        check_seatings(seatings)?;
        let sites = seating_sites(seatings);
        let r: Vec<Vector3<f64>> = seatings.iter().map(|s| s.r).collect();
        let n: Vec<Vector3<f64>> = seatings.iter().map(|s| s.n).collect();
        let matrix = kabsch(&r, &n).map_err(|source| RegistrationError::LeastSquares { sites: site_list(sites.iter().map(String::as_str)), source })?;
        let details = LeastSquaresDetails { seatings: seatings.len(), cost_mm2: direct_cost(&matrix, seatings) };
        Ok(LeastSquares { sites, matrix, details })
    }

    pub fn details(&self) -> &LeastSquaresDetails {
        &self.details
    }
}

impl Registration for LeastSquares {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        Fitted::new(self.sites.clone(), FittedKind::LeastSquares { pose: Pose::of(&self.matrix), least_squares: self.details.clone() })
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        Some(self.matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rotation_from_euler_zyx, rotation_part, translation_part};
    use crate::random::Stream;
    use nalgebra::{Matrix3, Matrix4 as M4, Quaternion, SymmetricEigen, UnitQuaternion};

    /// Horn (1987): the rotation is the unit quaternion of the largest eigenvalue of the
    /// 4x4 symmetric matrix built from the cross-covariance, here by nalgebra's
    /// SymmetricEigen, independent of the crate's Jacobi solver the fit uses.
    fn horn(seatings: &[TrainingSeating]) -> (Matrix3<f64>, Vector3<f64>) {
        let count = seatings.len() as f64;
        let cr = seatings.iter().map(|s| s.r).sum::<Vector3<f64>>() / count;
        let cn = seatings.iter().map(|s| s.n).sum::<Vector3<f64>>() / count;
        let mut m = Matrix3::zeros();
        for s in seatings {
            m += (s.r - cr) * (s.n - cn).transpose();
        }
        let (sxx, sxy, sxz, syx, syy, syz, szx, szy, szz) = (m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 0)], m[(1, 1)], m[(1, 2)], m[(2, 0)], m[(2, 1)], m[(2, 2)]);
        let k = M4::new(
            sxx + syy + szz,
            syz - szy,
            szx - sxz,
            sxy - syx,
            syz - szy,
            sxx - syy - szz,
            sxy + syx,
            szx + sxz,
            szx - sxz,
            sxy + syx,
            -sxx + syy - szz,
            syz + szy,
            sxy - syx,
            szx + sxz,
            syz + szy,
            -sxx - syy + szz,
        );
        let eigen = SymmetricEigen::new(k);
        let best = eigen.eigenvalues.imax();
        let q = eigen.eigenvectors.column(best);
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().into_inner();
        (rotation, cn - rotation * cr)
    }

    fn noisy_seatings(seed: u64) -> Vec<TrainingSeating> {
        let mut stream = Stream::for_node(seed, "least-squares-fixture");
        let rotation = rotation_from_euler_zyx(0.3, -0.2, 2.2);
        let offset = Vector3::new(400.0, -790.0, 35.0);
        let layout = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 400.0)];
        let mut seatings = Vec::new();
        for (i, &(x, y)) in layout.iter().enumerate() {
            for _ in 0..5 {
                let n = Vector3::new(x, y, 0.0);
                let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * 0.1;
                seatings.push(TrainingSeating { site: format!("S{i}").into(), n, r: rotation.transpose() * (n - offset) + noise });
            }
        }
        seatings
    }

    #[test]
    fn matches_horns_quaternion_solution() {
        for seed in 0..5 {
            let seatings = noisy_seatings(seed);
            let fit = LeastSquares::fit(&seatings).unwrap();
            let (rotation, translation) = horn(&seatings);
            let m = fit.matrix().unwrap();
            assert!((rotation_part(&m) - rotation).norm() < 1e-9, "{}", (rotation_part(&m) - rotation).norm());
            assert!((translation_part(&m) - translation).norm() < 1e-9);
            assert_eq!(fit.describe().sites, ["S0", "S1", "S2", "S3", "S4"]);
        }
    }

    #[test]
    fn refuses_empty_and_collinear_seatings_by_site() {
        assert!(matches!(LeastSquares::fit(&[]), Err(RegistrationError::NoTrainingSeatings { .. })));
        let line: Vec<_> = (0..3)
            .map(|i| TrainingSeating { site: format!("L{i}").into(), n: Vector3::new(i as f64 * 100.0, 0.0, 0.0), r: Vector3::new(0.0, i as f64 * 100.0, 0.0) })
            .collect();
        let err = LeastSquares::fit(&line).unwrap_err();
        assert!(err.to_string().contains("L0, L1, L2"), "{err}");
    }
}
