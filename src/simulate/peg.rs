//! One-shot peg-in-hole trials (Section V). The peg goes where the variant's registration
//! says the hole is, so its lateral misalignment is that variant's registration error at
//! the site plus trial-to-trial noise. The gripper is stiffer along its actuation axis
//! (x of N at 0 degrees, y at 90), so it captures less misalignment along that axis:
//! a trial succeeds when the misalignment, normalised by the two tolerances, is at most 1.
//!
//! With fixed success counts (reconstructing the paper's Table III), the simulated
//! normalised misalignments only order the trials: a variant with m successes out of n
//! fails its n - m most misaligned trials (ties: the earlier trial in output order fails).
//! That changes `success` only: `model_success` keeps what the capture model gave.

use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};

use nalgebra::Vector3;

use super::error::SimulateError;
use super::testbed::{PegPlan, ROTATIONS_DEG};
use crate::data::model::{Name, PegTrial, Site};
use crate::random::Stream;

/// A variant's registration error at a site: mapped position minus true position, in N (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct SiteError {
    pub variant: Name,
    pub site: Name,
    pub error_n: Vector3<f64>,
}

/// A trial with the misalignment that decided it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedTrial {
    pub trial: PegTrial,
    /// Lateral misalignment in N (mm): x, y.
    pub misalignment_mm: [f64; 2],
    /// Misalignment over the capture tolerances; the capture model succeeds at <= 1.
    pub normalised_misalignment: f64,
}

/// The id of the stream of one trial's noise is "simulate/peg,{variant},{site},{rotation},{rep}"
/// (commas separate the parts: ids never contain one). This writes all but the rep into
/// `id`, which serves every rep of the site and rotation.
fn trial_stream_prefix(id: &mut String, variant: &str, site: &str, rotation_deg: f64) {
    use std::fmt::Write;
    id.clear();
    // Writing to a String cannot fail.
    let _ = write!(id, "simulate/peg,{variant},{site},{rotation_deg},");
}

/// The prefix in `id` completed with `rep`.
fn trial_stream_id(id: &mut String, prefix: usize, rep: u32) {
    use std::fmt::Write;
    id.truncate(prefix);
    let _ = write!(id, "{rep}");
}

/// Every trial: variants in order of first appearance in `errors`, then sites in `sites`
/// order, then rotation, then rep. Every variant needs exactly one error at every site.
pub fn simulate(plan: &PegPlan, sites: &[Site], errors: &[SiteError], seed: u64) -> Result<Vec<SimulatedTrial>, SimulateError> {
    for (name, value) in [("tolerance_actuation_mm", plan.tolerance_actuation_mm), ("tolerance_orthogonal_mm", plan.tolerance_orthogonal_mm)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SimulateError::Peg(format!("{name} is {value}, expected a finite number > 0")));
        }
    }
    if !(plan.trial_noise_mm.is_finite() && plan.trial_noise_mm >= 0.0) {
        return Err(SimulateError::Peg(format!("trial_noise_mm is {}, expected a finite number >= 0", plan.trial_noise_mm)));
    }
    let variants = variants_in_order(errors);
    let by_key = check_errors(sites, errors, &variants)?;
    if let Some(counts) = &plan.match_successes {
        for (variant, _) in counts {
            if !variants.contains(&variant.as_str()) {
                return Err(SimulateError::Peg(format!(
                    "match_successes names variant {variant}, expected one of the variants with site errors: {}",
                    variants.join(", ")
                )));
            }
        }
    }

    let mut all = Vec::new();
    let mut id = String::new();
    for variant in &variants {
        let mut trials = Vec::new();
        for site in sites {
            let Some(error) = by_key.get(&(*variant, site.id.as_str())) else {
                return Err(SimulateError::Peg(format!("variant {variant} has no error at site {}", site.id)));
            };
            for rotation_deg in ROTATIONS_DEG {
                trial_stream_prefix(&mut id, variant, &site.id, rotation_deg);
                let prefix = id.len();
                for rep in 1..=plan.reps {
                    trial_stream_id(&mut id, prefix, rep);
                    trials.push(one_trial(plan, error, rotation_deg, rep, seed, &id));
                }
            }
        }
        if let Some(&(_, count)) = plan.match_successes.as_ref().and_then(|c| c.iter().find(|(v, _)| v == variant)) {
            fix_success_count(&mut trials, variant, count)?;
        }
        all.extend(trials);
    }
    Ok(all)
}

