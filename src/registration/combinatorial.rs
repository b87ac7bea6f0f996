//! Redundant combinatorial averaging, eqs. (6)-(7): the mean of the three-point
//! transforms of every non-collinear triple of training sites.

pub use super::parameters::{CombinatorialParameters, RotationMean};
use nalgebra::{Matrix3, Matrix4, Vector3};

use super::Registration;
use super::error::RegistrationError;
use super::fitted::{CombinatorialDetails, Fitted, FittedKind, Method, Pose, SkippedTriple};
use super::three_point::check_min_altitude;
use super::training::{TrainingPoint, check_points, point_sites};
use crate::geometry::{
    apply, nearest_rotation, orthogonality_defect, rigid_from_parts, rotation_part, smallest_altitude, three_point_transform, translation_part,
};

#[derive(Debug, Clone, PartialEq)]
pub struct Combinatorial {
    sites: Vec<String>,
    matrix: Matrix4<f64>,
    details: CombinatorialDetails,
}

impl Combinatorial {
    /// Eq. (7) over every unordered triple j < k < l in the listed order; triples whose
    /// smallest altitude in N or R is below `min_altitude_mm` are skipped and reported.
    pub fn fit(points: &[TrainingPoint], parameters: &CombinatorialParameters) -> Result<Combinatorial, RegistrationError> {
        if points.len() < 3 {
            return Err(RegistrationError::TooFewSites { method: Method::Combinatorial.as_str(), needed: 3, got: points.len(), sites: point_sites(points) });
        }
        check_min_altitude(parameters.min_altitude_mm)?;
        check_points(points)?;
        let sum = sum_of_triples(points, parameters.min_altitude_mm);
        if sum.used == 0 {
            return Err(RegistrationError::NoValidTriple { sites: point_sites(points), min_altitude_mm: parameters.min_altitude_mm });
        }
        let count = sum.used as f64;
        let elementwise_rotation = sum.rotation / count;
        let translation = sum.translation / count;
        let rotation = match parameters.rotation_mean {
            RotationMean::Elementwise => elementwise_rotation,
            RotationMean::Chordal => nearest_rotation(&elementwise_rotation)
                .map_err(|source| RegistrationError::Geometry { context: "chordal mean of the triples' rotations".into(), source })?,
        };
        let skipped_triples = sum
            .skipped
            .into_iter()
            .map(|(indices, altitude_n_mm, altitude_r_mm)| SkippedTriple { sites: indices.map(|i| points[i].site.clone()), altitude_n_mm, altitude_r_mm })
            .collect();
        Ok(Combinatorial {
            sites: points.iter().map(|p| p.site.clone()).collect(),
            matrix: rigid_from_parts(&rotation, &translation),
            details: CombinatorialDetails {
                rotation_mean: parameters.rotation_mean,
                min_altitude_mm: parameters.min_altitude_mm,
                triples_used: sum.used,
                skipped_triples,
                orthogonality_defect: orthogonality_defect(&elementwise_rotation),
            },
        })
    }

    pub fn details(&self) -> &CombinatorialDetails {
        &self.details
    }
}

struct TripleSum {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
    used: usize,
    skipped: Vec<([usize; 3], f64, f64)>,
}

/// The running sum of eq. (6) over eq. (7)'s triples: no allocation per triple (only a
/// skipped triple is recorded).
fn sum_of_triples(points: &[TrainingPoint], min_altitude_mm: f64) -> TripleSum {
    let mut sum = TripleSum { rotation: Matrix3::zeros(), translation: Vector3::zeros(), used: 0, skipped: Vec::new() };
    let m = points.len();
    for j in 0..m {
        for k in j + 1..m {
            for l in k + 1..m {
                let (a, b, c) = (&points[j], &points[k], &points[l]);
                let altitude_n = smallest_altitude(&a.n, &b.n, &c.n);
                let altitude_r = smallest_altitude(&a.r, &b.r, &c.r);
                let usable = altitude_n >= min_altitude_mm && altitude_r >= min_altitude_mm;
                match three_point_transform([&a.n, &b.n, &c.n], [&a.r, &b.r, &c.r]) {
                    Ok(h) if usable => {
                        sum.rotation += rotation_part(&h);
                        sum.translation += translation_part(&h);
                        sum.used += 1;
                    }
                    // Below the altitude threshold, or degenerate below the geometric tolerance.
                    _ => sum.skipped.push(([j, k, l], altitude_n, altitude_r)),
                }
            }
        }
    }
    sum
}

