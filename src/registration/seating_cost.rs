//! The cost E of eq. (9) over a fixed set of seatings, for any affine map q̂ = A·p + b,
//! evaluated in O(1) from centred sufficient statistics: with p = p̄ + p', q = q̄ + q',
//! E = Σ|q'|² − 2 tr(A·C) + tr(A·S·Aᵀ) + n·|q̄ − A·p̄ − b|², C = Σ p'q'ᵀ, S = Σ p'p'ᵀ.
//! Centring keeps the cancellation small (about 1e-16 of Σ|q'|²).

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::training::TrainingSeating;
use crate::geometry::apply;

#[derive(Debug, Clone, PartialEq)]
pub struct SeatingCost {
    count: f64,
    mean_r: Vector3<f64>,
    mean_n: Vector3<f64>,
    scatter_r: Matrix3<f64>,
    cross: Matrix3<f64>,
    sum_squares_n: f64,
}

impl SeatingCost {
    /// The statistics of the seatings; `None` when there are none.
    pub fn new(seatings: &[TrainingSeating]) -> Option<SeatingCost> {
        if seatings.is_empty() {
            return None;
        }
        let count = seatings.len() as f64;
        let mean_r = seatings.iter().map(|s| s.r).sum::<Vector3<f64>>() / count;
        let mean_n = seatings.iter().map(|s| s.n).sum::<Vector3<f64>>() / count;
        let mut cost = SeatingCost { count, mean_r, mean_n, scatter_r: Matrix3::zeros(), cross: Matrix3::zeros(), sum_squares_n: 0.0 };
        for s in seatings {
            let (p, q) = (s.r - mean_r, s.n - mean_n);
            cost.scatter_r += p * p.transpose();
            cost.cross += p * q.transpose();
            cost.sum_squares_n += q.norm_squared();
        }
        Some(cost)
    }

    pub fn count(&self) -> usize {
        self.count as usize
    }

    /// The centroid of the R readings.
    pub fn mean_r(&self) -> &Vector3<f64> {
        &self.mean_r
    }

    /// E for q̂ = a·p + b. May round to a tiny negative number at an exact fit.
    pub fn at(&self, a: &Matrix3<f64>, b: &Vector3<f64>) -> f64 {
        let rows = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
        self.at_rows(&rows, &[b.x, b.y, b.z])
    }

    /// `at` on plain row arrays: the annealing's inner loop, written out so it stays
    /// fast without optimisation too.
    pub fn at_rows(&self, a: &[[f64; 3]; 3], b: &[f64; 3]) -> f64 {
        let (s, c) = (&self.scatter_r, &self.cross);
        let mut quadratic = 0.0;
        let mut linear = 0.0;
        let mut offset_squared = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                // (A·S)_ij · A_ij summed is tr(A S Aᵀ); A_ij · C_ji summed is tr(A C).
                let a_s = a[i][0] * s[(0, j)] + a[i][1] * s[(1, j)] + a[i][2] * s[(2, j)];
                quadratic += a_s * a[i][j];
                linear += a[i][j] * c[(j, i)];
            }
            let offset = self.mean_n[i] - (a[i][0] * self.mean_r.x + a[i][1] * self.mean_r.y + a[i][2] * self.mean_r.z) - b[i];
            offset_squared += offset * offset;
        }
        self.sum_squares_n - 2.0 * linear + quadratic + self.count * offset_squared
    }
}

/// E of eq. (9) summed point by point: the reference the fast form is checked against,
/// and the value reported.
pub fn direct_cost(matrix: &Matrix4<f64>, seatings: &[TrainingSeating]) -> f64 {
    seatings.iter().map(|s| (s.n - apply(matrix, &s.r)).norm_squared()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rotation_from_euler_zyx, rotation_part, translation_part};
    use crate::random::Stream;

    #[test]
    fn fast_cost_matches_the_direct_sum() {
        let mut stream = Stream::for_node(3, "seating-cost");
        let seatings: Vec<_> = (0..25)
            .map(|i| {
                let n = Vector3::new(stream.uniform() * 750.0, stream.uniform() * 525.0, 0.0);
                let r = Vector3::new(n.y - 790.0, -n.x + 100.0, 12.0) + Vector3::new(stream.normal(), stream.normal(), stream.normal()) * 0.1;
                TrainingSeating { site: format!("S{}", i % 5), n, r }
            })
            .collect();
        let cost = SeatingCost::new(&seatings).unwrap();
        let mut m = rigid_from_parts(&rotation_from_euler_zyx(0.001, -0.002, -std::f64::consts::FRAC_PI_2), &Vector3::new(100.0, 790.0, -12.0));
        m[(0, 1)] += 1e-4; // not a rotation: the form holds for any affine map
        let fast = cost.at(&rotation_part(&m), &translation_part(&m));
        let direct = direct_cost(&m, &seatings);
        assert!((fast - direct).abs() < 1e-9 * direct.max(1.0), "{fast} {direct}");
        assert_eq!(cost.count(), 25);
        assert!(SeatingCost::new(&[]).is_none());
    }
}
