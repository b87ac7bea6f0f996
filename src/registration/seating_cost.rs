//! The cost E of eq. (9) over a fixed set of seatings, for any affine map q̂ = A·p + b,
//! evaluated in O(1) from centred sufficient statistics: with p = p̄ + p', q = q̄ + q',
//! E = Σ|q'|² − 2 tr(A·C) + tr(A·S·Aᵀ) + n·|q̄ − A·p̄ − b|², C = Σ p'q'ᵀ, S = Σ p'p'ᵀ.
//! Centring keeps the cancellation small (about 1e-16 of Σ|q'|²).

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::training::TrainingSeating;
use crate::geometry::lanes::{Lanes, Rows};
use crate::geometry::{EXACT_ROTATION_DEFECT, apply, orthogonality_defect};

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
        let (mut scatter_r, mut cross, mut sum_squares_n) = (Matrix3::zeros(), Matrix3::zeros(), 0.0);
        for s in seatings {
            let (p, q) = (s.r - mean_r, s.n - mean_n);
            scatter_r += p * p.transpose();
            cross += p * q.transpose();
            sum_squares_n += q.norm_squared();
        }
        Some(SeatingCost { count, mean_r, mean_n, scatter_r, cross, sum_squares_n })
    }

    pub fn count(&self) -> usize {
        self.count as usize
    }

    /// The centroid of the R readings.
    pub fn mean_r(&self) -> &Vector3<f64> {
        &self.mean_r
    }

    /// E for any affine map q̂ = a·p + b: the general form of the module's formula, which
    /// the tests check against the direct sum. May round to a tiny negative number.
    #[cfg(test)]
    pub fn at(&self, a: &Matrix3<f64>, b: &Vector3<f64>) -> f64 {
        let offset = self.mean_n - a * self.mean_r - b;
        self.sum_squares_n - 2.0 * (a * self.cross).trace() + (a * self.scatter_r * a.transpose()).trace() + self.count * offset.norm_squared()
    }

    /// E as a function of a modifier (R, t) applied after `base`, q̂ = base·(R·p + t):
    /// the annealing's inner loop (eq. (10)). A base whose 3x3 block is a rotation (to
    /// `EXACT_ROTATION_DEFECT`, as every three-point and least-squares fit is) gets the
    /// shorter rigid form; the element-wise mean of eq. (6) is not one.
    pub fn after(&self, base: &Matrix4<f64>) -> ModifierCost {
        let b_r = base.fixed_view::<3, 3>(0, 0).into_owned();
        let b_t = base.fixed_view::<3, 1>(0, 3).into_owned();
        let rows = |m: &Matrix3<f64>| std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
        let array = |v: Vector3<f64>| [v.x, v.y, v.z];
        let cross = rows(&(self.cross * b_r).transpose());
        let mean_r = array(self.mean_r);
        if orthogonality_defect(&b_r) <= EXACT_ROTATION_DEFECT {
            return ModifierCost::Rigid(RigidModifierCost {
                cross,
                mean_r,
                target: array(b_r.transpose() * (self.mean_n - b_t)),
                count: self.count,
                constant: self.sum_squares_n + self.scatter_r.trace(),
            });
        }
        ModifierCost::General(GeneralModifierCost {
            base_rows: rows(&b_r),
            gram: rows(&(b_r.transpose() * b_r)),
            cross,
            scatter_r: rows(&self.scatter_r),
            mean_r,
            target: array(self.mean_n - b_t),
            count: self.count,
            sum_squares_n: self.sum_squares_n,
        })
    }
}

/// E of eq. (9) for q̂ = B·(R·p + t) with the base B fixed, as a function of the
/// modifier's rotation rows `r` and translation `t`, at `L` modifiers at once (lane by
/// lane the scalar arithmetic).
pub trait ModifierEnergy {
    /// May round to a tiny negative number at an exact fit.
    fn at<const L: usize>(&self, r: &Rows<L>, t: &[Lanes<L>; 3]) -> Lanes<L>;
}

/// E after a base, in the form its block allows.
// Made once per walk and matched at once: boxing the larger form would only add an
// allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ModifierCost {
    Rigid(RigidModifierCost),
    General(GeneralModifierCost),
}

/// For a rotation B_R, |B_R·x| = |x| and |R·p'| = |p'|, so
/// E = Σ|q'|² + tr S − 2 Σ R_ij K_ij + n·|B_Rᵀ(q̄ − B_t) − R·p̄ − t|² with K = (C·B_R)ᵀ: a
/// third of the general form's arithmetic.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidModifierCost {
    cross: [[f64; 3]; 3],
    mean_r: [f64; 3],
    target: [f64; 3],
    count: f64,
    constant: f64,
}