impl Registration for Combinatorial {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        Fitted::new(self.sites.clone(), FittedKind::Combinatorial { pose: Pose::of(&self.matrix), combinatorial: self.details.clone() })
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        Some(self.matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Stream;
    use crate::registration::fixture::paper_frame;

    fn noisy_points() -> Vec<TrainingPoint> {
        let layout = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 400.0)];
        let mut stream = Stream::for_node(7, "combinatorial-fixture");
        let rotation = crate::geometry::rotation_from_euler_zyx(0.01, -0.02, 1.3);
        let offset = Vector3::new(-790.0, 120.0, 12.0);
        layout
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| {
                let n = Vector3::new(x, y, 0.0);
                let noise = Vector3::new(stream.gaussian(0.0, 0.1), stream.gaussian(0.0, 0.1), stream.gaussian(0.0, 0.1));
                TrainingPoint { site: format!("S{i}"), n, r: rotation.transpose() * (n - offset) + noise }
            })
            .collect()
    }

    /// Eqs. (1)-(7) written out directly: 4x4 frames, general inverses, a list of all
    /// matrices, then their element-wise mean.
    fn paper_combinatorial(points: &[TrainingPoint]) -> Matrix4<f64> {
        let mut all = Vec::new();
        for j in 0..points.len() {
            for k in j + 1..points.len() {
                for l in k + 1..points.len() {
                    let (a, b, c) = (&points[j], &points[k], &points[l]);
                    all.push(paper_frame([&a.n, &b.n, &c.n]) * paper_frame([&a.r, &b.r, &c.r]).try_inverse().unwrap());
                }
            }
        }
        all.iter().sum::<Matrix4<f64>>() / all.len() as f64
    }

    #[test]
    fn matches_the_straight_line_computation_on_a_noisy_fixture() {
        let points = noisy_points();
        let fit = Combinatorial::fit(&points, &CombinatorialParameters::default()).unwrap();
        let expected = paper_combinatorial(&points);
        assert!((fit.matrix().unwrap() - expected).norm() < 1e-9, "{}", (fit.matrix().unwrap() - expected).norm());
        assert_eq!(fit.details().triples_used, 10);
        let defect = fit.details().orthogonality_defect;
        assert!(defect > 0.0 && defect < 1e-5, "{defect}");
    }

    #[test]
    fn chordal_mean_is_the_projection_of_the_elementwise_one() {
        let points = noisy_points();
        let parameters = CombinatorialParameters { rotation_mean: RotationMean::Chordal, ..Default::default() };
        let chordal = Combinatorial::fit(&points, &parameters).unwrap().matrix().unwrap();
        let elementwise = paper_combinatorial(&points);
        let projected = nearest_rotation(&rotation_part(&elementwise)).unwrap();
        assert!((rotation_part(&chordal) - projected).norm() < 1e-12);
        assert!((translation_part(&chordal) - translation_part(&elementwise)).norm() < 1e-9);
        assert!(orthogonality_defect(&rotation_part(&chordal)) < 1e-14);
    }

    #[test]
    fn skips_and_reports_collinear_triples() {
        let mut points = noisy_points();
        // A sixth site on the line between S0 and S1: triples (S0, S1, S5) are collinear.
        points.push(TrainingPoint { site: "S5".into(), n: Vector3::new(375.0, 0.0, 0.0), r: (points[0].r + points[1].r) / 2.0 });
        let fit = Combinatorial::fit(&points, &CombinatorialParameters::default()).unwrap();
        let skipped = &fit.details().skipped_triples;
        assert_eq!(skipped.len(), 1);
        assert_eq!(skipped[0].sites, ["S0".to_string(), "S1".into(), "S5".into()]);
        assert!(skipped[0].altitude_n_mm < 1e-9);
        assert_eq!(fit.details().triples_used, 19);
    }

    #[test]
    fn no_usable_triple_names_the_sites() {
        let line: Vec<_> = (0..4)
            .map(|i| TrainingPoint { site: format!("L{i}"), n: Vector3::new(100.0 * i as f64, 0.0, 0.0), r: Vector3::new(0.0, 100.0 * i as f64, 0.0) })
            .collect();
        let err = Combinatorial::fit(&line, &CombinatorialParameters::default()).unwrap_err();
        assert!(err.to_string().contains("L0, L1, L2, L3"), "{err}");
        assert!(matches!(Combinatorial::fit(&line[..2], &CombinatorialParameters::default()), Err(RegistrationError::TooFewSites { .. })));
    }
}
