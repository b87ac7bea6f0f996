//! The first and second moments of point pairs, everything the least-squares rigid fit
//! reads from its data: fits of many subsets sum the moments of their parts instead of
//! re-reading the points.

use std::iter::Sum;
use std::ops::{Add, AddAssign};

use nalgebra::{Matrix3, Vector3};

use super::GeometryError;

/// Count, sums and sums of outer products of pairs (a, b) = (from − origin_from,
/// to − origin_to). The origins keep the sums small: the centred scatter is
/// Σ a·aᵀ − (Σa)(Σa)ᵀ/n, which loses about ε·Σ|a|² to rounding, so an origin near the
/// points (a site of the set, a corner of the board) keeps it accurate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMoments {
    origin_from: Vector3<f64>,
    origin_to: Vector3<f64>,
    count: usize,
    sum_from: Vector3<f64>,
    sum_to: Vector3<f64>,
    /// Σ a·bᵀ.
    from_to: Matrix3<f64>,
    /// Σ a·aᵀ.
    from_from: Matrix3<f64>,
    /// Σ b·bᵀ.
    to_to: Matrix3<f64>,
}

impl PointMoments {
    /// No pairs: the identity of `+`, whatever the origins.
    pub fn empty(origin_from: Vector3<f64>, origin_to: Vector3<f64>) -> PointMoments {
        PointMoments {
            origin_from,
            origin_to,
            count: 0,
            sum_from: Vector3::zeros(),
            sum_to: Vector3::zeros(),
            from_to: Matrix3::zeros(),
            from_from: Matrix3::zeros(),
            to_to: Matrix3::zeros(),
        }
    }

