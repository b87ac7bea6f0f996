//! The unit check: a rigid registration assumes the seatings (R) and the sites (N) are in
//! one unit. A UR controller reports metres and a site file is often drawn in
//! millimetres; fitted rigidly, such a pair gives collinear-looking triangles or a pose
//! hundreds of millimetres off, so the scale s of the least-squares similarity R -> N
//! (Umeyama 1991) of every training set is checked first, and |s − 1| beyond
//! `[cell] scale_tolerance` is refused, saying which unit each file looks like.

use std::fmt;
use std::path::PathBuf;

use nalgebra::Vector3;

use crate::data::model::{Seating, Site};
use crate::geometry::umeyama;

/// `[cell] scale_tolerance` when the file does not set it: a kinematic error of a few
/// tenths of a millimetre over a metre fits at 1 ± 0.001 (crpi-ur5 at about 1.0006), a
/// unit mix-up at 1000, 25.4 or their inverses.
pub const DEFAULT_SCALE_TOLERANCE: f64 = 0.02;

/// Millimetres per inch.
const MM_PER_INCH: f64 = 25.4;
/// How far from an exact unit ratio a scale may be and still be named for it: kinematic
/// error and noise move it by far less.
const UNIT_RATIO_SLACK: f64 = 0.1;

/// The scale s of the similarity R -> N fitted to each training site's mean seating
/// (`seatings` at `site_ids`, averaged per site) against the site's position. `None` when
/// no scale can be had (fewer than two sites with seatings, or all at one place): the
/// fit's own checks then say what is wrong.
pub fn training_scale(site_ids: &[String], sites: &[Site], seatings: &[&Seating]) -> Option<f64> {
    let mut n = Vec::with_capacity(site_ids.len());
    let mut r = Vec::with_capacity(site_ids.len());
    for id in site_ids {
        let Some(site) = sites.iter().find(|s| &s.id == id) else { continue };
        let (sum, count) = seatings.iter().filter(|s| s.site == id).fold((Vector3::zeros(), 0usize), |(sum, count), s| (sum + s.position, count + 1));
        if count > 0 {
            r.push(sum / count as f64);
            n.push(site.position);
        }
    }
    umeyama(&r, &n).ok().map(|fit| fit.scale)
}

/// What a scale far from 1 most likely means, the file in the wrong unit first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LikelyUnits {
    SeatingsInMetres,
    SitesInMetres,
    SeatingsInInches,
    SitesInInches,
    Unknown,
}

impl LikelyUnits {
    /// s ≈ 1000: the seatings span a thousandth of the sites (metres against
    /// millimetres); s ≈ 25.4: inches; their inverses the other way round.
    pub fn of(scale: f64) -> LikelyUnits {
        let near = |ratio: f64| (scale / ratio).ln().abs() < UNIT_RATIO_SLACK.ln_1p();
        if near(1000.0) {
            LikelyUnits::SeatingsInMetres
        } else if near(1e-3) {
            LikelyUnits::SitesInMetres
        } else if near(MM_PER_INCH) {
            LikelyUnits::SeatingsInInches
        } else if near(1.0 / MM_PER_INCH) {
            LikelyUnits::SitesInInches
        } else {
            LikelyUnits::Unknown
        }
    }

    /// "seatings look like metres; sites like millimetres", or `None` for an unknown ratio.
    pub fn sentence(self) -> Option<&'static str> {
        Some(match self {
            LikelyUnits::SeatingsInMetres => "seatings look like metres; sites like millimetres",
            LikelyUnits::SitesInMetres => "sites look like metres; seatings like millimetres",
            LikelyUnits::SeatingsInInches => "seatings look like inches; sites like millimetres",
            LikelyUnits::SitesInInches => "sites look like inches; seatings like millimetres",
            LikelyUnits::Unknown => return None,
        })
    }

    /// What to do: which file to multiply, and by what.
    fn remedy(self) -> Option<&'static str> {
        Some(match self {
            LikelyUnits::SeatingsInMetres => "multiply the seatings' coordinates by 1000",
            LikelyUnits::SitesInMetres => "multiply the sites' coordinates by 1000",
            LikelyUnits::SeatingsInInches => "multiply the seatings' coordinates by 25.4",
            LikelyUnits::SitesInInches => "multiply the sites' coordinates by 25.4",
            LikelyUnits::Unknown => return None,
        })
    }
}

/// A training set whose seatings fit the sites at a scale beyond the tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleMismatch {
    pub seatings_file: PathBuf,
    pub sites_file: PathBuf,
    /// s of the similarity R -> N.
    pub scale: f64,
    pub tolerance: f64,
    /// Whose training set: "variant `ls`", "sweep `ls-size` (its pool)", "phase `registration`".
    pub training: String,
    /// How many other training sets (of variants or sweeps) are off too.
    pub others: usize,
    /// What the command offers instead (export's `--accept-scale`), as a last sentence.
    pub hint: Option<String>,
}

impl ScaleMismatch {
    /// The finding when `scale` is beyond `tolerance` of 1, else `None`.
    pub fn check(scale: f64, tolerance: f64, training: String, seatings_file: PathBuf, sites_file: PathBuf) -> Option<ScaleMismatch> {
        // A NaN scale cannot come from finite data; it is let through to the fit's checks.
        ((scale - 1.0).abs() > tolerance).then_some(ScaleMismatch { seatings_file, sites_file, scale, tolerance, training, others: 0, hint: None })
    }

