//! Scoring a fitted registration: one translation error per scored seating (SPEC §4).

use std::collections::HashMap;

use nalgebra::Vector3;

use super::Registration;
use super::error::RegistrationError;
use crate::data::model::{Seating, Site};

/// The error of one scored seating.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorRow {
    pub variant: String,
    pub site: String,
    pub rep: u32,
    pub phase: String,
    /// |map(p_R; target = site) − p_N| (mm).
    pub e_mm: f64,
    /// The site's distance from the origin of N (mm).
    pub distance_mm: f64,
    pub mapped: Vector3<f64>,
    pub truth: Vector3<f64>,
}

/// One row per seating, in the seatings' order.
pub fn evaluate(
    variant: &str,
    registration: &dyn Registration,
    sites: &[Site],
    seatings: &[Seating],
) -> Result<Vec<ErrorRow>, RegistrationError> {
    let positions: HashMap<&str, &Vector3<f64>> = sites.iter().map(|s| (s.id.as_str(), &s.position)).collect();
    seatings
        .iter()
        .map(|seating| {
            let truth = **positions.get(seating.site.as_str()).ok_or_else(|| RegistrationError::UnknownSite {
                site: seating.site.clone(),
                context: format!("scored seating (phase {}, rep {})", seating.phase, seating.rep),
            })?;
            let mapped = registration.map(&seating.position, &truth);
            Ok(ErrorRow {
                variant: variant.to_string(),
                site: seating.site.clone(),
                rep: seating.rep,
                phase: seating.phase.clone(),
                e_mm: (mapped - truth).norm(),
                distance_mm: truth.norm(),
                mapped,
                truth,
            })
        })
        .collect()
}
