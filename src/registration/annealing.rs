//! Simulated-annealing refinement of a single-matrix registration, eqs. (8)-(15).
//!
//! Θ = (x, y, z, α, β, γ) parameterises the modifier R_H(Θ) = Trans(x,y,z)·Rz(γ)·Ry(β)·Rx(α);
//! a seating maps as N_H_R · R_H(Θ) · p_R (eq. (10)). With σ² integrated out of the
//! posterior (14) under the prior σ⁻², p(Θ | data) ∝ E(Θ)^(−n/2), E of eq. (9).

pub use super::parameters::AnnealingParameters;
use nalgebra::{Matrix4, Vector3};

use super::Registration;
use super::error::{RegistrationError, site_list};
use super::fitted::{AnnealingDetails, AnnealingTheta, Fitted, FittedKind, Method, Pose};
use super::least_squares::LeastSquares;
use super::seating_cost::{SeatingCost, direct_cost};
use super::training::{TrainingSeating, check_seatings, seating_sites};
use crate::geometry::row_major;
use crate::geometry::{apply, euler_zyx_rows, nearest_rotation, rigid_from_parts, rotation_angle, rotation_from_euler_zyx, rotation_part};
use crate::random::Stream;

#[derive(Debug, Clone, PartialEq)]
pub struct Annealing {
    sites: Vec<String>,
    matrix: Matrix4<f64>,
    details: AnnealingDetails,
}

/// The modifier R_H(Θ) of eq. (10).
fn modifier(theta: &[f64; 6]) -> Matrix4<f64> {
    rigid_from_parts(&rotation_from_euler_zyx(theta[3], theta[4], theta[5]), &Vector3::new(theta[0], theta[1], theta[2]))
}

impl Annealing {
    /// Refines `base` (R to N) over the base variant's training seatings. The walk starts
    /// at Θ = 0, so the result is never worse than the base on these seatings.
    pub fn fit(
        base: &Matrix4<f64>,
        seatings: &[TrainingSeating],
        parameters: &AnnealingParameters,
        stream: &mut Stream,
    ) -> Result<Annealing, RegistrationError> {
        parameters.check()?;
        check_seatings(seatings)?;
        if base.iter().any(|v| !v.is_finite()) {
            return Err(RegistrationError::InvalidParameter { name: "base", value: format!("{base:?}"), expected: "a finite 4x4 matrix" });
        }
        let cost = SeatingCost::new(seatings).ok_or(RegistrationError::NoTrainingSeatings { method: Method::Annealing.as_str() })?;
        let walk = anneal(base, &cost, parameters, stream);
        let matrix = base * modifier(&walk.best);
        let least_squares = LeastSquares::fit(seatings)?;
        let ls_matrix = least_squares.matrix().unwrap_or(*base);
        let centroid = cost.mean_r();
        let sites = seating_sites(seatings);
        let proper = nearest_rotation(&rotation_part(&matrix)).map_err(|source| RegistrationError::Geometry {
            context: format!("annealing over the seatings of sites {}", site_list(sites.iter().map(String::as_str))),
            source,
        })?;
        let details = AnnealingDetails {
            base: row_major(base),
            parameters: *parameters,
            seatings: seatings.len(),
            theta: AnnealingTheta {
                x_mm: walk.best[0],
                y_mm: walk.best[1],
                z_mm: walk.best[2],
                alpha_rad: walk.best[3],
                beta_rad: walk.best[4],
                gamma_rad: walk.best[5],
            },
            initial_cost_mm2: direct_cost(base, seatings),
            final_cost_mm2: direct_cost(&matrix, seatings),
            least_squares_cost_mm2: least_squares.details().cost_mm2,
            from_least_squares_translation_mm: (apply(&matrix, centroid) - apply(&ls_matrix, centroid)).norm(),
            from_least_squares_rotation_rad: rotation_angle(&(proper * rotation_part(&ls_matrix).transpose())),
            accepted_moves: walk.accepted,
            iterations: parameters.iterations,
        };
        Ok(Annealing { sites, matrix, details })
    }

    /// `fit` with the matrix of a fitted base variant; a base without a single matrix
    /// (clustering) is an error naming it.
    pub fn fit_on(
        base: &dyn Registration,
        base_id: &str,
        seatings: &[TrainingSeating],
        parameters: &AnnealingParameters,
        stream: &mut Stream,
    ) -> Result<Annealing, RegistrationError> {
        let matrix =
            base.matrix().ok_or_else(|| RegistrationError::BaseWithoutMatrix { base: base_id.to_string(), method: base.describe().method().as_str() })?;
        Annealing::fit(&matrix, seatings, parameters, stream)
    }

    pub fn details(&self) -> &AnnealingDetails {
        &self.details
    }
}

struct Walk {
    best: [f64; 6],
    accepted: u64,
}

