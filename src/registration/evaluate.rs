//! Scoring a fitted registration: one translation error per scored seating (`docs/methods.md`).

use std::collections::HashMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::Registration;
use super::error::RegistrationError;
use crate::data::model::{Name, Seating, Site};

/// The error of one scored seating under one variant: what the evaluation node
/// produces, the tables read, the report draws and `errors.csv` lists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoredSeating {
    pub variant: Name,
    pub site: Name,
    pub rep: u32,
    pub phase: Name,
    /// |map(p_R; target = site) − p_N| (mm).
    pub e_mm: f64,
    /// The site's distance from the origin of N (mm).
    pub distance_mm: f64,
    /// The reading mapped into N (mm).
    pub mapped_mm: [f64; 3],
    /// The site's position in N (mm).
    pub truth_mm: [f64; 3],
}

/// One row per seating, in the seatings' order.
pub fn evaluate(variant: &str, registration: &dyn Registration, sites: &[Site], seatings: &[Seating]) -> Result<Vec<ScoredSeating>, RegistrationError> {
    let positions: HashMap<&str, &Vector3<f64>> = sites.iter().map(|s| (s.id.as_str(), &s.position)).collect();
    seatings
        .iter()
        .map(|seating| {
            let truth = **positions.get(seating.site.as_str()).ok_or_else(|| RegistrationError::UnknownSite {
                site: seating.site.to_string(),
                context: format!("scored seating (phase {}, rep {})", seating.phase, seating.rep),
            })?;
            let mapped = registration.map(&seating.position, &truth);
            Ok(ScoredSeating {
                variant: variant.into(),
                site: seating.site.clone(),
                rep: seating.rep,
                phase: seating.phase.clone(),
                e_mm: (mapped - truth).norm(),
                distance_mm: truth.norm(),
                mapped_mm: mapped.into(),
                truth_mm: truth.into(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rotation_from_euler_zyx};
    use crate::random::Stream;
    use crate::registration::fixture::{ids, seatings, tase2018_sites, training};
    use crate::registration::{DEFAULT_MIN_ALTITUDE_MM, ThreePoint};

    #[test]
    fn one_row_per_seating_with_error_and_distance() {
        let sites = tase2018_sites();
        let truth = rigid_from_parts(&rotation_from_euler_zyx(0.0, 0.0, 0.5), &Vector3::new(100.0, 0.0, 0.0));
        let exact = seatings(&sites, &truth, "registration", 1, 0.0, &mut Stream::for_node(0, "e"));
        let (_, points) = training(&ids(&["S01", "S04", "S13"]), &sites, &exact);
        let registration = ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).unwrap();
        let mut scored = exact.clone();
        scored[15].position += Vector3::new(0.3, 0.4, 0.0);
        scored[15].phase = "verification".into();
        let rows = evaluate("large-3pt", &registration, &sites, &scored).unwrap();
        assert_eq!(rows.len(), 16);
        assert_eq!((rows[15].site.as_str(), rows[15].phase.as_str(), rows[15].variant.as_str()), ("S16", "verification", "large-3pt"));
        assert!((rows[15].e_mm - 0.5).abs() < 1e-9, "{}", rows[15].e_mm);
        assert!((rows[15].distance_mm - 750f64.hypot(525.0)).abs() < 1e-12);
        assert!(rows[..15].iter().all(|r| r.e_mm < 1e-9));
        assert_eq!(rows[0].truth_mm, [0.0; 3]);
        assert_eq!(rows[15].truth_mm, [750.0, 525.0, 0.0]);
    }

    #[test]
    fn unknown_site_is_an_error_naming_it() {
        let sites = tase2018_sites();
        let truth = rigid_from_parts(&rotation_from_euler_zyx(0.0, 0.0, 0.0), &Vector3::zeros());
        let mut scored = seatings(&sites, &truth, "verification", 1, 0.0, &mut Stream::for_node(0, "e"));
        let (_, points) = training(&ids(&["S01", "S04", "S13"]), &sites, &scored);
        let registration = ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).unwrap();
        scored[1].site = "S99".into();
        let err = evaluate("v", &registration, &sites, &scored).unwrap_err();
        assert!(err.to_string().contains("S99"), "{err}");
    }
}
