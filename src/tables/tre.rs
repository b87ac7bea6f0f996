//! The predicted-versus-observed node (`tables/tre.json`): for every variant with one
//! transform, at every scored site, the target registration error Fitzpatrick, West &
//! Maurer's eq. (46) predicts from the training sites' layout and the seatings' own
//! repeatability, beside the RMS error observed there; and, for every variant, the
//! rigid-body check of its training data (least-squares residual per training site,
//! sites beyond 3 robust SDs named). See docs/methods.md for how each method's
//! FLE_eff is taken.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::csv::{float_cell, header, int_cell, row, text_cell};
use crate::data::model::{Seating, Site};
use crate::geometry::DEGENERACY_TOLERANCE_MM;
use crate::registration::rigid_check::{RigidCheck, rigid_check};
use crate::registration::tre::{TreConfiguration, fle_effective_sq_mm2, pooled_fle_of_seatings, predicted_rms_mm};
use crate::registration::{Method, RegistrationError, ScoredSeating, TrainingSeating, mean_per_site};

/// The note of every variant when the seatings at each site repeat exactly.
pub const EXACT_REPEATS: &str = "the touches repeat exactly: no noise to predict from";

/// Below this many training sites the rigid check names no outlier.
pub const MIN_SITES_FOR_OUTLIERS: usize = 5;

/// What the node reads: every site, every seating (for FLE) and each variant's training.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreInput {
    pub sites: Vec<Site>,
    /// Every seating of the dataset, every phase: FLE is pooled over all of them.
    pub seatings: Vec<Seating>,
    /// Experiment order.
    pub variants: Vec<TreVariantInput>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreVariantInput {
    pub id: String,
    pub label: String,
    pub method: Method,
    /// One R to N transform: a TRE row is computed (and this variant's errors are a
    /// dependency of the node).
    pub single_transform: bool,
    /// Training sites in listed order.
    pub training_sites: Vec<String>,
    /// The training seatings at those sites (registration selection).
    pub training: Vec<Seating>,
}

