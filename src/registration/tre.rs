//! The error a registration should show at a target, predicted from the training sites'
//! layout and the seatings' own repeatability: Fitzpatrick, West & Maurer, "Predicting
//! error in rigid-body point-based registration", IEEE TMI 17(5), 1998, their eq. (46):
//!
//! `TRE²(r) ≈ FLE_eff²/N · (1 + 1/3 · Σ_k d_k²/f_k²)`
//!
//! N training sites; d_k is the distance of the target r from principal axis k of the
//! centred training sites, f_k the RMS distance of the training sites from that axis.
//! FLE is the 3-D fiducial localisation error (RMS length of a seating's deviation from
//! the true position); FLE_eff² is that of the averaged point the fit sees per site. The
//! expression is a first-order expectation for isotropic, independent localisation noise
//! and contains nothing of the robot's systematic (kinematic) error, which is why an
//! observed error far above it points at the robot rather than at the touches.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use super::error::RegistrationError;
use crate::data::model::Seating;
use crate::geometry::symmetric_eigen::{middle_eigenvalue_clearly_above, symmetric_eigen3};
use crate::geometry::{DEGENERACY_TOLERANCE_MM, GeometryError};

/// The centroid of the points and their scatter about it.
fn centred_scatter(points: &[Vector3<f64>]) -> (Vector3<f64>, Matrix3<f64>) {
    let centroid = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    (centroid, points.iter().fold(Matrix3::zeros(), |s, p| s + (p - centroid) * (p - centroid).transpose()))
}

/// The layout of the training sites in N that eq. (46) needs: centroid, principal axes
/// and the RMS distance f_k of the sites from each axis.
#[derive(Debug, Clone, PartialEq)]
pub struct TreConfiguration {
    sites: usize,
    centroid: Vector3<f64>,
    /// Principal axes as columns, in order of decreasing spread along them.
    axes: Matrix3<f64>,
    /// f_k² (mm²) for the axes in the same order.
    axis_mean_sq_mm2: [f64; 3],
}

impl TreConfiguration {
    /// The configuration of the training sites' N positions. Errors (as
    /// [`RegistrationError::Geometry`]) on fewer than 3 sites, a non-finite coordinate,
    /// or collinear or coincident sites: then f_k = 0 for an axis along the line and
    /// the rotation about it, and so the error at any target off it, is undetermined.
    pub fn of(training_n: &[Vector3<f64>]) -> Result<TreConfiguration, RegistrationError> {
        let degenerate = |source| RegistrationError::Geometry { context: "target registration error of the training sites in N".into(), source };
        if training_n.len() < 3 {
            return Err(degenerate(GeometryError::TooFewPoints { got: training_n.len(), needed: 3 }));
        }
        if let Some(index) = training_n.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
            return Err(degenerate(GeometryError::NonFinite { index }));
        }
        let count = training_n.len() as f64;
        let (centroid, scatter) = centred_scatter(training_n);
        let eigen = symmetric_eigen3(&scatter).map_err(degenerate)?;
        let values = eigen.values.map(|v| v.max(0.0));
        let total = values.sum();
        // Σ_i (|x_i|² − (x_i·u_k)²) = total − λ_k: the sites' squared distances from axis k.
        let axis_mean_sq_mm2 = [0, 1, 2].map(|k| (total - values[k]).max(0.0) / count);
        if axis_mean_sq_mm2[0].sqrt() <= DEGENERACY_TOLERANCE_MM {
            return Err(degenerate(GeometryError::RankDeficient { singular_values: [values[0], values[1], values[2]] }));
        }
        Ok(TreConfiguration { sites: training_n.len(), centroid, axes: eigen.vectors, axis_mean_sq_mm2 })
    }

    /// Whether `axis_rms_mm()[0]` of these sites, their RMS distance from their principal
    /// line, is clearly at least `rms_mm` (n·rms² below the middle eigenvalue of their
    /// scatter, by its bound). `false` says only that the bound cannot tell, never that
    /// the sites are nearer.
    pub fn clearly_spread(training_n: &[Vector3<f64>], rms_mm: f64) -> bool {
        let (_, scatter) = centred_scatter(training_n);
        middle_eigenvalue_clearly_above(&scatter, training_n.len() as f64 * rms_mm * rms_mm)
    }

    /// N, the number of training sites.
    pub fn sites(&self) -> usize {
        self.sites
    }

    pub fn centroid(&self) -> Vector3<f64> {
        self.centroid
    }

    /// The principal axes (columns), largest spread first.
    pub fn principal_axes(&self) -> Matrix3<f64> {
        self.axes
    }

    /// f_k (mm): the RMS distance of the training sites from principal axis k.
    pub fn axis_rms_mm(&self) -> [f64; 3] {
        self.axis_mean_sq_mm2.map(f64::sqrt)
    }

    /// `(1 + 1/3 · Σ_k d_k²/f_k²) / N`: TRE² at `target` per unit FLE_eff² (eq. 46).
    pub fn gain(&self, target: &Vector3<f64>) -> f64 {
        let x = target - self.centroid;
        let length_sq = x.norm_squared();
        let sum: f64 = (0..3)
            .map(|k| {
                let along = x.dot(&self.axes.column(k));
                (length_sq - along * along).max(0.0) / self.axis_mean_sq_mm2[k]
            })
            .sum();
        (1.0 + sum / 3.0) / self.sites as f64
    }

    /// TRE² (mm²) at `target` for an effective localisation error FLE_eff² (mm²).
    pub fn tre_sq_mm2(&self, target: &Vector3<f64>, fle_eff_sq_mm2: f64) -> f64 {
        fle_eff_sq_mm2 * self.gain(target)
    }

    /// TRE (mm, RMS) at `target`.
    pub fn tre_mm(&self, target: &Vector3<f64>, fle_eff_sq_mm2: f64) -> f64 {
        self.tre_sq_mm2(target, fle_eff_sq_mm2).sqrt()
    }
}