/// One trial, its noise from the stream `id`.
fn one_trial(plan: &PegPlan, error: &SiteError, rotation_deg: f64, rep: u32, seed: u64, id: &str) -> SimulatedTrial {
    let mut stream = Stream::for_node(seed, id);
    let dx = error.error_n.x + stream.gaussian(0.0, plan.trial_noise_mm);
    let dy = error.error_n.y + stream.gaussian(0.0, plan.trial_noise_mm);
    let (along_actuation, across) = if rotation_deg == 0.0 { (dx, dy) } else { (dy, dx) };
    let normalised = (along_actuation / plan.tolerance_actuation_mm).hypot(across / plan.tolerance_orthogonal_mm);
    SimulatedTrial {
        trial: PegTrial {
            variant: error.variant.clone(),
            site: error.site.clone(),
            rotation_deg,
            rep,
            success: normalised <= 1.0,
            model_success: Some(normalised <= 1.0),
            peak_force_n: None,
        },
        misalignment_mm: [dx, dy],
        normalised_misalignment: normalised,
    }
}

/// Makes exactly `count` of `trials` succeed: the most misaligned ones fail. The capture
/// model's own outcome (`model_success`) is left as it was.
fn fix_success_count(trials: &mut [SimulatedTrial], variant: &str, count: u32) -> Result<(), SimulateError> {
    let count = count as usize;
    if count > trials.len() {
        return Err(SimulateError::Peg(format!("variant {variant}: {count} successes asked, expected at most the {} trials", trials.len())));
    }
    let mut order: Vec<usize> = (0..trials.len()).collect();
    order.sort_by(|&a, &b| match trials[b].normalised_misalignment.total_cmp(&trials[a].normalised_misalignment) {
        Ordering::Equal => a.cmp(&b),
        unequal => unequal,
    });
    let failures = trials.len() - count;
    for (rank, &index) in order.iter().enumerate() {
        trials[index].trial.success = rank >= failures;
    }
    Ok(())
}

fn variants_in_order(errors: &[SiteError]) -> Vec<&str> {
    let mut variants: Vec<&str> = Vec::new();
    for error in errors {
        if !variants.contains(&error.variant.as_str()) {
            variants.push(&error.variant);
        }
    }
    variants
}

