//! Simulated-annealing refinement of a single-matrix registration, eqs. (8)-(15).
//!
//! Θ = (x, y, z, α, β, γ) parameterises the modifier R_H(Θ) = Trans(x,y,z)·Rz(γ)·Ry(β)·Rx(α);
//! a seating maps as N_H_R · R_H(Θ) · p_R (eq. 10). With σ² integrated out of the
//! posterior (14) under the prior σ⁻², p(Θ | data) ∝ E(Θ)^(−n/2), E of eq. (9).

use nalgebra::{Matrix4, Vector3};
use serde::{Deserialize, Serialize};

use super::error::{RegistrationError, site_list};
use super::fitted::{AnnealingDetails, AnnealingTheta, Fitted, Method, row_major};
use super::least_squares::LeastSquares;
use super::seating_cost::{SeatingCost, direct_cost};
use super::training::{TrainingSeating, check_seatings, seating_sites};
use super::Registration;
use crate::geometry::{apply, nearest_rotation, rigid_from_parts, rotation_angle, rotation_from_euler_zyx, rotation_part, translation_part};
use crate::random::Stream;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnnealingParameters {
    pub iterations: u64,
    /// C of the cooling schedule T_τ = 1 / (C ln τ), eq. (15).
    pub cooling_c: f64,
    /// Standard deviation of the Gaussian proposal for x, y, z (mm).
    pub step_mm: f64,
    /// Standard deviation of the Gaussian proposal for α, β, γ (rad).
    pub step_rad: f64,
}

impl Default for AnnealingParameters {
    fn default() -> Self {
        AnnealingParameters { iterations: 20_000, cooling_c: 2.0, step_mm: 0.05, step_rad: 0.0002 }
    }
}

impl AnnealingParameters {
    fn check(&self) -> Result<(), RegistrationError> {
        let invalid = |name, value: f64, expected| RegistrationError::InvalidParameter { name, value: value.to_string(), expected };
        if !(self.cooling_c.is_finite() && self.cooling_c > 0.0) {
            return Err(invalid("cooling_c", self.cooling_c, "a finite number > 0"));
        }
        if !(self.step_mm.is_finite() && self.step_mm >= 0.0) {
            return Err(invalid("step_mm", self.step_mm, "a finite length >= 0 mm"));
        }
        if !(self.step_rad.is_finite() && self.step_rad >= 0.0) {
            return Err(invalid("step_rad", self.step_rad, "a finite angle >= 0 rad"));
        }
        Ok(())
    }
}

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

    pub fn details(&self) -> &AnnealingDetails {
        &self.details
    }
}

struct Walk {
    best: [f64; 6],
    accepted: u64,
}

/// The annealing chain. Log posterior −(n/2)·ln E; acceptance min(1, (p_new/p_old)^(1/T))
/// taken in log space; 1/T_τ = C ln τ with τ = 2, 3, ... so T is finite from the start.
fn anneal(base: &Matrix4<f64>, cost: &SeatingCost, parameters: &AnnealingParameters, stream: &mut Stream) -> Walk {
    let base_rotation = rotation_part(base);
    let base_translation = translation_part(base);
    let energy = |theta: &[f64; 6]| {
        let rotation = base_rotation * rotation_from_euler_zyx(theta[3], theta[4], theta[5]);
        let translation = base_translation + base_rotation * Vector3::new(theta[0], theta[1], theta[2]);
        cost.at(&rotation, &translation)
    };
    // E is zero at an exact fit and may round below it: floor it so ln E stays finite.
    let log_posterior = |e: f64| -0.5 * cost.count() as f64 * e.max(f64::MIN_POSITIVE).ln();
    let steps = [parameters.step_mm, parameters.step_mm, parameters.step_mm, parameters.step_rad, parameters.step_rad, parameters.step_rad];

    let mut current = [0.0; 6];
    let mut current_log_posterior = log_posterior(energy(&current));
    let mut best = current;
    let mut best_energy = energy(&current);
    let mut accepted = 0u64;
    for step in 0..parameters.iterations {
        let inverse_temperature = parameters.cooling_c * (step as f64 + 2.0).ln();
        let proposal: [f64; 6] = std::array::from_fn(|i| current[i] + steps[i] * stream.normal());
        let proposal_energy = energy(&proposal);
        let proposal_log_posterior = log_posterior(proposal_energy);
        let log_acceptance = inverse_temperature * (proposal_log_posterior - current_log_posterior);
        if log_acceptance >= 0.0 || stream.uniform_open0().ln() < log_acceptance {
            current = proposal;
            current_log_posterior = proposal_log_posterior;
            accepted += 1;
            if proposal_energy < best_energy {
                best = proposal;
                best_energy = proposal_energy;
            }
        }
    }
    Walk { best, accepted }
}

impl Registration for Annealing {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        let mut fitted = Fitted::new(Method::Annealing, self.sites.clone(), Some(&self.matrix));
        fitted.annealing = Some(self.details.clone());
        fitted
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        Some(self.matrix)
    }
}
