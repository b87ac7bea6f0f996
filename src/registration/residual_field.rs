//! A local correction over N: the residuals a base registration leaves at the training
//! sites (truth − base map), smoothed into a field by a Gaussian-process (kriging)
//! posterior mean with zero prior mean and the squared-exponential kernel
//! `k(a, b) = exp(−|a − b|² / (2ℓ²))`:
//!
//! `α = (K + λI)⁻¹ Y` (one column per coordinate), `correction(x) = Σ_i α_i k(x, x_i)`,
//!
//! and a robot reading p maps to `base(p) + correction(base(p))`. The field's inputs x_i
//! are the base-mapped positions of the training sites, the points it is evaluated at
//! when applied, so it reproduces its own fit exactly as λ → 0.
//!
//! The length scale ℓ (a multiple of the training sites' median nearest-neighbour
//! distance) and the noise ratio λ are chosen on a fixed grid, with "no field" (λ → ∞,
//! zero correction) as one candidate, by the closed-form leave-one-out error on the
//! training sites alone: `e_i = [(K + λI)⁻¹ Y]_i / [(K + λI)⁻¹]_ii` (Rasmussen &
//! Williams 2006, eq. 5.12). No scored data enters the choice. Far from every training
//! site the correction decays to zero, leaving the base map.

use nalgebra::{Cholesky, DMatrix, Vector3};
use serde::{Deserialize, Serialize};

use super::Registration;
use super::error::{RegistrationError, site_list};
use super::training::TrainingPoint;
use crate::geometry::{DEGENERACY_TOLERANCE_MM, GeometryError};
use crate::stats::descriptive::median;

/// ℓ candidates as multiples of the training sites' median nearest-neighbour distance.
pub const LENGTH_SCALE_FACTORS: [f64; 9] = [0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0];

/// λ candidates: noise variance over signal variance, 1e-6 to 1e2 by decades.
pub const NOISE_RATIOS: [f64; 9] = [1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2];

/// How to apply a serialized field, for programs that read it.
pub const FORMULA: &str = "correction(x) = sum_i weights[i] * exp(-|x - training_points[i]|^2 / (2 * length_scale_mm^2)); \
corrected = base(p) + correction(base(p)), all in mm in N; no correction when length_scale_mm is null";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FieldKernel {
    /// `k(a, b) = exp(−|a − b|² / (2ℓ²))`.
    SquaredExponential,
}

/// One training site for the field: its true N position and the base map of its
/// (mean) robot reading, both in N (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct FieldPoint {
    pub site: String,
    pub n: Vector3<f64>,
    pub mapped: Vector3<f64>,
}

impl FieldPoint {
    /// y = truth − base map.
    pub fn residual(&self) -> Vector3<f64> {
        self.n - self.mapped
    }
}

/// The field points of training `points` under a `base` registration (each mapped with
/// its own N position as the target).
pub fn field_points(base: &dyn Registration, points: &[TrainingPoint]) -> Vec<FieldPoint> {
    points.iter().map(|p| FieldPoint { site: p.site.clone(), n: p.n, mapped: base.map(&p.r, &p.n) }).collect()
}

/// One point of the (ℓ, λ) grid and its leave-one-out score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldCandidate {
    /// ℓ over the median nearest-neighbour distance; `None` for "no field".
    pub length_scale_factor: Option<f64>,
    pub length_scale_mm: Option<f64>,
    pub noise_ratio: Option<f64>,
    /// RMS over the training sites of the leave-one-out error length (mm); `None` when
    /// K + λI could not be factorised in floating point.
    pub loo_rms_mm: Option<f64>,
}

/// A fitted residual field: everything needed to apply it ([`FORMULA`]) and how it was
/// chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualField {
    pub kernel: FieldKernel,
    pub formula: String,
    /// ℓ (mm) of the chosen candidate; `None` when "no field" won (zero correction).
    pub length_scale_mm: Option<f64>,
    pub noise_ratio: Option<f64>,
    /// Leave-one-out RMS error (mm) of the chosen candidate.
    pub loo_rms_mm: f64,
    /// The training sites' median nearest-neighbour distance (mm), the unit of ℓ.
    pub median_spacing_mm: f64,
    pub sites: Vec<String>,
    /// x_i: the base-mapped training positions (mm, N), the field's inputs.
    pub training_points: Vec<[f64; 3]>,
    /// y_i = truth − base map at each training site (mm).
    pub residuals: Vec<[f64; 3]>,
    /// α_i (mm); all zero when no field was chosen.
    pub weights: Vec<[f64; 3]>,
    /// Every grid candidate, "no field" first, then ℓ-major over λ.
    pub candidates: Vec<FieldCandidate>,
}

