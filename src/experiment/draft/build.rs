//! A drafted experiment: every choice `regpipe init` makes from a dataset, before it is
//! written out as text (`render`).

use nalgebra::Vector3;

use super::error::DraftError;
use super::layout::{angle, best_triangle, spread_sites, spreads, three_point_order};
use super::phases::{Phases, choose};
use crate::data::Dataset;
use crate::data::model::Seating;
use crate::data::model::Source;
use crate::experiment::resolve::valid_experiment_id;
use crate::registration::DEFAULT_MIN_ALTITUDE_MM;
use crate::registration::scale::{DEFAULT_SCALE_TOLERANCE, ScaleMismatch, training_scale};

/// The five-point variants' site count, as the paper's Large 5-point.
pub const SPREAD_SITES: usize = 5;
/// A residual field is drafted from this many training sites: with fewer, its
/// leave-one-out choice of smoothing has too little to go on.
pub const RESIDUAL_FIELD_MIN_SITES: usize = 8;
/// The drafted sweep's largest size: beyond a dozen sites a least-squares fit changes
/// little, and the fits per size stay within the default `max_subsets`' reach.
pub const SWEEP_MAX_SIZE: usize = 12;

#[derive(Debug, Clone, Default)]
pub struct DraftOptions {
    pub id: Option<String>,
    pub train_phase: Option<String>,
    pub eval_phase: Option<String>,
}

/// The three-point variant's triangle, in three-point order.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleChoice {
    pub sites: [String; 3],
    /// The smaller and larger singular value of the centred triangle (mm).
    pub narrow_mm: f64,
    pub wide_mm: f64,
    /// Origin to x site, origin to third site (mm).
    pub sides_mm: [f64; 2],
    /// The interior angle at the origin (degrees).
    pub origin_angle_deg: f64,
    /// How many triangles of the training sites a three-point fit accepts.
    pub candidates: usize,
}