/// The annealing chain. Log posterior −(n/2)·ln E; acceptance min(1, (p_new/p_old)^(1/T)),
/// i.e. accept when ln u < −(n/2)·(1/T)·ln(E_new/E_old); 1/T_τ = C ln τ with τ = 2, 3, ...
/// so T is finite from the start.
fn anneal(base: &Matrix4<f64>, cost: &SeatingCost, parameters: &AnnealingParameters, stream: &mut Stream) -> Walk {
    let b: [[f64; 4]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| base[(i, j)]));
    // E is zero at an exact fit and may round below it: the floor keeps every ratio finite.
    let energy = |theta: &[f64; 6]| {
        // base · R_H(Θ) = [B_R·Rθ | B_R·t + B_t].
        let r = euler_zyx_rows(theta[3], theta[4], theta[5]);
        let a: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| b[i][0] * r[0][j] + b[i][1] * r[1][j] + b[i][2] * r[2][j]));
        let t: [f64; 3] = std::array::from_fn(|i| b[i][0] * theta[0] + b[i][1] * theta[1] + b[i][2] * theta[2] + b[i][3]);
        cost.at_rows(&a, &t).max(f64::MIN_POSITIVE)
    };
    let half_n = 0.5 * cost.count() as f64;
    let steps = [parameters.step_mm, parameters.step_mm, parameters.step_mm, parameters.step_rad, parameters.step_rad, parameters.step_rad];

    let mut current = [0.0; 6];
    let mut current_energy = energy(&current);
    let mut best = current;
    let mut best_energy = current_energy;
    let mut accepted = 0u64;
    let mut normals = [0.0; 6];
    for step in 0..parameters.iterations {
        for pair in normals.chunks_exact_mut(2) {
            (pair[0], pair[1]) = standard_normal_pair(stream);
        }
        let proposal: [f64; 6] = std::array::from_fn(|i| current[i] + steps[i] * normals[i]);
        let proposal_energy = energy(&proposal);
        let accept = proposal_energy <= current_energy || {
            let tau = step.saturating_add(2);
            let ratio = proposal_energy / current_energy;
            // ln u ≥ ln 2⁻⁵³ for the stream's u, so no draw accepts once the exponent is below
            // that. Checked first with the lower bounds ln r ≥ (r − 1)/r and ln τ ≥ ⌊log₂ τ⌋·ln 2,
            // which settle most rejections without a logarithm.
            let floor_log2_tau = f64::from(63 - tau.leading_zeros());
            let bound = half_n * parameters.cooling_c * floor_log2_tau * std::f64::consts::LN_2 * (ratio - 1.0) / ratio;
            bound < -SMALLEST_LOG_UNIFORM && {
                let log_acceptance = -half_n * parameters.cooling_c * (tau as f64).ln() * ratio.ln();
                log_acceptance > SMALLEST_LOG_UNIFORM && stream.uniform_open0().ln() < log_acceptance
            }
        };
        if accept {
            current = proposal;
            current_energy = proposal_energy;
            accepted += 1;
            if proposal_energy < best_energy {
                best = proposal;
                best_energy = proposal_energy;
            }
        }
    }
    Walk { best, accepted }
}

/// ln of the smallest value `Stream::uniform_open0` returns (2⁻⁵³).
const SMALLEST_LOG_UNIFORM: f64 = -36.7368005696771;

/// Two independent standard normals by Marsaglia's polar method: the proposals' hot
/// path, without the trigonometry of Box-Muller.
fn standard_normal_pair(stream: &mut Stream) -> (f64, f64) {
    loop {
        let u = 2.0 * stream.uniform() - 1.0;
        let v = 2.0 * stream.uniform() - 1.0;
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            let factor = (-2.0 * s.ln() / s).sqrt();
            return (u * factor, v * factor);
        }
    }
}

impl Registration for Annealing {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        Fitted::new(self.sites.clone(), FittedKind::Annealing { pose: Pose::of(&self.matrix), annealing: self.details.clone() })
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        Some(self.matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::fixture::{ids, seatings, tase2018_sites, training};
    use crate::registration::{Combinatorial, CombinatorialParameters, DEFAULT_MIN_ALTITUDE_MM, ThreePoint};

    /// tase2018-style: the layout of `docs/formats.md`, a known transform with the robot base about
    /// 790 mm beside the pattern, 0.1 mm seating noise per axis, 5 reps.
    fn noisy_training(list: &[&str], seed: u64) -> (Matrix4<f64>, Vec<TrainingSeating>) {
        let sites = tase2018_sites();
        let truth = rigid_from_parts(&rotation_from_euler_zyx(0.002, -0.001, std::f64::consts::FRAC_PI_2 + 0.01), &Vector3::new(375.0, -790.0, 8.0));
        let all = seatings(&sites, &truth, "registration", 5, 0.1, &mut Stream::for_node(seed, "sa-fixture"));
        let (training_seatings, points) = training(&ids(list), &sites, &all);
        let base = if list.len() == 3 {
            ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).unwrap().matrix().unwrap()
        } else {
            Combinatorial::fit(&points, &CombinatorialParameters::default()).unwrap().matrix().unwrap()
        };
        (base, training_seatings)
    }