impl ResidualField {
    /// The field of `points` with (ℓ, λ) chosen on the default grid.
    pub fn fit(points: &[FieldPoint]) -> Result<ResidualField, RegistrationError> {
        ResidualField::fit_on_grid(points, &LENGTH_SCALE_FACTORS, &NOISE_RATIOS)
    }

    /// The field with (ℓ, λ) chosen over the given grid plus "no field"; the candidate
    /// with the smallest leave-one-out RMS wins, ties going to the earlier one (so
    /// "no field" wins a tie). Needs 3 distinct, finite, uniquely named sites.
    pub fn fit_on_grid(points: &[FieldPoint], length_factors: &[f64], noise_ratios: &[f64]) -> Result<ResidualField, RegistrationError> {
        check_field_points(points)?;
        for &factor in length_factors {
            check_positive("length scale factor", factor)?;
        }
        for &ratio in noise_ratios {
            check_positive("noise ratio", ratio)?;
        }
        let inputs: Vec<Vector3<f64>> = points.iter().map(|p| p.mapped).collect();
        let residuals: Vec<Vector3<f64>> = points.iter().map(FieldPoint::residual).collect();
        let median_spacing_mm = median_nearest_neighbour(&inputs);
        if median_spacing_mm <= DEGENERACY_TOLERANCE_MM {
            // At least half the points share a position with another: name the first pair.
            let (first, second) = (0..inputs.len())
                .flat_map(|i| (i + 1..inputs.len()).map(move |j| (i, j)))
                .find(|&(i, j)| (inputs[i] - inputs[j]).norm() <= DEGENERACY_TOLERANCE_MM)
                .unwrap_or((0, 1));
            return Err(RegistrationError::DegenerateSites {
                sites: site_list([points[first].site.as_str(), points[second].site.as_str()]),
                frame: "N (base-mapped)",
                source: GeometryError::Coincident { first: first + 1, second: second + 1, distance_mm: (inputs[first] - inputs[second]).norm() },
            });
        }
        let zero_rms = rms(&residuals);
        let mut candidates = vec![FieldCandidate { length_scale_factor: None, length_scale_mm: None, noise_ratio: None, loo_rms_mm: Some(zero_rms) }];
        let mut best = (0usize, zero_rms);
        for &factor in length_factors {
            for &ratio in noise_ratios {
                let length = factor * median_spacing_mm;
                let score = loo_residuals(&inputs, &residuals, length, ratio).map(|e| rms(&e));
                if let Some(s) = score.filter(|s| *s < best.1) {
                    best = (candidates.len(), s);
                }
                candidates.push(FieldCandidate {
                    length_scale_factor: Some(factor),
                    length_scale_mm: Some(length),
                    noise_ratio: Some(ratio),
                    loo_rms_mm: score,
                });
            }
        }
        let chosen = &candidates[best.0];
        let weights = match (chosen.length_scale_mm, chosen.noise_ratio) {
            (Some(length), Some(ratio)) => solve(&inputs, &residuals, length, ratio).map(|(alpha, _)| alpha),
            _ => None,
        }
        .unwrap_or_else(|| vec![Vector3::zeros(); points.len()]);
        Ok(ResidualField {
            kernel: FieldKernel::SquaredExponential,
            formula: FORMULA.to_string(),
            length_scale_mm: chosen.length_scale_mm,
            noise_ratio: chosen.noise_ratio,
            loo_rms_mm: best.1,
            median_spacing_mm,
            sites: points.iter().map(|p| p.site.clone()).collect(),
            training_points: inputs.iter().map(array).collect(),
            residuals: residuals.iter().map(array).collect(),
            weights: weights.iter().map(array).collect(),
            candidates,
        })
    }

    /// True when "no field" was chosen: the correction is zero everywhere.
    pub fn is_zero(&self) -> bool {
        self.length_scale_mm.is_none()
    }

    /// `Σ_i α_i k(x, x_i)` (mm) at a point x of N.
    pub fn correction(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let Some(length) = self.length_scale_mm else {
            return Vector3::zeros();
        };
        self.training_points.iter().zip(&self.weights).map(|(xi, w)| Vector3::from(*w) * kernel(x, &Vector3::from(*xi), length)).sum()
    }