/// The localisation error estimated from repeated seatings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleEstimate {
    /// FLE² (mm²): pooled within-group 3-D variance, Σ|p − mean_g|² / Σ(reps_g − 1).
    pub fle_sq_mm2: f64,
    /// Σ(reps_g − 1), the degrees of freedom of the estimate.
    pub degrees_of_freedom: usize,
    /// Groups with at least one seating (a single seating adds nothing to either sum).
    pub groups: usize,
    pub seatings: usize,
}

impl FleEstimate {
    /// FLE (mm, RMS 3-D).
    pub fn fle_rms_mm(&self) -> f64 {
        self.fle_sq_mm2.sqrt()
    }
}

/// FLE² pooled over groups of repeated seatings of one point, each group's spread taken
/// about its own mean (so a robot's systematic error at a site does not count as
/// localisation noise). `None` when no group has two or more seatings, or a coordinate
/// is not finite.
pub fn pooled_fle<'a>(groups: impl IntoIterator<Item = &'a [Vector3<f64>]>) -> Option<FleEstimate> {
    let mut sum_sq = 0.0;
    let (mut degrees_of_freedom, mut count, mut seatings) = (0usize, 0usize, 0usize);
    for group in groups {
        if group.is_empty() {
            continue;
        }
        let mean = group.iter().sum::<Vector3<f64>>() / group.len() as f64;
        sum_sq += group.iter().map(|p| (p - mean).norm_squared()).sum::<f64>();
        degrees_of_freedom += group.len() - 1;
        count += 1;
        seatings += group.len();
    }
    (degrees_of_freedom > 0 && sum_sq.is_finite()).then(|| FleEstimate {
        fle_sq_mm2: sum_sq / degrees_of_freedom as f64,
        degrees_of_freedom,
        groups: count,
        seatings,
    })
}