    #[test]
    fn identical_results_in_pools_of_one_and_two_threads() {
        use rayon::prelude::*;
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 11);
        let parameters = AnnealingParameters { iterations: 3_000, ..Default::default() };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                (0..6)
                    .into_par_iter()
                    .map(|variant| {
                        let mut stream = Stream::for_node(2018, &format!("sa-{variant}"));
                        let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut stream).unwrap();
                        serde_json::to_string(&fit.describe()).unwrap()
                    })
                    .collect::<Vec<_>>()
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one, two);
        assert_ne!(one[0], one[1], "distinct streams give distinct walks");
    }

    #[test]
    fn never_ends_worse_than_the_base_and_records_the_walk() {
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 3);
        let parameters = AnnealingParameters { iterations: 5_000, ..Default::default() };
        let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut Stream::for_node(3, "sa")).unwrap();
        let d = fit.details();
        assert!(d.final_cost_mm2 <= d.initial_cost_mm2);
        assert!(d.least_squares_cost_mm2 <= d.final_cost_mm2 * (1.0 + 1e-12));
        assert!(d.accepted_moves > 0 && d.accepted_moves <= 5_000, "{}", d.accepted_moves);
        assert_eq!((d.iterations, d.seatings), (5_000, 15));
        let matrix = fit.matrix().unwrap();
        let theta = [d.theta.x_mm, d.theta.y_mm, d.theta.z_mm, d.theta.alpha_rad, d.theta.beta_rad, d.theta.gamma_rad];
        assert!((matrix - base * modifier(&theta)).norm() < 1e-12);
        assert!((d.final_cost_mm2 - direct_cost(&matrix, &training_seatings)).abs() < 1e-12);
    }

    #[test]
    fn a_clustering_base_is_refused_by_name() {
        use crate::registration::{Clustering, ClusteringParameters, TrainingPoint};
        let (_, training_seatings) = noisy_training(&["S01", "S02", "S05"], 1);
        let corners: Vec<TrainingPoint> = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0)]
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| TrainingPoint { site: format!("C{i}"), n: Vector3::new(x, y, 0.0), r: Vector3::new(y, -x, 0.0) })
            .collect();
        let mut stream = Stream::for_node(1, "c");
        let clustering = Clustering::fit(&corners, &ClusteringParameters::with_k(2), &mut stream).unwrap();
        let err = Annealing::fit_on(&clustering, "clustering", &training_seatings, &AnnealingParameters::default(), &mut stream).unwrap_err();
        assert!(err.to_string().contains("clustering"), "{err}");
    }

    #[test]
    fn zero_iterations_return_the_base() {
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 1);
        let parameters = AnnealingParameters { iterations: 0, ..Default::default() };
        let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut Stream::for_node(1, "sa")).unwrap();
        assert_eq!(fit.matrix().unwrap(), base);
        assert_eq!(fit.details().accepted_moves, 0);
    }

    #[test]
    fn refuses_bad_parameters_and_empty_seatings() {
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 1);
        let mut stream = Stream::for_node(1, "sa");
        for parameters in [
            AnnealingParameters { cooling_c: 0.0, ..Default::default() },
            AnnealingParameters { step_mm: -1.0, ..Default::default() },
            AnnealingParameters { step_rad: f64::NAN, ..Default::default() },
        ] {
            let err = Annealing::fit(&base, &training_seatings, &parameters, &mut stream).unwrap_err();
            assert!(matches!(err, RegistrationError::InvalidParameter { .. }), "{err}");
        }
        let err = Annealing::fit(&base, &[], &AnnealingParameters::default(), &mut stream).unwrap_err();
        assert!(matches!(err, RegistrationError::NoTrainingSeatings { .. }));
    }

    /// With the default steps (0.05 mm, 0.0002 rad, C = 2) the walk accepts well under 1 %
    /// of proposals near the optimum, so how long it needs depends on the base's lever
    /// arm: over 20 seeds, 20 000 steps bring every Small 3-point run within 2 % of the
    /// least-squares optimum (worst 1.75 %) but only half of the Large 3-point runs;
    /// Large 5-point needs 200 000 steps (worst 1.6 %), Large 3-point 400 000 (worst 1.25 %).
    #[test]
    fn final_cost_comes_within_two_percent_of_the_least_squares_optimum() {
        for (list, iterations) in
            [(&["S01", "S02", "S05"][..], 20_000u64), (&["S01", "S04", "S13", "S16", "S10"][..], 200_000), (&["S01", "S04", "S13"][..], 400_000)]
        {
            for seed in 0..2 {
                let (base, training_seatings) = noisy_training(list, seed);
                let parameters = AnnealingParameters { iterations, ..Default::default() };
                let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut Stream::for_node(seed, "sa")).unwrap();
                let d = fit.details();
                let ratio = d.final_cost_mm2 / d.least_squares_cost_mm2;
                assert!((1.0..1.02).contains(&ratio), "{list:?} seed {seed}: E/E_ls = {ratio} after {iterations} steps");
                assert!(d.from_least_squares_translation_mm < 0.05 && d.from_least_squares_rotation_rad < 1e-3, "{d:?}");
            }
        }
    }
}
