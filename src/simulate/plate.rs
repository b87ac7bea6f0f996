//! The breadboard's smooth shape: a plate that is not flat but bowed, as a large optical
//! breadboard is within its flatness rating. The bow is a dome over the plate, centre
//! `bow_mm` above the corners, with the plate taken as the bounding box of the sites.
//!
//! A bow is position-dependent but not a rigid motion: a fit on three sites in one corner
//! sees only the local slope and extrapolates it as a tilt, so its error grows across the
//! pattern, while a fit spanning the plate sees the mean plane and errs by the bow alone.

use nalgebra::Vector3;

use crate::data::model::Site;

/// A paraboloid dome over the sites' bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateBow {
    centre_x: f64,
    centre_y: f64,
    half_x: f64,
    half_y: f64,
    bow_mm: f64,
}

impl PlateBow {
    /// The bow of height `bow_mm` (centre above the corners) over `sites`.
    pub fn over(sites: &[Site], bow_mm: f64) -> PlateBow {
        let (mut min, mut max) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for site in sites {
            min = min.inf(&site.position);
            max = max.sup(&site.position);
        }
        if sites.is_empty() {
            (min, max) = (Vector3::zeros(), Vector3::zeros());
        }
        PlateBow { centre_x: 0.5 * (min.x + max.x), centre_y: 0.5 * (min.y + max.y), half_x: 0.5 * (max.x - min.x), half_y: 0.5 * (max.y - min.y), bow_mm }
    }

    /// Height of the plate surface above its corners' plane at (x, y), mm:
    /// `bow · (1 − (u² + v²) / 2)` with u, v the position in half-extents from the centre.
    /// An axis along which the sites do not spread contributes nothing.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let along = |value: f64, centre: f64, half: f64| {
            if half > 0.0 { ((value - centre) / half).powi(2) } else { 0.0 }
        };
        let spread = along(x, self.centre_x, self.half_x) + along(y, self.centre_y, self.half_y);
        self.bow_mm * (1.0 - 0.5 * spread)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn site(id: &str, x: f64, y: f64) -> Site {
        Site { id: id.into(), position: Vector3::new(x, y, 0.0) }
    }

    #[test]
    fn the_dome_is_bow_high_at_the_centre_and_zero_at_the_corners() {
        let sites = [site("A", 0.0, 0.0), site("B", 750.0, 525.0)];
        let bow = PlateBow::over(&sites, 0.2);
        assert!((bow.height(375.0, 262.5) - 0.2).abs() < 1e-12);
        assert!(bow.height(0.0, 0.0).abs() < 1e-12);
        assert!(bow.height(750.0, 0.0).abs() < 1e-12);
        assert!((bow.height(0.0, 262.5) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn sites_on_a_line_or_none_give_a_finite_bow() {
        let line = [site("A", 0.0, 0.0), site("B", 100.0, 0.0)];
        assert!((PlateBow::over(&line, 0.2).height(50.0, 7.0) - 0.2).abs() < 1e-12);
        assert_eq!(PlateBow::over(&[], 0.2).height(3.0, 4.0), 0.2);
    }
}