/// [`pooled_fle`] over seatings grouped by (robot, phase, site), as logged.
pub fn pooled_fle_of_seatings(seatings: &[Seating]) -> Option<FleEstimate> {
    let mut groups: BTreeMap<(u16, &str, &str), Vec<Vector3<f64>>> = BTreeMap::new();
    for s in seatings {
        groups.entry((s.robot, s.phase.as_str(), s.site.as_str())).or_default().push(s.position);
    }
    pooled_fle(groups.values().map(Vec::as_slice))
}

/// FLE_eff² = FLE² / reps: the localisation error of a training site's mean of `reps`
/// seatings (the mean count over the training sites when they differ). `reps` below 1
/// or not finite is refused.
pub fn fle_effective_sq_mm2(fle_sq_mm2: f64, reps_per_site: f64) -> Result<f64, RegistrationError> {
    if !(reps_per_site.is_finite() && reps_per_site >= 1.0) {
        return Err(RegistrationError::InvalidParameter {
            name: "reps averaged per training site",
            value: reps_per_site.to_string(),
            expected: "a finite number of at least 1",
        });
    }
    Ok(fle_sq_mm2 / reps_per_site)
}

/// The RMS error expected of one scored seating: the registration's TRE² plus the
/// seating's own localisation error FLE² (one seating, not averaged).
pub fn predicted_rms_mm(tre_sq_mm2: f64, fle_sq_mm2: f64) -> f64 {
    (tre_sq_mm2 + fle_sq_mm2).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{apply, rigid_from_parts, rigid_inverse, rotation_from_euler_zyx};
    use crate::random::Stream;
    use crate::registration::{LeastSquares, Registration, TrainingSeating};

    fn rectangle() -> Vec<Vector3<f64>> {
        [(300.0, 200.0), (-300.0, 200.0), (300.0, -200.0), (-300.0, -200.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect()
    }

    /// The bound says "clearly spread" only where the principal axes agree, and says it for
    /// most board layouts well beyond the distance asked.
    #[test]
    fn clearly_spread_only_where_the_axes_agree() {
        let mut stream = Stream::for_node(5, "tre-clearly-spread");
        let mut said = 0;
        for i in 0..20_000 {
            let count = 3 + stream.below(14) as usize;
            // Board layouts, and strips 0-40 mm wide around a line across the board.
            let width = if i % 2 == 0 { 525.0 } else { stream.uniform() * 40.0 };
            let layout: Vec<Vector3<f64>> = (0..count).map(|_| Vector3::new(stream.uniform() * 750.0, stream.uniform() * width, 0.0)).collect();
            let rms_mm = 10.0;
            let spread = TreConfiguration::of(&layout).map_or(0.0, |c| c.axis_rms_mm()[0]);
            if TreConfiguration::clearly_spread(&layout, rms_mm) {
                said += 1;
                assert!(spread >= rms_mm, "{spread} mm for {layout:?}");
            }
        }
        assert!(said > 8_000, "{said} of 20 000");
        assert!(!TreConfiguration::clearly_spread(&rectangle()[..2], 1e-9) && !TreConfiguration::clearly_spread(&[], 1e-9));
    }

    #[test]
    fn rectangle_by_hand() {
        // Sites (±300, ±200, 0): distances from the x axis are 200 (f_x² = 40000), from
        // the y axis 300 (f_y² = 90000), from the z axis √130000. Target (100, 200, 500):
        // d_x² = 200² + 500² = 290000, d_y² = 100² + 500² = 260000, d_z² = 100² + 200²
        // = 50000. Σ d²/f² = 7.25 + 26/9 + 5/13 = 4925/468; (1 + 4925/1404)/4 = 6329/5616.
        let config = TreConfiguration::of(&rectangle()).unwrap();
        let f = config.axis_rms_mm();
        assert!((f[0] - 200.0).abs() < 1e-12 && (f[1] - 300.0).abs() < 1e-12 && (f[2] - 130000f64.sqrt()).abs() < 1e-12, "{f:?}");
        let gain = config.gain(&Vector3::new(100.0, 200.0, 500.0));
        assert!((gain - 6329.0 / 5616.0).abs() < 1e-14, "{gain}");
        let fle_eff_sq = 0.01;
        let tre_sq = config.tre_sq_mm2(&Vector3::new(100.0, 200.0, 500.0), fle_eff_sq);
        assert!((tre_sq - 0.01 * 6329.0 / 5616.0).abs() < 1e-15);
    }

    #[test]
    fn at_the_centroid_only_the_translation_term_is_left() {
        // d_k = 0 for every axis: TRE² = FLE_eff²/N.
        let sites: Vec<_> = rectangle().iter().map(|p| p + Vector3::new(50.0, -20.0, 7.0)).chain([Vector3::new(80.0, 10.0, 7.0)]).collect();
        let config = TreConfiguration::of(&sites).unwrap();
        let centroid = sites.iter().sum::<Vector3<f64>>() / 5.0;
        assert!((config.centroid() - centroid).norm() < 1e-12);
        assert!((config.tre_sq_mm2(&centroid, 0.02) - 0.02 / 5.0).abs() < 1e-16);
        // Symmetric square, target on the x axis at the half-width a: d = (0, a, a)
        // against f² = (a², a², 2a²): (1 + (0 + 1 + 1/2)/3)/4 = 0.375.
        let square: Vec<_> = [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0) * 40.0).collect();
        let gain = TreConfiguration::of(&square).unwrap().gain(&Vector3::new(40.0, 0.0, 0.0));
        assert!((gain - 0.375).abs() < 1e-14, "{gain}");
    }

    #[test]
    fn invariant_to_moving_and_rotating_the_whole_cell() {
        let mut stream = Stream::for_node(11, "tre-invariance");
        let mut uniform = |scale: f64| (2.0 * stream.uniform() - 1.0) * scale;
        for trial in 0..50 {
            // Planar (like a breadboard) on even trials, 3-D on odd ones.
            let sites: Vec<_> =
                (0..3 + trial % 6).map(|_| Vector3::new(uniform(400.0), uniform(300.0), if trial % 2 == 0 { 0.0 } else { uniform(100.0) })).collect();
            let targets: Vec<_> = (0..5).map(|_| Vector3::new(uniform(800.0), uniform(800.0), uniform(300.0))).collect();
            let motion = rigid_from_parts(
                &rotation_from_euler_zyx(uniform(3.1), uniform(1.5), uniform(3.1)),
                &Vector3::new(uniform(2000.0), uniform(2000.0), uniform(2000.0)),
            );
            let Ok(config) = TreConfiguration::of(&sites) else {
                continue;
            };
            let moved = TreConfiguration::of(&sites.iter().map(|p| apply(&motion, p)).collect::<Vec<_>>()).unwrap();
            for t in &targets {
                let (before, after) = (config.gain(t), moved.gain(&apply(&motion, t)));
                assert!((before - after).abs() <= 1e-9 * before, "{trial}: {before} {after}");
            }
        }
    }

    #[test]
    fn refuses_too_few_collinear_and_non_finite_sites() {
        let line: Vec<_> = (0..5).map(|i| Vector3::new(i as f64 * 100.0, i as f64 * 50.0, 3.0)).collect();
        let err = TreConfiguration::of(&line).unwrap_err();
        assert!(matches!(err, RegistrationError::Geometry { source: GeometryError::RankDeficient { .. }, .. }), "{err}");
        assert!(matches!(TreConfiguration::of(&line[..2]), Err(RegistrationError::Geometry { source: GeometryError::TooFewPoints { got: 2, .. }, .. })));
        let mut bad = rectangle();
        bad[1].y = f64::NAN;
        assert!(matches!(TreConfiguration::of(&bad), Err(RegistrationError::Geometry { source: GeometryError::NonFinite { index: 1 }, .. })));
    }

    #[test]
    fn pooled_fle_by_hand() {
        // Group A: (0,0,0), (2,0,0) about (1,0,0): Σ = 2, one degree of freedom.
        // Group B: (0,0,0), (0,3,0), (0,0,3) about (0,1,1): 2 + 5 + 5 = 12, two.
        // Group C: one seating, nothing. FLE² = 14 / 3.
        let a = [Vector3::zeros(), Vector3::new(2.0, 0.0, 0.0)];
        let b = [Vector3::zeros(), Vector3::new(0.0, 3.0, 0.0), Vector3::new(0.0, 0.0, 3.0)];
        let c = [Vector3::new(9.0, 9.0, 9.0)];
        let fle = pooled_fle([&a[..], &b[..], &c[..]]).unwrap();
        assert!((fle.fle_sq_mm2 - 14.0 / 3.0).abs() < 1e-14);
        assert_eq!((fle.degrees_of_freedom, fle.groups, fle.seatings), (3, 3, 6));
        assert_eq!(pooled_fle([&c[..]]), None);
        assert!((fle_effective_sq_mm2(fle.fle_sq_mm2, 4.0).unwrap() - 14.0 / 12.0).abs() < 1e-14);
        assert!(fle_effective_sq_mm2(1.0, 0.5).is_err() && fle_effective_sq_mm2(1.0, f64::NAN).is_err());
        assert!((predicted_rms_mm(9.0, 16.0) - 5.0).abs() < 1e-15);
    }

    #[test]
    fn seatings_are_grouped_by_phase_and_site() {
        let seating = |phase: &str, site: &str, x: f64| Seating {
            robot: 0,
            phase: phase.into(),
            site: site.into(),
            rep: 1,
            position: Vector3::new(x, 0.0, 0.0),
            orientation: None,
        };
        // Same site in two phases: two groups (0, 2) and (10, 14), not one of four.
        let seatings =
            [seating("registration", "S1", 0.0), seating("validation", "S1", 10.0), seating("registration", "S1", 2.0), seating("validation", "S1", 14.0)];
        let fle = pooled_fle_of_seatings(&seatings).unwrap();
        assert!((fle.fle_sq_mm2 - (2.0 + 8.0) / 2.0).abs() < 1e-14, "{fle:?}");
    }

    #[test]
    fn monte_carlo_least_squares_matches_the_prediction() {
        // Isotropic noise σ per coordinate on the robot readings: FLE² = 3σ², and each
        // site's mean of `reps` readings has FLE_eff² = 3σ²/reps.
        let sigma = 0.05;
        let reps = 3;
        let truth = rigid_from_parts(&rotation_from_euler_zyx(0.2, -0.1, 2.4), &Vector3::new(350.0, -800.0, 40.0));
        let to_r = rigid_inverse(&truth);
        let sites: Vec<_> =
            [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (375.0, 100.0), (200.0, 450.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect();
        let targets = [Vector3::new(375.0, 262.5, 0.0), Vector3::new(750.0, 525.0, 0.0), Vector3::new(1500.0, -300.0, 0.0), Vector3::new(300.0, 300.0, 400.0)];
        let mut stream = Stream::for_node(3, "tre-monte-carlo");
        let trials = 2000;
        let mut sum_sq = [0.0; 4];
        for _ in 0..trials {
            let seatings: Vec<_> = sites
                .iter()
                .enumerate()
                .flat_map(|(i, n)| (0..reps).map(move |_| (i, *n)))
                .map(|(i, n)| {
                    let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * sigma;
                    TrainingSeating { site: format!("S{i}").into(), n, r: apply(&to_r, &n) + noise }
                })
                .collect();
            let fit = LeastSquares::fit(&seatings).unwrap();
            for (k, t) in targets.iter().enumerate() {
                sum_sq[k] += (fit.map(&apply(&to_r, t), t) - t).norm_squared();
            }
        }
        let config = TreConfiguration::of(&sites).unwrap();
        let fle_eff_sq = fle_effective_sq_mm2(3.0 * sigma * sigma, reps as f64).unwrap();
        for (k, t) in targets.iter().enumerate() {
            let observed = (sum_sq[k] / trials as f64).sqrt();
            let predicted = config.tre_mm(t, fle_eff_sq);
            assert!((observed / predicted - 1.0).abs() < 0.05, "target {k}: observed {observed} predicted {predicted}");
        }
    }
}