/// Checks the site errors (each finite, at a known site, one per variant and site) and
/// indexes them by (variant, site).
fn check_errors<'a>(sites: &[Site], errors: &'a [SiteError], variants: &[&str]) -> Result<HashMap<(&'a str, &'a str), &'a SiteError>, SimulateError> {
    if errors.is_empty() {
        return Err(SimulateError::Peg("no site errors given, expected one per variant and site".into()));
    }
    let site_ids: HashSet<&str> = sites.iter().map(|s| s.id.as_str()).collect();
    let mut by_key = HashMap::with_capacity(errors.len());
    for error in errors {
        if !site_ids.contains(error.site.as_str()) {
            return Err(SimulateError::Peg(format!("variant {} has an error at site {}, expected one of the testbed's sites", error.variant, error.site)));
        }
        if !error.error_n.iter().all(|v| v.is_finite()) {
            return Err(SimulateError::Peg(format!(
                "variant {} at site {}: error {:?}, expected finite numbers",
                error.variant,
                error.site,
                error.error_n.as_slice()
            )));
        }
        if by_key.insert((error.variant.as_str(), error.site.as_str()), error).is_some() {
            return Err(SimulateError::Peg(format!("variant {} has two errors at site {}, expected one", error.variant, error.site)));
        }
    }
    for variant in variants {
        if let Some(site) = sites.iter().find(|s| !by_key.contains_key(&(*variant, s.id.as_str()))) {
            return Err(SimulateError::Peg(format!("variant {variant} has no error at site {}, expected one at every site", site.id)));
        }
    }
    Ok(by_key)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(match_successes: Option<Vec<(String, u32)>>) -> PegPlan {
        PegPlan { experiment: "x.toml".into(), reps: 5, tolerance_actuation_mm: 0.8, tolerance_orthogonal_mm: 1.2, trial_noise_mm: 0.0, match_successes }
    }

    fn sites() -> Vec<Site> {
        ["A", "B"].iter().map(|id| Site { id: id.to_string(), position: Vector3::zeros() }).collect()
    }

    fn errors(variant: &str, a: Vector3<f64>, b: Vector3<f64>) -> Vec<SiteError> {
        vec![SiteError { variant: variant.into(), site: "A".into(), error_n: a }, SiteError { variant: variant.into(), site: "B".into(), error_n: b }]
    }

    #[test]
    fn the_stiff_axis_captures_less_and_rotation_swaps_it() {
        // 1.0 mm along x: beyond 0.8 (actuation along x at 0 deg), within 1.2 at 90 deg.
        let trials = simulate(&plan(None), &sites(), &errors("v", Vector3::new(1.0, 0.0, 0.3), Vector3::zeros()), 1).unwrap();
        assert_eq!(trials.len(), 2 * 2 * 5);
        let at_a = |rotation: f64| trials.iter().filter(|t| t.trial.site == "A" && t.trial.rotation_deg == rotation).all(|t| t.trial.success);
        assert!(!at_a(0.0));
        assert!(at_a(90.0));
        assert!(trials.iter().all(|t| t.trial.model_success == Some(t.trial.success)));
        assert!((trials[0].normalised_misalignment - 1.25).abs() < 1e-12);
        assert!((trials[5].normalised_misalignment - 1.0 / 1.2).abs() < 1e-12);
        assert!(trials.iter().filter(|t| t.trial.site == "B").all(|t| t.trial.success));
    }

    #[test]
    fn matched_counts_fail_the_most_misaligned_first() {
        let plan = plan(Some(vec![("v".into(), 13)]));
        let trials = simulate(&plan, &sites(), &errors("v", Vector3::new(0.5, 0.0, 0.0), Vector3::new(0.0, 0.2, 0.0)), 1).unwrap();
        assert_eq!(trials.iter().filter(|t| t.trial.success).count(), 13);
        // Every trial is within the tolerances, so the capture model itself fails none.
        assert!(trials.iter().all(|t| t.trial.model_success == Some(true)));
        // Site A at 0 deg is the most misaligned (0.5 / 0.8), then site A at 90 (0.5 / 1.2):
        // all five of the first and the first two (ties: earlier first) of the second fail.
        let failed: Vec<(String, f64, u32)> =
            trials.iter().filter(|t| !t.trial.success).map(|t| (t.trial.site.to_string(), t.trial.rotation_deg, t.trial.rep)).collect();
        let expected: Vec<(String, f64, u32)> = (1..=5).map(|r| ("A".to_string(), 0.0, r)).chain((1..=2).map(|r| ("A".to_string(), 90.0, r))).collect();
        assert_eq!(failed, expected);
    }

    #[test]
    fn a_count_above_the_trials_is_an_error() {
        let plan = plan(Some(vec![("v".into(), 21)]));
        let message = simulate(&plan, &sites(), &errors("v", Vector3::zeros(), Vector3::zeros()), 1).unwrap_err().to_string();
        assert_eq!(message, "peg trials: variant v: 21 successes asked, expected at most the 20 trials");
    }

    #[test]
    fn missing_unknown_and_nan_errors_are_refused() {
        let mut partial = errors("v", Vector3::zeros(), Vector3::zeros());
        partial.pop();
        assert!(simulate(&plan(None), &sites(), &partial, 1).unwrap_err().to_string().contains("variant v has no error at site B"));
        let nan = errors("v", Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros());
        assert!(simulate(&plan(None), &sites(), &nan, 1).unwrap_err().to_string().contains("expected finite numbers"));
        let plan = plan(Some(vec![("w".into(), 3)]));
        let message = simulate(&plan, &sites(), &errors("v", Vector3::zeros(), Vector3::zeros()), 1).unwrap_err().to_string();
        assert!(message.contains("match_successes names variant w, expected one of the variants with site errors: v"), "{message}");
    }

    #[test]
    fn trial_noise_is_seeded_per_trial() {
        let mut noisy = plan(None);
        noisy.trial_noise_mm = 0.1;
        let errs = errors("v", Vector3::new(0.7, 0.0, 0.0), Vector3::zeros());
        let a = simulate(&noisy, &sites(), &errs, 5).unwrap();
        assert_eq!(a, simulate(&noisy, &sites(), &errs, 5).unwrap());
        assert_ne!(a, simulate(&noisy, &sites(), &errs, 6).unwrap());
    }
}