    pub fn units(&self) -> LikelyUnits {
        LikelyUnits::of(self.scale)
    }
}

/// Four significant figures, and the inverse for scales below 1 (`0.001000 (1/1000)`).
fn scale_text(scale: f64) -> String {
    if scale >= 0.1 { format!("{scale:.4}") } else { format!("{scale:.4e} (1/{:.2})", 1.0 / scale) }
}

impl fmt::Display for ScaleMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (seatings, sites) = (self.seatings_file.display(), self.sites_file.display());
        let units = self.units();
        match units {
            LikelyUnits::SeatingsInMetres | LikelyUnits::SeatingsInInches => write!(f, "{seatings}: columns x_mm, y_mm, z_mm: ")?,
            LikelyUnits::SitesInMetres | LikelyUnits::SitesInInches => write!(f, "{sites}: columns x_mm, y_mm, z_mm: ")?,
            LikelyUnits::Unknown => write!(f, "{seatings} and {sites}: columns x_mm, y_mm, z_mm: ")?,
        }
        if let Some(sentence) = units.sentence() {
            write!(f, "{sentence}: ")?;
        }
        let also = match self.others {
            0 => String::new(),
            1 => " (and of 1 other training set)".to_string(),
            n => format!(" (and of {n} other training sets)"),
        };
        write!(
            f,
            "the training seatings of {}{also} fit the sites at scale {} (the similarity R -> N of {seatings} onto {sites}, Umeyama 1991), expected 1 within {} (`[cell] scale_tolerance`)",
            self.training,
            scale_text(self.scale),
            self.tolerance
        )?;
        match units.remedy() {
            Some(remedy) => write!(f, "; both files are read in millimetres: {remedy}")?,
            None => write!(f, "; both files are read in millimetres, and a rigid fit needs one unit in both")?,
        }
        match &self.hint {
            Some(hint) => write!(f, ". {hint}"),
            None => Ok(()),
        }
    }
}

impl std::error::Error for ScaleMismatch {}

#[cfg(test)]
mod tests {
    use super::*;

    fn site(id: &str, x: f64, y: f64) -> Site {
        Site { id: id.into(), position: Vector3::new(x, y, 11.0) }
    }

    fn seating(site: &str, rep: u32, p: Vector3<f64>) -> Seating {
        Seating { robot: 0, phase: "registration".into(), site: site.into(), rep, position: p, orientation: None }
    }

    #[test]
    fn per_site_means_fit_at_the_unit_ratio() {
        let sites = vec![site("A", 0.0, 0.0), site("B", 300.0, 0.0), site("C", 0.0, 600.0), site("D", 300.0, 600.0)];
        let ids: Vec<String> = sites.iter().map(|s| s.id.clone()).collect();
        for factor in [1.0, 1e-3, 1.0 / 25.4] {
            // Two reps each, ±0.1 mm apart: their mean is the site itself.
            let seatings: Vec<Seating> = sites
                .iter()
                .flat_map(|s| [(1, 0.1), (2, -0.1)].map(|(rep, dx)| seating(&s.id, rep, (s.position + Vector3::new(dx, 0.0, 0.0)) * factor)))
                .collect();
            let refs: Vec<&Seating> = seatings.iter().collect();
            let scale = training_scale(&ids, &sites, &refs).unwrap();
            assert!((scale - 1.0 / factor).abs() < 1e-9 / factor, "{scale}");
        }
        assert_eq!(training_scale(&ids[..1], &sites, &[]), None);
    }

    #[test]
    fn unit_ratios_are_named() {
        assert_eq!(LikelyUnits::of(1000.6), LikelyUnits::SeatingsInMetres);
        assert_eq!(LikelyUnits::of(0.000_999), LikelyUnits::SitesInMetres);
        assert_eq!(LikelyUnits::of(25.41), LikelyUnits::SeatingsInInches);
        assert_eq!(LikelyUnits::of(0.0394), LikelyUnits::SitesInInches);
        assert_eq!(LikelyUnits::of(1.07), LikelyUnits::Unknown);
        assert_eq!(LikelyUnits::of(10.0), LikelyUnits::Unknown);
    }

    #[test]
    fn findings_name_the_files_and_the_units() {
        let finding = |scale| ScaleMismatch::check(scale, 0.02, "variant `ls`".into(), "d/seatings.csv".into(), "d/sites.csv".into());
        assert_eq!(finding(1.0006), None);
        assert_eq!(finding(0.981), None);
        let metres = finding(1000.03).unwrap().to_string();
        assert!(metres.starts_with("d/seatings.csv: columns x_mm, y_mm, z_mm: seatings look like metres; sites like millimetres"), "{metres}");
        assert!(metres.contains("scale 1000.0300") && metres.contains("by 1000") && metres.contains("d/sites.csv"), "{metres}");
        let sites = finding(1e-3).unwrap().to_string();
        assert!(sites.starts_with("d/sites.csv: columns x_mm, y_mm, z_mm: sites look like metres"), "{sites}");
        assert!(sites.contains("(1/1000.00)"), "{sites}");
        let odd = finding(1.07).unwrap().to_string();
        assert!(odd.starts_with("d/seatings.csv and d/sites.csv: ") && odd.contains("scale 1.0700"), "{odd}");
    }
}