    /// The corrected position of a base-mapped point: `mapped + correction(mapped)`.
    pub fn apply(&self, mapped: &Vector3<f64>) -> Vector3<f64> {
        mapped + self.correction(mapped)
    }

    /// Consistency of a field read back from a file: one weight per training point,
    /// finite numbers, a positive ℓ.
    pub fn check(&self) -> Result<(), RegistrationError> {
        if self.weights.len() != self.training_points.len() {
            return Err(RegistrationError::InvalidParameter {
                name: "residual field weights",
                value: format!("{} weights for {} training points", self.weights.len(), self.training_points.len()),
                expected: "one weight per training point",
            });
        }
        if let Some(length) = self.length_scale_mm {
            check_positive("residual field length_scale_mm", length)?;
        }
        if let Some(i) = self.training_points.iter().zip(&self.weights).position(|(x, w)| !x.iter().chain(w).all(|v| v.is_finite())) {
            return Err(RegistrationError::NonFinite { site: self.sites.get(i).cloned().unwrap_or_else(|| format!("training point {i}")) });
        }
        Ok(())
    }
}

/// The closed-form leave-one-out errors `y_i − ŷ_(−i)(x_i) = α_i / [(K + λI)⁻¹]_ii` of
/// the field with length scale `length` (mm) and noise ratio `ratio`; `None` when
/// K + λI cannot be factorised.
pub fn loo_residuals(inputs: &[Vector3<f64>], residuals: &[Vector3<f64>], length: f64, ratio: f64) -> Option<Vec<Vector3<f64>>> {
    let (alpha, inverse) = solve(inputs, residuals, length, ratio)?;
    let errors: Vec<Vector3<f64>> = alpha.iter().enumerate().map(|(i, a)| a / inverse[(i, i)]).collect();
    errors.iter().all(|e| e.iter().all(|v| v.is_finite())).then_some(errors)
}

/// α = (K + λI)⁻¹ Y and (K + λI)⁻¹, by Cholesky.
fn solve(inputs: &[Vector3<f64>], residuals: &[Vector3<f64>], length: f64, ratio: f64) -> Option<(Vec<Vector3<f64>>, DMatrix<f64>)> {
    let count = inputs.len();
    let gram = DMatrix::from_fn(count, count, |i, j| kernel(&inputs[i], &inputs[j], length) + if i == j { ratio } else { 0.0 });
    let inverse = Cholesky::new(gram)?.inverse();
    let y = DMatrix::from_fn(count, 3, |i, c| residuals[i][c]);
    let alpha = &inverse * y;
    Some(((0..count).map(|i| Vector3::new(alpha[(i, 0)], alpha[(i, 1)], alpha[(i, 2)])).collect(), inverse))
}

fn kernel(a: &Vector3<f64>, b: &Vector3<f64>, length: f64) -> f64 {
    (-(a - b).norm_squared() / (2.0 * length * length)).exp()
}

fn rms(vectors: &[Vector3<f64>]) -> f64 {
    (vectors.iter().map(|v| v.norm_squared()).sum::<f64>() / vectors.len() as f64).sqrt()
}

fn array(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The median over the points of the distance to their nearest other point.
fn median_nearest_neighbour(points: &[Vector3<f64>]) -> f64 {
    let nearest: Vec<f64> = points
        .iter()
        .enumerate()
        .map(|(i, p)| points.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, q)| (p - q).norm()).fold(f64::INFINITY, f64::min))
        .collect();
    // At least 3 points here, so never empty.
    median(&nearest).unwrap_or(0.0)
}

fn check_positive(name: &'static str, value: f64) -> Result<(), RegistrationError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(RegistrationError::InvalidParameter { name, value: value.to_string(), expected: "a finite positive number" })
    }
}

