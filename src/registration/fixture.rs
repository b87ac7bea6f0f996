//! Synthetic test fixtures: the tase2018 layout (`docs/formats.md`, z = 0), random proper rigid
//! transforms, and seatings generated from a known R to N transform.

use nalgebra::{Matrix4, Quaternion, UnitQuaternion, Vector3};

use super::training::{TrainingPoint, TrainingSeating, mean_per_site};
use crate::data::model::{Seating, Site};
use crate::geometry::{apply, rigid_from_parts, rigid_inverse};
use crate::random::Stream;

pub const TASE2018_LAYOUT: [(&str, f64, f64); 16] = [
    ("S01", 0.0, 0.0),
    ("S02", 250.0, 0.0),
    ("S03", 500.0, 0.0),
    ("S04", 750.0, 0.0),
    ("S05", 0.0, 175.0),
    ("S06", 250.0, 175.0),
    ("S07", 500.0, 175.0),
    ("S08", 750.0, 175.0),
    ("S09", 0.0, 350.0),
    ("S10", 300.0, 400.0),
    ("S11", 500.0, 350.0),
    ("S12", 750.0, 350.0),
    ("S13", 0.0, 525.0),
    ("S14", 250.0, 525.0),
    ("S15", 500.0, 525.0),
    ("S16", 750.0, 525.0),
];

pub fn tase2018_sites() -> Vec<Site> {
    TASE2018_LAYOUT.iter().map(|&(id, x, y)| Site { id: id.into(), position: Vector3::new(x, y, 0.0) }).collect()
}

pub fn ids(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// A uniformly random rotation (normalised Gaussian quaternion) and a translation of
/// random direction and length up to `max_translation_mm`.
pub fn random_rigid(stream: &mut Stream, max_translation_mm: f64) -> Matrix4<f64> {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(stream.normal(), stream.normal(), stream.normal(), stream.normal()));
    let direction = Vector3::new(stream.normal(), stream.normal(), stream.normal()).normalize();
    rigid_from_parts(q.to_rotation_matrix().matrix(), &(direction * stream.uniform() * max_translation_mm))
}

/// `reps` seatings per site in `phase`: the R reading of the site under `r_to_n`, plus
/// Gaussian noise of `noise_mm` per axis.
pub fn seatings(sites: &[Site], r_to_n: &Matrix4<f64>, phase: &str, reps: u32, noise_mm: f64, stream: &mut Stream) -> Vec<Seating> {
    let n_to_r = rigid_inverse(r_to_n);
    let mut out = Vec::new();
    for site in sites {
        for rep in 1..=reps {
            let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * noise_mm;
            out.push(Seating {
                robot: 0,
                phase: phase.into(),
                site: site.id.as_str().into(),
                rep,
                position: apply(&n_to_r, &site.position) + noise,
                orientation: None,
            })
        }
    }
    out
}

/// Training seatings and per-site means for `site_ids`.
pub fn training(site_ids: &[String], sites: &[Site], all: &[Seating]) -> (Vec<TrainingSeating>, Vec<TrainingPoint>) {
    let seatings = TrainingSeating::collect(site_ids, sites, all).expect("fixture sites are known and seated");
    let points = mean_per_site(site_ids, &seatings).expect("fixture sites are seated");
    (seatings, points)
}

/// The frame of eqs. (2)-(5) written out as a 4x4, independently of `crate::geometry`.
pub fn paper_frame(p: [&Vector3<f64>; 3]) -> Matrix4<f64> {
    let x = (p[1] - p[0]).normalize();
    let y = x.cross(&(p[2] - p[0])).normalize();
    let z = x.cross(&y);
    let mut f = Matrix4::identity();
    for i in 0..3 {
        f[(i, 0)] = x[i];
        f[(i, 1)] = y[i];
        f[(i, 2)] = z[i];
        f[(i, 3)] = p[0][i];
    }
    f
}