/// For any base: tr(A·C) = Σ R_ij K_ij for A = B_R·R and K = (C·B_R)ᵀ,
/// tr(A·S·Aᵀ) = Σ G_ij (R·S·Rᵀ)_ij for G = B_Rᵀ·B_R, and the offset is
/// (q̄ − B_t) − B_R·(R·p̄ + t). Plain rows, written out so the terms are independent and
/// the loop stays fast without optimisation too.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralModifierCost {
    base_rows: [[f64; 3]; 3],
    gram: [[f64; 3]; 3],
    cross: [[f64; 3]; 3],
    scatter_r: [[f64; 3]; 3],
    mean_r: [f64; 3],
    target: [f64; 3],
    count: f64,
    sum_squares_n: f64,
}

/// u·v for a row of lanes and a fixed vector.
#[inline(always)]
fn dot<const L: usize>(u: &[Lanes<L>; 3], v: &[f64; 3]) -> Lanes<L> {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// u·v for two rows of lanes.
#[inline(always)]
fn dot_lanes<const L: usize>(u: &[Lanes<L>; 3], v: &[Lanes<L>; 3]) -> Lanes<L> {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// Σ R_ij K_ij.
#[inline(always)]
fn linear<const L: usize>(r: &Rows<L>, k: &[[f64; 3]; 3]) -> Lanes<L> {
    dot(&r[0], &k[0]) + dot(&r[1], &k[1]) + dot(&r[2], &k[2])
}

impl ModifierEnergy for RigidModifierCost {
    #[inline(always)]
    fn at<const L: usize>(&self, r: &Rows<L>, t: &[Lanes<L>; 3]) -> Lanes<L> {
        let offset: [Lanes<L>; 3] = std::array::from_fn(|i| self.target[i] - dot(&r[i], &self.mean_r) - t[i]);
        self.constant - 2.0 * linear(r, &self.cross) + self.count * dot_lanes(&offset, &offset)
    }
}

impl ModifierEnergy for GeneralModifierCost {
    #[inline(always)]
    fn at<const L: usize>(&self, r: &Rows<L>, t: &[Lanes<L>; 3]) -> Lanes<L> {
        let (s, g, b) = (&self.scatter_r, &self.gram, &self.base_rows);
        // P = R·S, then the upper half of the symmetric R·S·Rᵀ.
        let p: Rows<L> = std::array::from_fn(|i| std::array::from_fn(|j| r[i][0] * s[0][j] + r[i][1] * s[1][j] + r[i][2] * s[2][j]));
        let m = |i: usize, j: usize| dot_lanes(&p[i], &r[j]);
        let quadratic = g[0][0] * m(0, 0) + g[1][1] * m(1, 1) + g[2][2] * m(2, 2) + 2.0 * (g[0][1] * m(0, 1) + g[0][2] * m(0, 2) + g[1][2] * m(1, 2));
        let moved: [Lanes<L>; 3] = std::array::from_fn(|i| dot(&r[i], &self.mean_r) + t[i]);
        let offset: [Lanes<L>; 3] = std::array::from_fn(|i| self.target[i] - dot(&moved, &b[i]));
        self.sum_squares_n - 2.0 * linear(r, &self.cross) + quadratic + self.count * dot_lanes(&offset, &offset)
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
                TrainingSeating { site: format!("S{}", i % 5).into(), n, r }
            })
            .collect();
        let cost = SeatingCost::new(&seatings).unwrap();
        let mut m = rigid_from_parts(&rotation_from_euler_zyx(0.001, -0.002, -std::f64::consts::FRAC_PI_2), &Vector3::new(100.0, 790.0, -12.0));
        m[(0, 1)] += 1e-4; // not a rotation: the form holds for any affine map
        let fast = cost.at(&rotation_part(&m), &translation_part(&m));
        let direct = direct_cost(&m, &seatings);
        assert!((fast - direct).abs() < 1e-9 * direct.max(1.0), "{fast} {direct}");
        // The same cost as a modifier after m, in the general form, and after a rigid
        // base in the rigid form.
        let modifier = rigid_from_parts(&rotation_from_euler_zyx(2e-4, -1e-4, 3e-4), &Vector3::new(0.05, -0.02, 0.01));
        let rows = |r: &Matrix3<f64>| std::array::from_fn(|i| std::array::from_fn(|j| Lanes([r[(i, j)]])));
        let t = translation_part(&modifier);
        let (r, t) = (rows(&rotation_part(&modifier)), [Lanes([t.x]), Lanes([t.y]), Lanes([t.z])]);
        let rigid = rigid_from_parts(&rotation_from_euler_zyx(0.001, -0.002, -std::f64::consts::FRAC_PI_2), &Vector3::new(100.2, 789.9, -12.0));
        for (base, form_is_rigid) in [(m, false), (rigid, true)] {
            let after = match cost.after(&base) {
                ModifierCost::Rigid(c) if form_is_rigid => c.at(&r, &t).0[0],
                ModifierCost::General(c) if !form_is_rigid => c.at(&r, &t).0[0],
                other => panic!("{other:?} for a base that is rigid: {form_is_rigid}"),
            };
            let direct = direct_cost(&(base * modifier), &seatings);
            assert!((after - direct).abs() < 1e-9 * direct.max(1.0), "{after} {direct}");
        }
        assert_eq!(cost.count(), 25);
        assert!(SeatingCost::new(&[]).is_none());
    }
}
