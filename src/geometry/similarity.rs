//! The least-squares similarity transform (Umeyama 1991): rotation, translation and one
//! scale factor. regpipe fits rigid transforms only; the similarity's scale is what tells
//! a file written in other units (metres, inches) from a registration problem.

use nalgebra::{Matrix3, Vector3};

use super::kabsch::rigid_fit;
use super::moments::PointMoments;
use super::{GeometryError, rotation_part};

/// `to ≈ scale · rotation · from + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    pub scale: f64,
    /// Proper (determinant +1), never a reflection.
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Similarity {
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.scale * (self.rotation * p) + self.translation
    }
}

/// The similarity minimising Σ |to_i − (s·R·from_i + t)|² (Umeyama 1991, Theorem; eqs.
/// (40)-(42) there): with the centred cross-covariance Σ = (1/n) Σ to'·from'ᵀ = U·D·Vᵀ
/// and S = diag(1, 1, det U · det V), R = U·S·Vᵀ, s = tr(D·S) / σ²_from and
/// t = μ_to − s·R·μ_from. Collinear points still give their scale (the rotation about
/// their line is then arbitrary). Errors on fewer than 2 pairs, unequal lengths,
/// non-finite coordinates and `from` points that all coincide (σ²_from = 0).
pub fn umeyama(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Result<Similarity, GeometryError> {
    if from.len() != to.len() {
        return Err(GeometryError::LengthMismatch { left: from.len(), right: to.len() });
    }
    if from.len() < 2 {
        return Err(GeometryError::TooFewPoints { got: from.len(), needed: 2 });
    }
    if let Some(index) = from.iter().zip(to).position(|(a, b)| !(a.iter().chain(b.iter()).all(|v| v.is_finite()))) {
        return Err(GeometryError::NonFinite { index });
    }
    let count = from.len() as f64;
    let mean_from = from.iter().sum::<Vector3<f64>>() / count;
    let mean_to = to.iter().sum::<Vector3<f64>>() / count;
    let variance_from = from.iter().map(|a| (a - mean_from).norm_squared()).sum::<f64>() / count;
    if variance_from.sqrt() <= super::DEGENERACY_TOLERANCE_MM {
        return Err(GeometryError::Coincident { first: 0, second: 1, distance_mm: variance_from.sqrt() });
    }
    // R does not depend on s (Umeyama's R = U·S·Vᵀ is the rigid fit's), so it is Horn's
    // unit quaternion of the rigid fit, accurate to rounding at board scale; then
    // s = tr(D·S) / σ²_from = Σ to'·(R·from') / Σ |from'|² (eq. (42) there).
    let moments = PointMoments::from_pairs(mean_from, mean_to, from, to)?;
    let rotation = match rigid_fit(&moments) {
        Ok(rigid) => rotation_part(&rigid),
        // Collinear points: any rotation that aligns the lines; the scale is still theirs.
        Err(GeometryError::RankDeficient { .. }) => line_rotation(from, to, &mean_from, &mean_to)?,
        Err(e) => return Err(e),
    };
    let projected: f64 = from.iter().zip(to).map(|(a, b)| (b - mean_to).dot(&(rotation * (a - mean_from)))).sum::<f64>() / count;
    let scale = projected / variance_from;
    if !scale.is_finite() {
        return Err(GeometryError::NonFinite { index: 0 });
    }
    Ok(Similarity { scale, rotation, translation: mean_to - scale * (rotation * mean_from) })
}

/// Umeyama's R = U·S·Vᵀ of the centred cross-covariance, for point sets whose rigid fit is
/// undetermined (collinear): S = diag(1, 1, det U · det V) keeps it proper.
fn line_rotation(from: &[Vector3<f64>], to: &[Vector3<f64>], mean_from: &Vector3<f64>, mean_to: &Vector3<f64>) -> Result<Matrix3<f64>, GeometryError> {
    let covariance: Matrix3<f64> = from.iter().zip(to).map(|(a, b)| (b - mean_to) * (a - mean_from).transpose()).sum();
    let svd = covariance.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { return Err(GeometryError::NoConvergence) };
    let sign = if u.determinant() * v_t.determinant() < 0.0 { -1.0 } else { 1.0 };
    Ok(u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, sign)) * v_t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Stream;
    use nalgebra::{Quaternion, UnitQuaternion};

    fn random_rotation(stream: &mut Stream) -> Matrix3<f64> {
        let q = Quaternion::new(stream.normal(), stream.normal(), stream.normal(), stream.normal());
        UnitQuaternion::new_normalize(q).to_rotation_matrix().into_inner()
    }

    fn random_similarity(stream: &mut Stream, scale: f64) -> Similarity {
        Similarity { scale, rotation: random_rotation(stream), translation: Vector3::from_fn(|_, _| stream.uniform() * 2000.0 - 1000.0) }
    }

    fn assert_recovers(truth: &Similarity, from: &[Vector3<f64>]) {
        let to: Vec<_> = from.iter().map(|p| truth.apply(p)).collect();
        let fit = umeyama(from, &to).unwrap();
        assert!((fit.scale - truth.scale).abs() < 1e-9 * truth.scale, "scale {} against {}", fit.scale, truth.scale);
        assert!((fit.rotation - truth.rotation).abs().max() < 1e-9, "{}\n{}", fit.rotation, truth.rotation);
        // t = μ_to − s·R·μ_from carries the rotation's rounding at the size of the images.
        let size = to.iter().map(|p| p.norm()).fold(truth.translation.norm(), f64::max).max(1.0);
        assert!((fit.translation - truth.translation).abs().max() < 1e-9 * size, "{} against {}", fit.translation, truth.translation);
        assert!((fit.rotation.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn known_similarities_come_back() {
        let mut stream = Stream::for_node(19, "umeyama-known");
        for scale in [1.0, 1.0006, 1000.0, 1e-3, 25.4, 1.0 / 25.4, 0.5, 3.0] {
            for _ in 0..200 {
                let truth = random_similarity(&mut stream, scale);
                let count = 3 + stream.below(12) as usize;
                let spatial: Vec<_> = (0..count).map(|_| Vector3::from_fn(|_, _| stream.uniform() * 1000.0 - 500.0)).collect();
                assert_recovers(&truth, &spatial);
                // A breadboard: every site at one height.
                let planar: Vec<_> = (0..count).map(|_| Vector3::new(stream.uniform() * 750.0, stream.uniform() * 525.0, 11.0)).collect();
                assert_recovers(&truth, &planar);
            }
        }
    }

    #[test]
    fn the_scale_of_a_hand_made_case() {
        // A unit square doubled and shifted: s = 2, R = I, t = (10, 0, 0).
        let from = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0), Vector3::new(1.0, 1.0, 0.0)];
        let to = from.map(|p| 2.0 * p + Vector3::new(10.0, 0.0, 0.0));
        let fit = umeyama(&from, &to).unwrap();
        assert!((fit.scale - 2.0).abs() < 1e-15 && (fit.rotation - Matrix3::identity()).norm() < 1e-15);
        assert!((fit.translation - Vector3::new(10.0, 0.0, 0.0)).norm() < 1e-14);
        // Collinear points keep their scale.
        let line = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(3.0, 0.0, 0.0)];
        assert!((umeyama(&line, &line.map(|p| p * 1000.0)).unwrap().scale - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn mirrored_points_get_a_rotation_not_a_reflection() {
        let from = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 0.0)];
        let to = from.map(|p| Vector3::new(-p.x, p.y, p.z));
        let fit = umeyama(&from, &to).unwrap();
        assert!((fit.rotation.determinant() - 1.0).abs() < 1e-12);
        assert!(fit.scale < 1.0, "a mirror fits worse than it spreads: {}", fit.scale);
    }

    #[test]
    fn refuses_what_has_no_scale() {
        let one = [Vector3::new(1.0, 2.0, 3.0)];
        assert!(matches!(umeyama(&one, &one), Err(GeometryError::TooFewPoints { got: 1, needed: 2 })));
        let same = [Vector3::new(1.0, 2.0, 3.0); 3];
        assert!(matches!(umeyama(&same, &[Vector3::zeros(), Vector3::x(), Vector3::y()]), Err(GeometryError::Coincident { .. })));
        assert!(matches!(umeyama(&same, &same[..2]), Err(GeometryError::LengthMismatch { .. })));
        let mut bad = [Vector3::zeros(), Vector3::x(), Vector3::y()];
        bad[1].z = f64::NAN;
        assert!(matches!(umeyama(&bad, &bad), Err(GeometryError::NonFinite { index: 1 })));
    }
}
