//! The closed-form least-squares rigid fit (the Kabsch 1976 problem) by Horn's unit
//! quaternion (Horn 1987), from the pairs' moments.

use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3};

use super::moments::PointMoments;
use super::symmetric_eigen::{middle_eigenvalue_clearly_above, symmetric_eigen, symmetric_eigenvalues3};
use super::{DEGENERACY_TOLERANCE_MM, GeometryError, rigid_from_parts};

/// The proper rigid transform T minimising Σ |to_i − T·from_i|²: [`rigid_fit`] on the
/// moments about the centroids, which need no centring (no digits cancel).
pub fn kabsch(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Result<Matrix4<f64>, GeometryError> {
    if from.len() != to.len() {
        return Err(GeometryError::LengthMismatch { left: from.len(), right: to.len() });
    }
    if from.len() < 3 {
        return Err(GeometryError::TooFewPoints { got: from.len(), needed: 3 });
    }
    if let Some(index) = from.iter().zip(to).position(|(a, b)| !(a.iter().chain(b.iter()).all(|v| v.is_finite()))) {
        return Err(GeometryError::NonFinite { index });
    }
    let count = from.len() as f64;
    let centroid_from = from.iter().sum::<Vector3<f64>>() / count;
    let centroid_to = to.iter().sum::<Vector3<f64>>() / count;
    rigid_fit(&PointMoments::from_pairs(centroid_from, centroid_to, from, to)?)
}

/// The proper rigid transform T minimising Σ |to_i − T·from_i|² over the pairs whose
/// moments are given. With the centred cross-covariance S = Σ from'·to'ᵀ, the rotation
/// is the unit quaternion of the largest eigenvalue of Horn's symmetric 4x4 matrix N(S)
/// (Horn 1987), never a reflection, and the translation maps the from centroid onto the
/// to centroid. Errors on fewer than 3 pairs, non-finite moments (index 0) and collinear
/// or coincident from or to points.
pub fn rigid_fit(moments: &PointMoments) -> Result<Matrix4<f64>, GeometryError> {
    if moments.count() < 3 {
        return Err(GeometryError::TooFewPoints { got: moments.count(), needed: 3 });
    }
    if !moments.is_finite() {
        return Err(GeometryError::NonFinite { index: 0 });
    }
    let count = moments.count() as f64;
    let (s, scatter_from, scatter_to) = moments.centred();
    let (mean_from, mean_to) = moments.mean_offsets();
    require_two_dimensional_spread(&scatter_from, count, &mean_from)?;
    require_two_dimensional_spread(&scatter_to, count, &mean_to)?;
    let (sxx, sxy, sxz, syx, syy, syz, szx, szy, szz) = (s[(0, 0)], s[(0, 1)], s[(0, 2)], s[(1, 0)], s[(1, 1)], s[(1, 2)], s[(2, 0)], s[(2, 1)], s[(2, 2)]);
    #[rustfmt::skip]
    let horn = Matrix4::new(
        sxx + syy + szz, syz - szy,        szx - sxz,         sxy - syx,
        syz - szy,       sxx - syy - szz,  sxy + syx,         szx + sxz,
        szx - sxz,       sxy + syx,        -sxx + syy - szz,  syz + szy,
        sxy - syx,       szx + sxz,        syz + szy,         -sxx - syy + szz,
    );
    let q = symmetric_eigen(&horn)?.vectors.column(0).into_owned();
    let rotation = UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().into_inner();
    let translation = (moments.origin_to() + mean_to) - rotation * (moments.origin_from() + mean_from);
    Ok(rigid_from_parts(&rotation, &translation))
}

/// Rounding floor of the centred scatter's eigenvalues, in units of ε times the trace of
/// the moments about their origin: the centring Σ a·aᵀ − (Σa)(Σa)ᵀ/n loses a few ε of
/// that trace, so an exactly collinear set shows a second eigenvalue of that size.
const SCATTER_ROUNDING: f64 = 64.0 * f64::EPSILON;

/// Collinear or coincident points leave the rotation about their line undetermined:
/// the RMS spread across the principal line must be above the tolerance, and the second
/// eigenvalue above the centring's rounding (`SCATTER_ROUNDING`), which the tolerance
/// alone sits below at board scale (an exactly collinear tilted line would pass it).
fn require_two_dimensional_spread(scatter: &Matrix3<f64>, count: f64, mean_offset: &Vector3<f64>) -> Result<(), GeometryError> {
    let about_origin = scatter.trace() + count * mean_offset.norm_squared();
    // Most sets are spread far beyond both floors, the larger at least 64 ε of the trace:
    // a bound passes them without the eigenvalues.
    let floor = (DEGENERACY_TOLERANCE_MM * DEGENERACY_TOLERANCE_MM * count).max(SCATTER_ROUNDING * about_origin);
    if middle_eigenvalue_clearly_above(scatter, floor) {
        return Ok(());
    }
    let values = symmetric_eigenvalues3(scatter)?;
    if (values[1] / count).sqrt() > DEGENERACY_TOLERANCE_MM && values[1] > SCATTER_ROUNDING * about_origin {
        Ok(())
    } else {
        Err(GeometryError::RankDeficient { singular_values: [values[0], values[1], values[2]] })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{apply, rotation_from_euler_zyx, rotation_part, translation_part};
    use crate::random::Stream;

    /// A uniformly distributed rotation: the unit quaternion of four standard normals.
    fn random_rotation(stream: &mut Stream) -> Matrix3<f64> {
        let q = Quaternion::new(stream.normal(), stream.normal(), stream.normal(), stream.normal());
        UnitQuaternion::new_normalize(q).to_rotation_matrix().into_inner()
    }

    /// A uniform rotation and a translation within ±1000 mm per axis.
    fn random_transform(stream: &mut Stream) -> Matrix4<f64> {
        let rotation = random_rotation(stream);
        rigid_from_parts(&rotation, &Vector3::from_fn(|_, _| stream.uniform() * 2000.0 - 1000.0))
    }

    /// The images of the points under a rigid transform.
    fn mapped(transform: &Matrix4<f64>, points: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        let (rotation, translation) = (rotation_part(transform), translation_part(transform));
        points.iter().map(|p| rotation * p + translation).collect()
    }

    /// The largest distance (mm) between fit·from_i and to_i.
    fn worst_error(fit: &Matrix4<f64>, from: &[Vector3<f64>], to: &[Vector3<f64>]) -> f64 {
        mapped(fit, from).iter().zip(to).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max)
    }

    /// The RMS distance (mm) of the points from their principal line, sqrt(λ₂ / n).
    fn spread(points: &[Vector3<f64>]) -> f64 {
        let (_, scatter, _) = PointMoments::from_pairs(points[0], points[0], points, points).unwrap().centred();
        (symmetric_eigenvalues3(&scatter).unwrap()[1] / points.len() as f64).sqrt()
    }

    #[test]
    fn recovers_a_known_transform_from_planar_points() {
        let truth = rigid_from_parts(&rotation_from_euler_zyx(-2.5, 0.7, 1.1), &Vector3::new(-800.0, 250.0, 40.0));
        let from: Vec<_> = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 400.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect();
        let to: Vec<_> = from.iter().map(|p| apply(&truth, p)).collect();
        let fit = kabsch(&from, &to).unwrap();
        assert!((fit - truth).norm() < 1e-9, "{}", (fit - truth).norm());
    }

    #[test]
    fn never_returns_a_reflection() {
        // Mirrored data: the best proper rotation, not the mirror.
        let from = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 0.0)];
        let to = from.map(|p| Vector3::new(-p.x, p.y, p.z));
        let fit = kabsch(&from, &to).unwrap();
        assert!((fit.fixed_view::<3, 3>(0, 0).determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_degenerate_sets() {
        let line: Vec<_> = (0..4).map(|i| Vector3::new(i as f64, 2.0 * i as f64, 0.0)).collect();
        assert!(matches!(kabsch(&line, &line), Err(GeometryError::RankDeficient { .. })));
        assert!(matches!(kabsch(&line[..2], &line[..2]), Err(GeometryError::TooFewPoints { .. })));
        assert!(matches!(kabsch(&line, &line[..3]), Err(GeometryError::LengthMismatch { .. })));
        let mut bad = line.clone();
        bad[2].z = f64::NAN;
        assert!(matches!(kabsch(&bad, &line), Err(GeometryError::NonFinite { index: 2 })));
    }

    #[test]
    fn exact_planar_sets_come_back_within_a_nanometre() {
        // The moments carry the rotation about a set's principal line at the scale of its
        // spread², so their rounding moves points by about ε·L²/spread (L ≈ 1000 mm):
        // 1e-9 mm holds from 1 mm of spread (all but about 0.1% of these draws), the bound
        // grows as 1/spread below.
        let mut stream = Stream::for_node(11, "kabsch-planar");
        for _ in 0..100_000 {
            let truth = random_transform(&mut stream);
            let count = 3 + stream.below(13) as usize;
            let from: Vec<_> = (0..count).map(|_| Vector3::new(stream.uniform() * 1500.0, stream.uniform() * 1000.0, 0.0)).collect();
            let to = mapped(&truth, &from);
            let error = worst_error(&kabsch(&from, &to).unwrap(), &from, &to);
            let bound = if error < 1e-9 { 1e-9 } else { 1e-9 / spread(&from) };
            assert!(error < bound, "{error:e} mm > {bound:e} mm for {from:?}");
        }
    }

    #[test]
    fn exactly_collinear_tilted_sets_are_refused_whatever_the_origin() {
        let mut stream = Stream::for_node(12, "kabsch-collinear");
        for case in 0..2000 {
            let start = Vector3::from_fn(|_, _| stream.uniform() * 1000.0);
            let direction = Vector3::new(stream.normal(), stream.normal(), stream.normal()).normalize();
            let from: Vec<Vector3<f64>> = (0..5).map(|_| start + direction * (stream.uniform() * 1000.0)).collect();
            let to = mapped(&random_transform(&mut stream), &from);
            assert!(matches!(kabsch(&from, &to), Err(GeometryError::RankDeficient { .. })), "case {case}: a line was fitted");
            let corner = PointMoments::from_pairs(Vector3::zeros(), Vector3::zeros(), &from, &to).unwrap();
            assert!(matches!(rigid_fit(&corner), Err(GeometryError::RankDeficient { .. })), "case {case}: a line was fitted about the corner");
        }
    }

    #[test]
    fn exact_near_collinear_sets_come_back_within_a_nanometre() {
        // 3-15 points along a 1000 mm line across the board, each 1-2 mm off it on
        // alternating sides: an RMS spread about the principal line of at least 0.75 mm
        // (checked on every tenth draw), so ε·L²/spread ≈ 3e-10 mm.
        let mut stream = Stream::for_node(11, "kabsch-near-collinear");
        for draw in 0..100_000 {
            let truth = random_transform(&mut stream);
            let count = 3 + stream.below(13) as usize;
            let angle = stream.uniform() * std::f64::consts::TAU;
            let (along, across) = (Vector3::new(angle.cos(), angle.sin(), 0.0), Vector3::new(-angle.sin(), angle.cos(), 0.0));
            let middle = Vector3::new(250.0 + stream.uniform() * 1000.0, 250.0 + stream.uniform() * 500.0, 0.0);
            let mut positions: Vec<f64> = (0..count).map(|_| stream.uniform() * 1000.0 - 500.0).collect();
            positions.sort_by(f64::total_cmp);
            let from: Vec<_> = positions
                .iter()
                .enumerate()
                .map(|(i, &s)| middle + along * s + across * ((1.0 + stream.uniform()) * if i % 2 == 0 { 1.0 } else { -1.0 }))
                .collect();
            let to = mapped(&truth, &from);
            let error = worst_error(&kabsch(&from, &to).unwrap(), &from, &to);
            assert!(error < 1e-9, "{error:e} mm for {from:?}");
            assert!(draw % 10 != 0 || spread(&from) > 0.75, "{from:?}");
        }
    }

    /// The spread check with the bound decides as the eigenvalues alone do, on sets from
    /// clearly planar to exactly collinear, with the spread across the line swept through
    /// both floors (the tolerance, and the centring's rounding far from the origin).
    #[test]
    fn the_spread_bound_passes_only_what_the_eigenvalues_pass() {
        let by_eigenvalues = |scatter: &Matrix3<f64>, count: f64, mean_offset: &Vector3<f64>| {
            let values = symmetric_eigenvalues3(scatter).unwrap();
            let about_origin = scatter.trace() + count * mean_offset.norm_squared();
            (values[1] / count).sqrt() > DEGENERACY_TOLERANCE_MM && values[1] > SCATTER_ROUNDING * about_origin
        };
        let mut stream = Stream::for_node(12, "kabsch-spread-bound");
        let (mut passed, mut refused) = (0, 0);
        for _ in 0..50_000 {
            let count = 3 + stream.below(13) as usize;
            let start = Vector3::from_fn(|_, _| stream.uniform() * 2000.0 - 1000.0);
            let direction = Vector3::new(stream.normal(), stream.normal(), stream.normal()).normalize();
            let across = direction.cross(&Vector3::new(stream.normal(), stream.normal(), stream.normal())).normalize();
            let offset = 10f64.powf(stream.uniform() * 16.0 - 13.0);
            let points: Vec<Vector3<f64>> =
                (0..count).map(|i| start + direction * (stream.uniform() * 1000.0) + across * (offset * if i % 2 == 0 { 1.0 } else { -1.0 })).collect();
            let origin = if stream.uniform() < 0.5 { points[0] } else { Vector3::from_fn(|_, _| stream.uniform() * 1e5) };
            let moments = PointMoments::from_pairs(origin, origin, &points, &points).unwrap();
            let (_, scatter, _) = moments.centred();
            let (mean_offset, _) = moments.mean_offsets();
            let expected = by_eigenvalues(&scatter, count as f64, &mean_offset);
            assert_eq!(require_two_dimensional_spread(&scatter, count as f64, &mean_offset).is_ok(), expected, "{points:?} about {origin:?}");
            if expected { passed += 1 } else { refused += 1 }
        }
        // Both outcomes are well represented.
        assert!(passed > 10_000 && refused > 10_000, "{passed} passed, {refused} refused");
    }

    #[test]
    fn summed_moments_fit_as_kabsch_does() {
        let mut stream = Stream::for_node(11, "kabsch-moments");
        let mut worst = [0.0f64; 3];
        for _ in 0..2000 {
            let truth = random_transform(&mut stream);
            let count = 6 + stream.below(10) as usize;
            let from: Vec<_> = (0..count).map(|_| Vector3::new(stream.uniform() * 1500.0, stream.uniform() * 1000.0, 0.0)).collect();
            let noise = |stream: &mut Stream| Vector3::from_fn(|_, _| stream.normal() * 0.1);
            let to: Vec<_> = mapped(&truth, &from).iter().map(|p| p + noise(&mut stream)).collect();
            // One origin per space, as a caller summing per-site moments would share it.
            let (origin_from, origin_to) = (from[0], to[0]);
            let whole = PointMoments::from_pairs(origin_from, origin_to, &from, &to).unwrap();
            let half = count / 2;
            let first = PointMoments::from_pairs(origin_from, origin_to, &from[..half], &to[..half]).unwrap();
            let second = PointMoments::from_pairs(origin_from, origin_to, &from[half..], &to[half..]).unwrap();
            let sum = first + second;
            assert_eq!((sum.count(), sum.origin_from(), sum.origin_to()), (count, origin_from, origin_to));
            let (whole_s, whole_from, whole_to) = whole.centred();
            let (sum_s, sum_from, sum_to) = sum.centred();
            let relative = |a: Matrix3<f64>, b: Matrix3<f64>| (a - b).norm() / a.norm();
            worst[0] = worst[0].max(relative(whole_s, sum_s).max(relative(whole_from, sum_from)).max(relative(whole_to, sum_to)));
            let per_pair: PointMoments = (0..count).map(|i| PointMoments::from_pairs(origin_from, origin_to, &from[i..=i], &to[i..=i]).unwrap()).sum();
            let reference = mapped(&kabsch(&from, &to).unwrap(), &from);
            let distance =
                |moments: &PointMoments| mapped(&rigid_fit(moments).unwrap(), &from).iter().zip(&reference).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
            worst[1] = worst[1].max(distance(&whole)).max(distance(&sum)).max(distance(&per_pair));
            // Moments about other origins, shifted back or added about the left's origins.
            let far = PointMoments::from_pairs(Vector3::new(-200.0, 900.0, 5.0), Vector3::zeros(), &from[half..], &to[half..]).unwrap();
            worst[2] = worst[2].max(distance(&(first + far))).max(distance(&whole.about(Vector3::zeros(), Vector3::zeros())));
        }
        assert!(worst[0] < 1e-14 && worst[1] < 5e-12 && worst[2] < 1e-11, "{worst:?}");
    }

    #[test]
    fn moments_errors_name_the_problem() {
        let (from, to) = ([Vector3::new(0.0, 0.0, 0.0), Vector3::new(100.0, 0.0, 0.0), Vector3::new(0.0, 100.0, 0.0)], [Vector3::zeros(); 3]);
        let origin = Vector3::zeros();
        assert!(matches!(PointMoments::from_pairs(origin, origin, &from, &to[..2]), Err(GeometryError::LengthMismatch { left: 3, right: 2 })));
        let two = PointMoments::from_pairs(origin, origin, &from[..2], &from[..2]).unwrap();
        assert!(matches!(rigid_fit(&two), Err(GeometryError::TooFewPoints { got: 2, needed: 3 })));
        assert!(matches!(rigid_fit(&PointMoments::empty(origin, origin)), Err(GeometryError::TooFewPoints { got: 0, .. })));
        let mut bad = from;
        bad[1].y = f64::INFINITY;
        assert!(matches!(PointMoments::from_pairs(origin, origin, &bad, &from), Err(GeometryError::NonFinite { index: 1 })));
        assert!(matches!(PointMoments::from_pairs(Vector3::from_element(f64::NAN), origin, &from, &from), Err(GeometryError::NonFinite { index: 0 })));
        // Finite points whose products overflow.
        let huge = from.map(|p| p * 1e305);
        let overflowing = PointMoments::from_pairs(origin, origin, &huge, &huge).unwrap();
        assert!(matches!(rigid_fit(&overflowing), Err(GeometryError::NonFinite { index: 0 })));
        // Collinear on either side.
        let line = from.map(|p| Vector3::new(p.x + p.y, 0.0, 0.0));
        assert!(matches!(rigid_fit(&PointMoments::from_pairs(origin, origin, &from, &line).unwrap()), Err(GeometryError::RankDeficient { .. })));
        assert!(matches!(rigid_fit(&PointMoments::from_pairs(origin, origin, &line, &from).unwrap()), Err(GeometryError::RankDeficient { .. })));
        assert!(rigid_fit(&PointMoments::from_pairs(origin, origin, &from, &from).unwrap()).is_ok());
    }
}
