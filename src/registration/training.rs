//! The inputs of the methods: one averaged point per training site, or every
//! individual training seating, each pairing the known N position with the R reading.

use std::collections::HashMap;

use nalgebra::Vector3;

use super::error::{RegistrationError, site_list};
use crate::data::model::{Name, Seating, Site};

/// One training site: its N position and the mean of its training readings in R
/// (three-point, combinatorial, clustering).
#[derive(Debug, Clone, PartialEq)]
pub struct TrainingPoint {
    pub site: String,
    pub n: Vector3<f64>,
    pub r: Vector3<f64>,
}

/// One individual training seating (least-squares, and annealing's cost).
#[derive(Debug, Clone, PartialEq)]
pub struct TrainingSeating {
    pub site: Name,
    pub n: Vector3<f64>,
    pub r: Vector3<f64>,
}

impl TrainingSeating {
    /// The seatings at `site_ids`, grouped in the listed site order (seating order within
    /// a site), joined to their N positions. Seatings at other sites are left out; the
    /// caller chooses the phase and reps.
    pub fn collect(site_ids: &[String], sites: &[Site], seatings: &[Seating]) -> Result<Vec<TrainingSeating>, RegistrationError> {
        check_unique(site_ids)?;
        let positions: HashMap<&str, &Vector3<f64>> = sites.iter().map(|s| (s.id.as_str(), &s.position)).collect();
        let mut collected = Vec::new();
        for id in site_ids {
            let n = positions.get(id.as_str()).ok_or_else(|| RegistrationError::UnknownSite { site: id.clone(), context: "the training sites".into() })?;
            let before = collected.len();
            collected.extend(seatings.iter().filter(|s| s.site == id).map(|s| TrainingSeating { site: id.into(), n: **n, r: s.position }));
            if collected.len() == before {
                return Err(RegistrationError::NoSeatings { site: id.clone() });
            }
        }
        check_finite(collected.iter().map(|s| (s.site.as_str(), &s.n, &s.r)))?;
        Ok(collected)
    }
}

/// One point per listed site: its N position and the mean R reading of its seatings.
pub fn mean_per_site(site_ids: &[String], seatings: &[TrainingSeating]) -> Result<Vec<TrainingPoint>, RegistrationError> {
    check_unique(site_ids)?;
    site_ids
        .iter()
        .map(|id| {
            let mut at_site = seatings.iter().filter(|s| s.site == id);
            let first = at_site.next().ok_or_else(|| RegistrationError::NoSeatings { site: id.clone() })?;
            let (sum, count) = at_site.fold((first.r, 1usize), |(sum, count), s| (sum + s.r, count + 1));
            Ok(TrainingPoint { site: id.clone(), n: first.n, r: sum / count as f64 })
        })
        .collect()
}

/// Sites listed once each and finite coordinates: what every fit needs of its points.
pub(crate) fn check_points(points: &[TrainingPoint]) -> Result<(), RegistrationError> {
    for (i, point) in points.iter().enumerate() {
        if points[..i].iter().any(|p| p.site == point.site) {
            return Err(RegistrationError::DuplicateSite { site: point.site.clone() });
        }
    }
    check_finite(points.iter().map(|p| (p.site.as_str(), &p.n, &p.r)))
}

pub(crate) fn check_seatings(seatings: &[TrainingSeating]) -> Result<(), RegistrationError> {
    check_finite(seatings.iter().map(|s| (s.site.as_str(), &s.n, &s.r)))
}

pub(crate) fn point_sites(points: &[TrainingPoint]) -> String {
    site_list(points.iter().map(|p| p.site.as_str()))
}

/// The distinct sites of the seatings, in order of first appearance.
pub(crate) fn seating_sites(seatings: &[TrainingSeating]) -> Vec<String> {
    let mut ids: Vec<String> = Vec::new();
    for s in seatings {
        if !ids.iter().any(|id| *id == s.site) {
            ids.push(s.site.to_string());
        }
    }
    ids
}

fn check_unique(site_ids: &[String]) -> Result<(), RegistrationError> {
    for (i, id) in site_ids.iter().enumerate() {
        if site_ids[..i].contains(id) {
            return Err(RegistrationError::DuplicateSite { site: id.clone() });
        }
    }
    Ok(())
}

fn check_finite<'a>(items: impl Iterator<Item = (&'a str, &'a Vector3<f64>, &'a Vector3<f64>)>) -> Result<(), RegistrationError> {
    for (site, n, r) in items {
        if !n.iter().chain(r.iter()).all(|v| v.is_finite()) {
            return Err(RegistrationError::NonFinite { site: site.to_string() });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn site(id: &str, x: f64) -> Site {
        Site { id: id.into(), position: Vector3::new(x, 0.0, 0.0) }
    }

    fn seating(site: &str, rep: u32, x: f64) -> Seating {
        Seating { robot: 0, phase: "registration".into(), site: site.into(), rep, position: Vector3::new(x, 1.0, 2.0), orientation: None }
    }

    #[test]
    fn collects_in_listed_order_and_averages_per_site() {
        let sites = [site("A", 0.0), site("B", 100.0)];
        let seatings = [seating("A", 1, 1.0), seating("B", 1, 10.0), seating("A", 2, 3.0), seating("B", 2, 20.0)];
        let ids = vec!["B".to_string(), "A".to_string()];
        let collected = TrainingSeating::collect(&ids, &sites, &seatings).unwrap();
        assert_eq!(collected.iter().map(|s| s.site.as_str()).collect::<Vec<_>>(), ["B", "B", "A", "A"]);
        let points = mean_per_site(&ids, &collected).unwrap();
        assert_eq!(points[0].r, Vector3::new(15.0, 1.0, 2.0));
        assert_eq!(points[1].r, Vector3::new(2.0, 1.0, 2.0));
        assert_eq!(points[1].n, Vector3::zeros());
    }

    #[test]
    fn names_unknown_duplicate_and_unseated_sites() {
        let sites = [site("A", 0.0), site("B", 1.0)];
        let seatings = [seating("A", 1, 1.0)];
        let err = TrainingSeating::collect(&["Z".into()], &sites, &seatings).unwrap_err();
        assert!(err.to_string().contains("Z"), "{err}");
        let err = TrainingSeating::collect(&["B".into()], &sites, &seatings).unwrap_err();
        assert_eq!(err, RegistrationError::NoSeatings { site: "B".into() });
        let err = TrainingSeating::collect(&["A".into(), "A".into()], &sites, &seatings).unwrap_err();
        assert_eq!(err, RegistrationError::DuplicateSite { site: "A".into() });
    }
}