/// The five spread sites in the order farthest-point sampling chose them, each with its
/// distance (mm) to the nearest site chosen before it (the first two: their distance apart).
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadChoice {
    pub sites: Vec<(String, f64)>,
    /// False when no triangle of them is wide enough for a three-point fit: then the
    /// combinatorial mean has nothing to average, and no five-point variant is drafted.
    pub usable: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Draft {
    pub id: String,
    pub title: String,
    pub site_count: usize,
    pub seating_count: usize,
    pub source: Option<Source>,
    pub phases: Phases,
    pub training_seatings: usize,
    pub scored_seatings: usize,
    /// Sites with training seatings, in `sites.csv` order.
    pub training_sites: Vec<String>,
    /// Sites with scored seatings.
    pub scored_sites: usize,
    pub triangle: TriangleChoice,
    /// Where there are at least `SPREAD_SITES` training sites.
    pub spread: Option<SpreadChoice>,
    /// Where there are at least `RESIDUAL_FIELD_MIN_SITES` training sites.
    pub residual_field: bool,
    /// The least-squares sweep's sizes `[lo, hi]`, where a subset of 3 leaves a site to score.
    pub sweep_sizes: Option<[usize; 2]>,
}

/// `name` made a valid experiment id: characters other than letters, digits, '-', '_' and
/// '.' become '-', runs of '-' one, no leading '.' or '-' and no trailing '-'.
pub fn sanitize_id(name: &str) -> String {
    let mut id = String::new();
    for c in name.chars() {
        let c = if c.is_ascii_alphanumeric() || c == '_' || c == '.' { c } else { '-' };
        if !(c == '-' && id.ends_with('-')) {
            id.push(c);
        }
    }
    let id = id.trim_start_matches(['.', '-']).trim_end_matches('-');
    if id.is_empty() { "experiment".into() } else { id.to_string() }
}

impl Draft {
    /// Drafts an experiment on `dataset`, whose folder is called `name`.
    pub fn new(dataset: &Dataset, name: &str, options: &DraftOptions) -> Result<Draft, DraftError> {
        let id = match &options.id {
            Some(id) if valid_experiment_id(id) => id.clone(),
            Some(id) => return Err(DraftError::InvalidId { id: id.clone() }),
            None => sanitize_id(name),
        };
        let seatings_file = dataset.dir.join("seatings.csv");
        let phases = choose(&dataset.seatings, &seatings_file, options.train_phase.as_deref(), options.eval_phase.as_deref())?;
        let trains = |site: &str| dataset.seatings.iter().any(|s| s.site == site && phases.training.selects(s));
        let training: Vec<(&str, Vector3<f64>)> = dataset.sites.iter().filter(|s| trains(&s.id)).map(|s| (s.id.as_str(), s.position)).collect();
        if training.len() < 3 {
            let sites = if training.is_empty() { String::new() } else { format!(" ({})", training.iter().map(|(s, _)| *s).collect::<Vec<_>>().join(", ")) };
            return Err(DraftError::TooFewSites {
                file: seatings_file,
                phase: phases.training.phase.clone(),
                reps: phases.training.reps.describe(),
                count: training.len(),
                sites,
            });
        }
        // The unit check before any triangle is judged: sites in metres look collinear.
        let training_ids: Vec<String> = training.iter().map(|(id, _)| id.to_string()).collect();
        let training_seatings: Vec<&Seating> = dataset.seatings.iter().filter(|s| phases.training.selects(s)).collect();
        if let Some(scale) = training_scale(&training_ids, &dataset.sites, &training_seatings) {
            let whose = format!("phase `{}` (reps {})", phases.training.phase, phases.training.reps.describe());
            if let Some(mismatch) = ScaleMismatch::check(scale, DEFAULT_SCALE_TOLERANCE, whose, seatings_file.clone(), dataset.sites_file()) {
                return Err(mismatch.into());
            }
        }
        let points: Vec<Vector3<f64>> = training.iter().map(|(_, p)| *p).collect();
        let Some((best, _)) = best_triangle(&points, DEFAULT_MIN_ALTITUDE_MM) else {
            return Err(DraftError::Collinear { file: dataset.sites_file(), min_altitude_mm: DEFAULT_MIN_ALTITUDE_MM });
        };
        let order = three_point_order(&points, best);
        let [o, x, t] = order;
        let (narrow_mm, wide_mm) = spreads(&points[o], &points[x], &points[t]);
        let n = points.len();
        let candidates = (0..n)
            .flat_map(|i| (i + 1..n).flat_map(move |j| (j + 1..n).map(move |k| [i, j, k])))
            .filter(|&[i, j, k]| crate::geometry::smallest_altitude(&points[i], &points[j], &points[k]) >= DEFAULT_MIN_ALTITUDE_MM)
            .count();
        let triangle = TriangleChoice {
            sites: order.map(|i| training[i].0.to_string()),
            narrow_mm,
            wide_mm,
            sides_mm: [(points[x] - points[o]).norm(), (points[t] - points[o]).norm()],
            origin_angle_deg: angle(&points[o], &points[x], &points[t]).to_degrees(),
            candidates,
        };
        let spread = (n >= SPREAD_SITES).then(|| {
            let chosen = spread_sites(&points, SPREAD_SITES);
            let corners: Vec<Vector3<f64>> = chosen.iter().map(|&(i, _)| points[i]).collect();
            let usable = best_triangle(&corners, DEFAULT_MIN_ALTITUDE_MM).is_some();
            SpreadChoice { sites: chosen.into_iter().map(|(i, d)| (training[i].0.to_string(), d)).collect(), usable }
        });
        // As `[[sweep]]` resolves its sizes: every subset must leave a scored site outside it.
        let scored: Vec<&str> =
            dataset.sites.iter().filter(|s| dataset.seatings.iter().any(|x| x.site == s.id && phases.evaluation.selects(x))).map(|s| s.id.as_str()).collect();
        let outside = scored.iter().any(|s| !training.iter().any(|(t, _)| t == s));
        let largest = if outside { n } else { n - 1 };
        let hi = largest.min(SWEEP_MAX_SIZE);
        Ok(Draft {
            id,
            title: format!("{name}: registration strategies"),
            site_count: dataset.sites.len(),
            seating_count: dataset.seatings.len(),
            source: dataset.provenance.as_ref().map(|p| p.source),
            training_seatings: dataset.seatings.iter().filter(|s| phases.training.selects(s)).count(),
            scored_seatings: dataset.seatings.iter().filter(|s| phases.evaluation.selects(s)).count(),
            training_sites: training.iter().map(|(s, _)| s.to_string()).collect(),
            scored_sites: scored.len(),
            triangle,
            spread,
            residual_field: n >= RESIDUAL_FIELD_MIN_SITES,
            sweep_sizes: (hi >= 3).then_some([3, hi]),
            phases,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::model::{Seating, Site};
    use crate::experiment::plan::{Reps, Selection};

    /// A dataset of `sites` at the given positions, each seated with reps 1 and 2 in
    /// phases `registration` (only the first `trained`) and `verification` (all).
    fn dataset(sites: &[(f64, f64)], trained: usize) -> Dataset {
        let sites: Vec<Site> = sites.iter().enumerate().map(|(i, &(x, y))| Site { id: format!("P{:02}", i + 1), position: Vector3::new(x, y, 0.0) }).collect();
        let mut seatings = Vec::new();
        for (phase, count) in [("registration", trained), ("verification", sites.len())] {
            for site in &sites[..count] {
                for rep in 1..=2 {
                    seatings.push(Seating { robot: 0, phase: phase.into(), site: site.id.as_str().into(), rep, position: site.position, orientation: None });
                }
            }
        }
        Dataset::in_memory("d".into(), sites, seatings, vec![crate::data::seatings::DEFAULT_ROBOT.to_string()])
    }

    fn grid3() -> Vec<(f64, f64)> {
        (0..3).flat_map(|y| (0..3).map(move |x| (x as f64 * 100.0, y as f64 * 100.0))).collect()
    }

    #[test]
    fn a_grid_drafts_its_triangle_spread_sites_field_and_sweep() {
        // P01..P09 on a 3 x 3 grid, all trained and scored.
        let draft = Draft::new(&dataset(&grid3(), 9), "my cell", &DraftOptions::default()).unwrap();
        assert_eq!(draft.id, "my-cell");
        assert_eq!(draft.phases.training, Selection { phase: "registration".into(), reps: Reps::All, robot: None });
        assert_eq!(draft.triangle.sites, ["P01", "P08", "P03"]);
        assert!((draft.triangle.narrow_mm - 100.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!((draft.triangle.origin_angle_deg - 2f64.atan().to_degrees()).abs() < 1e-9);
        // The corners and the centre (layout's tests say why in this order).
        let spread = draft.spread.unwrap();
        assert!(spread.usable);
        assert_eq!(spread.sites.into_iter().map(|(s, _)| s).collect::<Vec<_>>(), ["P01", "P09", "P03", "P07", "P05"]);
        assert!(draft.residual_field);
        // Every scored site is trained: the largest subset leaves one out.
        assert_eq!(draft.sweep_sizes, Some([3, 8]));
        assert_eq!((draft.training_seatings, draft.scored_seatings), (18, 18));
    }

    #[test]
    fn few_sites_draft_fewer_variants() {
        // Four trained sites of nine: no five-point variants, no field; scored sites
        // outside the pool allow subsets of all four.
        let draft = Draft::new(&dataset(&grid3(), 4), "d", &DraftOptions::default()).unwrap();
        assert_eq!(draft.training_sites, ["P01", "P02", "P03", "P04"]);
        assert!(draft.spread.is_none() && !draft.residual_field);
        assert_eq!(draft.sweep_sizes, Some([3, 4]));
        // Three sites, all scored: no subset of three leaves a site to score, no sweep.
        let three = Draft::new(&dataset(&[(0.0, 0.0), (100.0, 0.0), (0.0, 100.0)], 3), "d", &DraftOptions::default()).unwrap();
        assert_eq!(three.sweep_sizes, None);
        assert_eq!(three.triangle.sites, ["P01", "P02", "P03"]);
    }

    #[test]
    fn five_spread_sites_on_a_line_draft_no_five_point_variants() {
        // Eight sites 100 mm apart on a line and a ninth 12 mm off it, past its end: P01,
        // P08, P09 make a triangle 10.5 mm wide, but the spread sites (the ends, the middle,
        // the quarters) make none wider than 9 mm.
        let mut layout: Vec<(f64, f64)> = (0..9).map(|i| (i as f64 * 100.0, 0.0)).collect();
        layout[8] = (800.0, 12.0);
        let draft = Draft::new(&dataset(&layout, 9), "d", &DraftOptions::default()).unwrap();
        let spread = draft.spread.unwrap();
        assert_eq!(spread.sites.iter().map(|(s, _)| s.as_str()).collect::<Vec<_>>(), ["P01", "P09", "P05", "P03", "P07"]);
        assert!(!spread.usable);
        // The three-point triangle is that one, its origin at the obtuse corner P08.
        assert_eq!(draft.triangle.sites, ["P08", "P01", "P09"]);
    }

    #[test]
    fn too_few_or_collinear_sites_and_bad_ids_are_refused() {
        let e = Draft::new(&dataset(&grid3(), 2), "d", &DraftOptions::default()).unwrap_err().to_string();
        assert!(e.contains("reach 2 site(s) (P01, P02): expected at least 3"), "{e}");
        let line = [(0.0, 0.0), (100.0, 0.0), (200.0, 1.0), (300.0, 0.0)];
        let e = Draft::new(&dataset(&line, 4), "d", &DraftOptions::default()).unwrap_err().to_string();
        assert!(e.starts_with("d/sites.csv: every triangle of the training sites is degenerate"), "{e}");
        let options = DraftOptions { id: Some(".hidden".into()), ..DraftOptions::default() };
        let e = Draft::new(&dataset(&grid3(), 9), "d", &options).unwrap_err().to_string();
        assert!(e.starts_with("--id `.hidden`"), "{e}");
    }

    #[test]
    fn ids_are_sanitised_to_folder_names() {
        assert_eq!(sanitize_id("crpi-ur5"), "crpi-ur5");
        assert_eq!(sanitize_id("UR5 bench #2"), "UR5-bench-2");
        assert_eq!(sanitize_id(".hidden data"), "hidden-data");
        assert_eq!(sanitize_id("Zürich_2024.v1"), "Z-rich_2024.v1");
        assert_eq!(sanitize_id("///"), "experiment");
        for name in ["UR5 bench #2", ".hidden data", "Zürich", "--x--", "."] {
            assert!(valid_experiment_id(&sanitize_id(name)), "{name}");
        }
    }
}