fn check_field_points(points: &[FieldPoint]) -> Result<(), RegistrationError> {
    if points.len() < 3 {
        return Err(RegistrationError::TooFewSites {
            method: "residual-field",
            needed: 3,
            got: points.len(),
            sites: site_list(points.iter().map(|p| p.site.as_str())),
        });
    }
    for (i, point) in points.iter().enumerate() {
        if points[..i].iter().any(|p| p.site == point.site) {
            return Err(RegistrationError::DuplicateSite { site: point.site.clone() });
        }
        if !point.n.iter().chain(point.mapped.iter()).all(|v| v.is_finite()) {
            return Err(RegistrationError::NonFinite { site: point.site.clone() });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{apply as apply_rigid, kabsch, rigid_from_parts, rotation_from_euler_zyx, rotation_part};
    use crate::random::Stream;

    /// A smooth bow over a 750 x 525 board: a dome in z and quadratic in-plane terms (mm).
    fn bow(p: &Vector3<f64>) -> Vector3<f64> {
        let (u, v) = ((p.x - 375.0) / 375.0, (p.y - 262.5) / 262.5);
        Vector3::new(0.1 * u * v, -0.05 * u * u + 0.02 * v, 0.4 * (1.0 - u * u - v * v))
    }

    /// A 4x4 grid of sites over the board; `mapped` = truth − field − noise.
    fn grid(field: impl Fn(&Vector3<f64>) -> Vector3<f64>, noise_mm: f64, seed: u64) -> Vec<FieldPoint> {
        let mut stream = Stream::for_node(seed, "residual-field");
        (0..16)
            .map(|i| {
                let n = Vector3::new((i % 4) as f64 * 250.0, (i / 4) as f64 * 175.0, 0.0);
                let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * noise_mm;
                FieldPoint { site: format!("S{i:02}"), n, mapped: n - field(&n) - noise }
            })
            .collect()
    }

    /// The centres of the grid's 3x3 cells: held out, inside the grid.
    fn held_out() -> Vec<Vector3<f64>> {
        (0..9).map(|i| Vector3::new(125.0 + (i % 3) as f64 * 250.0, 87.5 + (i / 3) as f64 * 175.0, 0.0)).collect()
    }

    #[test]
    fn recovers_a_smooth_bow_at_held_out_points() {
        let field = ResidualField::fit(&grid(bow, 0.005, 1)).unwrap();
        assert!(!field.is_zero(), "{field:?}");
        // The inputs are the mapped positions, off the 175 mm grid by the field.
        assert!((field.median_spacing_mm - 175.0).abs() < 1.0, "{}", field.median_spacing_mm);
        let (mut corrected, mut uncorrected) = (0.0, 0.0);
        for n in held_out() {
            let mapped = n - bow(&n);
            corrected += (field.apply(&mapped) - n).norm_squared();
            uncorrected += (mapped - n).norm_squared();
        }
        let ratio = (corrected / uncorrected).sqrt();
        assert!(ratio < 0.1, "corrected / uncorrected RMS {ratio}");
        assert_eq!(field.candidates.len(), 1 + LENGTH_SCALE_FACTORS.len() * NOISE_RATIOS.len());
    }

    #[test]
    fn pure_noise_gets_next_to_no_correction() {
        // Readings that differ from a rigid motion only by noise, registered by least
        // squares: the residuals are the noise less what the rigid fit absorbed.
        let to_r = rigid_from_parts(&rotation_from_euler_zyx(0.2, 0.1, -2.0), &Vector3::new(500.0, 300.0, -40.0));
        let mut stream = Stream::for_node(5, "residual-noise");
        let sites = grid(|_| Vector3::zeros(), 0.0, 0);
        let r: Vec<_> = sites.iter().map(|p| apply_rigid(&to_r, &p.n) + Vector3::new(stream.normal(), stream.normal(), stream.normal()) * 0.05).collect();
        let base = kabsch(&r, &sites.iter().map(|p| p.n).collect::<Vec<_>>()).unwrap();
        let points: Vec<FieldPoint> = sites.iter().zip(&r).map(|(p, r)| FieldPoint { mapped: apply_rigid(&base, r), ..p.clone() }).collect();
        let field = ResidualField::fit(&points).unwrap();
        let noise_rms = rms(&points.iter().map(FieldPoint::residual).collect::<Vec<_>>());
        let at_sites: Vec<_> = points.iter().map(|p| field.correction(&p.mapped)).collect();
        let between: Vec<_> = held_out().iter().map(|x| field.correction(x)).collect();
        assert!(
            rms(&at_sites) < 0.2 * noise_rms && rms(&between) < 0.2 * noise_rms,
            "{} {} vs {noise_rms}: {:?} {:?}",
            rms(&at_sites),
            rms(&between),
            field.length_scale_mm,
            field.noise_ratio
        );
    }

    #[test]
    fn closed_form_leave_one_out_matches_refits() {
        let points = grid(bow, 0.01, 2);
        let inputs: Vec<_> = points.iter().map(|p| p.mapped).collect();
        let residuals: Vec<_> = points.iter().map(FieldPoint::residual).collect();
        for &(length, ratio, tolerance) in &[(175.0, 1e-2, 1e-12), (400.0, 1e-4, 1e-10), (90.0, 1.0, 1e-12), (1000.0, 1e-6, 1e-7)] {
            let closed = loo_residuals(&inputs, &residuals, length, ratio).unwrap();
            for i in 0..points.len() {
                let keep: Vec<usize> = (0..points.len()).filter(|&j| j != i).collect();
                let x: Vec<_> = keep.iter().map(|&j| inputs[j]).collect();
                let y: Vec<_> = keep.iter().map(|&j| residuals[j]).collect();
                let (alpha, _) = solve(&x, &y, length, ratio).unwrap();
                let prediction: Vector3<f64> = x.iter().zip(&alpha).map(|(xj, a)| a * kernel(&inputs[i], xj, length)).sum();
                let brute = residuals[i] - prediction;
                assert!((closed[i] - brute).norm() < tolerance, "ℓ {length} λ {ratio} site {i}: {} vs {}", closed[i], brute);
            }
        }
    }

    #[test]
    fn moving_and_rotating_the_cell_moves_the_field_with_it() {
        let points = grid(bow, 0.01, 3);
        let motion = rigid_from_parts(&rotation_from_euler_zyx(0.4, -0.3, 2.1), &Vector3::new(-900.0, 1200.0, 300.0));
        let rotation = rotation_part(&motion);
        let moved: Vec<FieldPoint> =
            points.iter().map(|p| FieldPoint { site: p.site.clone(), n: apply_rigid(&motion, &p.n), mapped: apply_rigid(&motion, &p.mapped) }).collect();
        let (field, moved_field) = (ResidualField::fit(&points).unwrap(), ResidualField::fit(&moved).unwrap());
        assert_eq!((field.length_scale_mm.is_some(), field.noise_ratio), (moved_field.length_scale_mm.is_some(), moved_field.noise_ratio));
        for x in held_out().iter().chain(&[Vector3::new(-200.0, 900.0, 50.0)]) {
            let expected = rotation * field.correction(x);
            let got = moved_field.correction(&apply_rigid(&motion, x));
            assert!((got - expected).norm() < 1e-9, "{got} vs {expected}");
        }
    }

    #[test]
    fn serializes_everything_needed_to_apply_it() {
        let field = ResidualField::fit(&grid(bow, 0.005, 4)).unwrap();
        let json = serde_json::to_value(&field).unwrap();
        assert_eq!(json["kernel"], "squared-exponential");
        assert!(json["length_scale_mm"].is_f64() && json["noise_ratio"].is_f64());
        assert_eq!(json["weights"].as_array().unwrap().len(), 16);
        assert_eq!(json["candidates"][0]["noise_ratio"], serde_json::Value::Null);
        let back: ResidualField = serde_json::from_value(json).unwrap();
        back.check().unwrap();
        // Applying the formula by hand from the serialized numbers gives the same value.
        let x = Vector3::new(300.0, 200.0, 0.0);
        let length = back.length_scale_mm.unwrap();
        let by_hand: Vector3<f64> = back
            .training_points
            .iter()
            .zip(&back.weights)
            .map(|(xi, w)| Vector3::from(*w) * (-(x - Vector3::from(*xi)).norm_squared() / (2.0 * length * length)).exp())
            .sum();
        assert_eq!(by_hand, field.correction(&x));
        let mut broken = back.clone();
        broken.weights.pop();
        assert!(broken.check().is_err());
    }

    #[test]
    fn works_off_the_plane_and_refuses_bad_input() {
        // Coplanar sites are the normal case above; a 3-D set works the same way.
        let mut points = grid(bow, 0.005, 6);
        for (i, p) in points.iter_mut().enumerate() {
            p.n.z += (i % 3) as f64 * 60.0;
            p.mapped.z += (i % 3) as f64 * 60.0;
        }
        assert!(ResidualField::fit(&points).is_ok());
        assert!(matches!(ResidualField::fit(&points[..2]), Err(RegistrationError::TooFewSites { got: 2, .. })));
        let mut duplicate = points.clone();
        duplicate[3].site = "S00".into();
        assert_eq!(ResidualField::fit(&duplicate).unwrap_err(), RegistrationError::DuplicateSite { site: "S00".into() });
        let same: Vec<_> = (0..4).map(|i| FieldPoint { site: format!("C{i}"), n: Vector3::zeros(), mapped: Vector3::zeros() }).collect();
        let err = ResidualField::fit(&same).unwrap_err();
        assert!(err.to_string().contains("C0, C1"), "{err}");
        assert!(matches!(ResidualField::fit_on_grid(&points, &[0.0], &[1.0]), Err(RegistrationError::InvalidParameter { .. })));
    }
}