    /// The moments of the pairs (from_i, to_i) about the two origins. Errors on slices of
    /// different lengths and on the first pair whose offset from its origin is not
    /// finite (a non-finite coordinate or origin).
    pub fn from_pairs(origin_from: Vector3<f64>, origin_to: Vector3<f64>, from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Result<PointMoments, GeometryError> {
        if from.len() != to.len() {
            return Err(GeometryError::LengthMismatch { left: from.len(), right: to.len() });
        }
        // Accumulated in plain arrays, which stay cheap per pair in unoptimised builds too.
        let (mut sum_from, mut sum_to) = ([0.0; 3], [0.0; 3]);
        let (mut from_to, mut from_from, mut to_to) = ([[0.0; 3]; 3], [[0.0; 3]; 3], [[0.0; 3]; 3]);
        for (index, (p, q)) in from.iter().zip(to).enumerate() {
            let a: [f64; 3] = std::array::from_fn(|k| p[k] - origin_from[k]);
            let b: [f64; 3] = std::array::from_fn(|k| q[k] - origin_to[k]);
            if !a.iter().chain(&b).all(|v| v.is_finite()) {
                return Err(GeometryError::NonFinite { index });
            }
            for i in 0..3 {
                sum_from[i] += a[i];
                sum_to[i] += b[i];
                for j in 0..3 {
                    from_to[i][j] += a[i] * b[j];
                    from_from[i][j] += a[i] * a[j];
                    to_to[i][j] += b[i] * b[j];
                }
            }
        }
        let matrix = |m: [[f64; 3]; 3]| Matrix3::from_fn(|i, j| m[i][j]);
        Ok(PointMoments {
            origin_from,
            origin_to,
            count: from.len(),
            sum_from: sum_from.into(),
            sum_to: sum_to.into(),
            from_to: matrix(from_to),
            from_from: matrix(from_from),
            to_to: matrix(to_to),
        })
    }

    /// The same moments about other origins, by the parallel-axis shift (exact but for
    /// rounding).
    pub fn about(&self, origin_from: Vector3<f64>, origin_to: Vector3<f64>) -> PointMoments {
        if origin_from == self.origin_from && origin_to == self.origin_to {
            return *self;
        }
        // a' = a + da, b' = b + db: Σa'b'ᵀ = Σabᵀ + da·(Σb)ᵀ + (Σa)·dbᵀ + n·da·dbᵀ.
        let (da, db) = (self.origin_from - origin_from, self.origin_to - origin_to);
        let n = self.count as f64;
        let cross = |sa: &Vector3<f64>, sb: &Vector3<f64>, m: &Matrix3<f64>, da: &Vector3<f64>, db: &Vector3<f64>| {
            m + da * sb.transpose() + sa * db.transpose() + da * db.transpose() * n
        };
        PointMoments {
            origin_from,
            origin_to,
            count: self.count,
            sum_from: self.sum_from + da * n,
            sum_to: self.sum_to + db * n,
            from_to: cross(&self.sum_from, &self.sum_to, &self.from_to, &da, &db),
            from_from: cross(&self.sum_from, &self.sum_from, &self.from_from, &da, &da),
            to_to: cross(&self.sum_to, &self.sum_to, &self.to_to, &db, &db),
        }
    }

    pub fn count(&self) -> usize {
        self.count
    }

    pub fn origin_from(&self) -> Vector3<f64> {
        self.origin_from
    }

    pub fn origin_to(&self) -> Vector3<f64> {
        self.origin_to
    }

    /// The centroids of the from and the to points, as offsets from their origins.
    pub(crate) fn mean_offsets(&self) -> (Vector3<f64>, Vector3<f64>) {
        let n = self.count as f64;
        (self.sum_from / n, self.sum_to / n)
    }

    /// The cross-covariance and the two scatter matrices about the centroids, in that
    /// order.
    pub(crate) fn centred(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let n = self.count as f64;
        let centre = |m: &Matrix3<f64>, sa: &Vector3<f64>, sb: &Vector3<f64>| m - sa * (sb / n).transpose();
        (
            centre(&self.from_to, &self.sum_from, &self.sum_to),
            centre(&self.from_from, &self.sum_from, &self.sum_from),
            centre(&self.to_to, &self.sum_to, &self.sum_to),
        )
    }

    /// Whether every origin and moment is finite (sums can overflow).
    pub(crate) fn is_finite(&self) -> bool {
        [self.origin_from, self.origin_to, self.sum_from, self.sum_to].iter().flat_map(|v| v.iter()).all(|v| v.is_finite())
            && [self.from_to, self.from_from, self.to_to].iter().flat_map(|m| m.iter()).all(|v| v.is_finite())
    }
}

/// The moments of both sets of pairs, about the left operand's origins (the right one is
/// shifted when its origins differ; share the origins to keep sums exact). An empty
/// operand adds nothing.
impl Add for PointMoments {
    type Output = PointMoments;

    fn add(mut self, other: PointMoments) -> PointMoments {
        self += &other;
        self
    }
}

impl AddAssign for PointMoments {
    fn add_assign(&mut self, other: PointMoments) {
        *self += &other;
    }
}

/// In place: a fit that sums many parts copies none of them.
impl AddAssign<&PointMoments> for PointMoments {
    fn add_assign(&mut self, other: &PointMoments) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *other;
            return;
        }
        let moved;
        let other = if other.origin_from == self.origin_from && other.origin_to == self.origin_to {
            other
        } else {
            moved = other.about(self.origin_from, self.origin_to);
            &moved
        };
        self.count += other.count;
        self.sum_from += other.sum_from;
        self.sum_to += other.sum_to;
        self.from_to += other.from_to;
        self.from_from += other.from_from;
        self.to_to += other.to_to;
    }
}

/// The moments of all the parts, about the first non-empty part's origins.
impl Sum for PointMoments {
    fn sum<I: Iterator<Item = PointMoments>>(parts: I) -> PointMoments {
        parts.fold(PointMoments::empty(Vector3::zeros(), Vector3::zeros()), Add::add)
    }
}

impl<'a> Sum<&'a PointMoments> for PointMoments {
    fn sum<I: Iterator<Item = &'a PointMoments>>(parts: I) -> PointMoments {
        let mut total = PointMoments::empty(Vector3::zeros(), Vector3::zeros());
        for part in parts {
            total += part;
        }
        total
    }
}