/// `tables/tre.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreTable {
    /// FLE from all seatings; `None` when no (phase, site) has two seatings.
    pub fle: Option<FleSummary>,
    /// One per variant with one transform, experiment order.
    pub variants: Vec<TreVariant>,
    /// Variant by variant, sites in dataset order; only sites with scored seatings.
    pub rows: Vec<TreRow>,
    /// One per variant, experiment order.
    pub rigid_checks: Vec<VariantRigidCheck>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleSummary {
    /// RMS 3-D localisation error of one seating (mm): sqrt(Σ|p − mean|² / Σ(reps − 1)).
    pub fle_rms_mm: f64,
    pub degrees_of_freedom: usize,
    /// (phase, site) groups.
    pub groups: usize,
    pub seatings: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreVariant {
    pub variant: String,
    pub label: String,
    pub method: Method,
    pub training_sites: usize,
    /// Mean training seatings per training site: what FLE_eff² = FLE² / reps divides by.
    pub reps_per_training_site: f64,
    pub fle_rms_mm: Option<f64>,
    pub fle_eff_rms_mm: Option<f64>,
    /// sqrt of the mean over the scored seatings of predicted², and of e².
    pub predicted_rms_mm: Option<f64>,
    pub observed_rms_mm: Option<f64>,
    /// observed / predicted.
    pub ratio: Option<f64>,
    pub scored: usize,
    /// Why the prediction is missing, when it is.
    pub note: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreRow {
    pub variant: String,
    pub site: String,
    pub training: bool,
    /// RMS TRE of the registration at the site, eq. (46).
    pub tre_mm: f64,
    /// sqrt(TRE² + FLE²): the RMS error expected of one scored seating there.
    pub predicted_rms_mm: f64,
    /// sqrt(mean e²) over the site's scored seatings.
    pub observed_rms_mm: f64,
    /// observed / predicted.
    pub ratio: f64,
    pub scored: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantRigidCheck {
    pub variant: String,
    pub label: String,
    /// `None` when the training sites cannot carry a rigid fit (see `note`).
    pub check: Option<RigidCheck>,
    pub note: Option<String>,
}

/// The table from the input and the variants' scored seatings (any order; matched by
/// variant id).
pub fn tre_table(input: &TreInput, errors: &[&[ScoredSeating]]) -> Result<TreTable, RegistrationError> {
    let fle = pooled_fle_of_seatings(&input.seatings);
    let positions: BTreeMap<&str, Vector3<f64>> = input.sites.iter().map(|s| (s.id.as_str(), s.position)).collect();
    let mut variants = Vec::new();
    let mut rows = Vec::new();
    let mut rigid_checks = Vec::new();
    for v in &input.variants {
        let seatings = TrainingSeating::collect(&v.training_sites, &input.sites, &v.training)?;
        let points = mean_per_site(&v.training_sites, &seatings)?;
        let (check, note) = match rigid_check(&points) {
            Ok(mut check) if check.sites.len() < MIN_SITES_FOR_OUTLIERS => {
                // The median and MAD of 3 or 4 residuals flag any asymmetry as an outlier.
                check.outliers.clear();
                for s in &mut check.sites {
                    s.outlier = false;
                }
                let note = format!(
                    "{} training sites are too few to single one out (at least {MIN_SITES_FOR_OUTLIERS} are needed); the residuals are shown",
                    check.sites.len()
                );
                (Some(check), Some(note))
            }
            Ok(check) => (Some(check), None),
            Err(e) => (None, Some(e.to_string())),
        };
        rigid_checks.push(VariantRigidCheck { variant: v.id.clone(), label: v.label.clone(), check, note });
        if !v.single_transform {
            continue;
        }
        let scored: Vec<&ScoredSeating> = errors.iter().flat_map(|rows| rows.iter()).filter(|s| s.variant == v.id).collect();
        let reps = seatings.len() as f64 / v.training_sites.len().max(1) as f64;
        let mut summary = TreVariant {
            variant: v.id.clone(),
            label: v.label.clone(),
            method: v.method,
            training_sites: v.training_sites.len(),
            reps_per_training_site: reps,
            fle_rms_mm: fle.map(|f| f.fle_rms_mm()),
            fle_eff_rms_mm: None,
            predicted_rms_mm: None,
            observed_rms_mm: rms(scored.iter().map(|s| s.e_mm)),
            ratio: None,
            scored: scored.len(),
            note: None,
        };
        let Some(fle) = fle else {
            summary.note = Some("no site has two seatings in one phase, so the localisation error cannot be estimated".into());
            variants.push(summary);
            continue;
        };
        // FLE = 0 (a controller that rounds, noise-free data) predicts an error of 0 and
        // makes every ratio observed / 0: no prediction, and why. The means of identical
        // readings leave rounding of 1e-16 mm, so "exactly" is below a nanometre.
        if fle.fle_rms_mm() <= DEGENERACY_TOLERANCE_MM {
            summary.fle_eff_rms_mm = Some(0.0);
            summary.note = Some(EXACT_REPEATS.into());
            variants.push(summary);
            continue;
        }
        let training_n: Vec<Vector3<f64>> = points.iter().map(|p| p.n).collect();
        let configuration = match TreConfiguration::of(&training_n) {
            Ok(c) => c,
            Err(e) => {
                summary.note = Some(e.to_string());
                variants.push(summary);
                continue;
            }
        };
        let fle_eff_sq = fle_effective_sq_mm2(fle.fle_sq_mm2, reps)?;
        summary.fle_eff_rms_mm = Some(fle_eff_sq.sqrt());
        let mut predicted_sq_sum = 0.0;
        for site in &input.sites {
            let at_site: Vec<f64> = scored.iter().filter(|s| s.site == site.id).map(|s| s.e_mm).collect();
            let (Some(observed), Some(position)) = (rms(at_site.iter().copied()), positions.get(site.id.as_str())) else {
                continue;
            };
            let tre_sq = configuration.tre_sq_mm2(position, fle_eff_sq);
            let predicted = predicted_rms_mm(tre_sq, fle.fle_sq_mm2);
            predicted_sq_sum += predicted * predicted * at_site.len() as f64;
            rows.push(TreRow {
                variant: v.id.clone(),
                site: site.id.clone(),
                training: v.training_sites.contains(&site.id),
                tre_mm: tre_sq.sqrt(),
                predicted_rms_mm: predicted,
                observed_rms_mm: observed,
                ratio: observed / predicted,
                scored: at_site.len(),
            });
        }
        if !scored.is_empty() {
            let predicted = (predicted_sq_sum / scored.len() as f64).sqrt();
            summary.predicted_rms_mm = Some(predicted);
            summary.ratio = summary.observed_rms_mm.map(|o| o / predicted);
        }
        variants.push(summary);
    }
    Ok(TreTable {
        fle: fle.map(|f| FleSummary { fle_rms_mm: f.fle_rms_mm(), degrees_of_freedom: f.degrees_of_freedom, groups: f.groups, seatings: f.seatings }),
        variants,
        rows,
        rigid_checks,
    })
}

fn rms(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, count) = values.fold((0.0, 0usize), |(s, c), e| (s + e * e, c + 1));
    (count > 0).then(|| (sum / count as f64).sqrt())
}

impl TreTable {
    /// `tables/tre.csv`: the rows, then each variant's summary as a row with site `all`.
    pub fn to_csv(&self) -> String {
        let mut out = header(&["variant", "site", "tre_mm", "predicted_rms_mm", "observed_rms_mm", "ratio", "training", "scored", "fle_rms_mm"]);
        let fle = |id: &str| self.variants.iter().find(|v| v.variant == id).and_then(|v| v.fle_rms_mm);
        let opt = |v: Option<f64>| v.map(float_cell).unwrap_or_default();
        for r in &self.rows {
            out.push_str(&row(&[
                text_cell(&r.variant),
                text_cell(&r.site),
                float_cell(r.tre_mm),
                float_cell(r.predicted_rms_mm),
                float_cell(r.observed_rms_mm),
                float_cell(r.ratio),
                r.training.to_string(),
                int_cell(r.scored),
                opt(fle(&r.variant)),
            ]));
        }
        out
    }

    /// `tables/rigid_check.csv`: one row per variant and training site.
    pub fn rigid_check_csv(&self) -> String {
        let mut out = header(&["variant", "site", "residual_mm", "robust_z", "outlier"]);
        for v in &self.rigid_checks {
            for s in v.check.iter().flat_map(|c| &c.sites) {
                out.push_str(&row(&[text_cell(&v.variant), text_cell(&s.site), float_cell(s.residual_mm), float_cell(s.robust_z), s.outlier.to_string()]));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn site(id: &str, x: f64, y: f64) -> Site {
        Site { id: id.into(), position: Vector3::new(x, y, 0.0) }
    }

    fn seating(phase: &str, site: &str, rep: u32, p: Vector3<f64>) -> Seating {
        Seating { robot: 0, phase: phase.into(), site: site.into(), rep, position: p, orientation: None }
    }

    fn scored(variant: &str, site: &str, e_mm: f64) -> ScoredSeating {
        ScoredSeating {
            variant: variant.into(),
            site: site.into(),
            rep: 1,
            phase: "verification".into(),
            e_mm,
            distance_mm: 0.0,
            mapped_mm: [0.0; 3],
            truth_mm: [0.0; 3],
        }
    }

    /// Four sites on a square, two registration seatings each, ±0.125 mm along x about
    /// the site: FLE² = Σ|p − mean|² / Σ(reps − 1) = (4 · 2 · 0.125²) / 4 = 0.03125 mm².
    fn input() -> TreInput {
        let sites = vec![site("A", 0.0, 0.0), site("B", 100.0, 0.0), site("C", 0.0, 100.0), site("D", 100.0, 100.0)];
        let mut seatings = Vec::new();
        for s in &sites {
            for (rep, dx) in [(1, -0.125), (2, 0.125)] {
                seatings.push(seating("registration", &s.id, rep, s.position + Vector3::new(dx, 0.0, 0.0)));
            }
        }
        let training: Vec<Seating> = seatings.clone();
        let ids = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        TreInput {
            sites,
            seatings,
            variants: vec![
                TreVariantInput {
                    id: "ls".into(),
                    label: "LS".into(),
                    method: Method::LeastSquares,
                    single_transform: true,
                    training_sites: ids(&["A", "B", "C", "D"]),
                    training: training.clone(),
                },
                TreVariantInput {
                    id: "k".into(),
                    label: "K".into(),
                    method: Method::Clustering,
                    single_transform: false,
                    training_sites: ids(&["A", "B", "C"]),
                    training,
                },
            ],
        }
    }

    #[test]
    fn rows_follow_eq_46_by_hand() {
        let input = input();
        let errors = vec![scored("ls", "A", 0.3), scored("ls", "A", 0.4), scored("ls", "D", 0.2), scored("k", "A", 9.0)];
        let table = tre_table(&input, &[&errors]).unwrap();
        let fle = table.fle.clone().unwrap();
        assert_eq!(fle.fle_rms_mm, 0.03125f64.sqrt());
        assert_eq!((fle.degrees_of_freedom, fle.groups, fle.seatings), (4, 4, 8));
        // Square of side 100 about its centre: principal axes x, y, z with f² = 2500,
        // 2500, 5000 mm². Corner A is at (−50, −50, 0): d² = 2500, 2500, 5000, so
        // Σ d²/f² = 3 and TRE² = FLE_eff²/4 · (1 + 1) = (0.03125/2)/2 = 0.0078125 mm².
        let a = &table.rows[0];
        assert_eq!((a.variant.as_str(), a.site.as_str(), a.scored, a.training), ("ls", "A", 2, true));
        assert!((a.tre_mm - 0.0078125f64.sqrt()).abs() < 1e-15, "{}", a.tre_mm);
        assert!((a.predicted_rms_mm - 0.0390625f64.sqrt()).abs() < 1e-15);
        assert!((a.observed_rms_mm - 0.125f64.sqrt()).abs() < 1e-15);
        assert!((a.ratio - 3.2f64.sqrt()).abs() < 1e-12);
        // Only scored sites have rows; the clustering variant has none.
        assert_eq!(table.rows.iter().map(|r| r.site.as_str()).collect::<Vec<_>>(), ["A", "D"]);
        let v = &table.variants[0];
        assert_eq!(v.scored, 3);
        assert_eq!(v.reps_per_training_site, 2.0);
        // Over the three seatings: predicted² = 0.0390625 at A and D alike.
        assert!((v.predicted_rms_mm.unwrap() - 0.0390625f64.sqrt()).abs() < 1e-15);
        assert!((v.observed_rms_mm.unwrap() - (0.29f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(table.variants.len(), 1);
        // Every variant gets the rigid check, each training site once.
        assert_eq!(table.rigid_checks.len(), 2);
        assert_eq!(table.rigid_checks[1].check.as_ref().unwrap().sites.len(), 3);
        assert!(table.rigid_checks[1].note.as_deref().unwrap().contains("too few"));
        assert!(table.rigid_checks[0].note.as_deref().unwrap().contains("4 training sites"));
        assert!(table.to_csv().starts_with("variant,site,tre_mm,predicted_rms_mm,observed_rms_mm,ratio"));
        assert_eq!(table.rigid_check_csv().lines().count(), 1 + 4 + 3);
    }

    #[test]
    fn exact_repeats_give_no_ratio_but_say_why() {
        let mut input = input();
        // Every rep of a site at one place: FLE = 0.
        let positions: Vec<(String, Vector3<f64>)> = input.sites.iter().map(|s| (s.id.clone(), s.position)).collect();
        let at = |site: &str| positions.iter().find(|(id, _)| id == site).map(|(_, p)| *p).unwrap();
        for s in &mut input.seatings {
            s.position = at(&s.site);
        }
        for v in &mut input.variants {
            for s in &mut v.training {
                s.position = at(&s.site);
            }
        }
        let errors = vec![scored("ls", "A", 0.3), scored("ls", "D", 0.2)];
        let table = tre_table(&input, &[&errors]).unwrap();
        assert_eq!(table.fle.as_ref().map(|f| f.fle_rms_mm), Some(0.0));
        let v = &table.variants[0];
        assert_eq!((v.ratio, v.predicted_rms_mm, v.note.as_deref()), (None, None, Some(EXACT_REPEATS)));
        assert!(v.observed_rms_mm.is_some() && table.rows.is_empty());
        assert!(serde_json::to_string(&table).is_ok());
    }

    #[test]
    fn single_seatings_give_no_prediction_but_say_why() {
        let mut input = input();
        input.seatings.retain(|s| s.rep == 1);
        for v in &mut input.variants {
            v.training.retain(|s| s.rep == 1);
        }
        let errors = vec![scored("ls", "A", 0.3)];
        let table = tre_table(&input, &[&errors]).unwrap();
        assert!(table.fle.is_none() && table.rows.is_empty());
        assert!(table.variants[0].note.as_deref().unwrap().contains("two seatings"));
        assert_eq!(table.variants[0].observed_rms_mm, Some(0.3));
    }
}
