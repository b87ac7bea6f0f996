//! How sure the per-variant numbers are, when the unit of replication is the site: a
//! site bootstrap (sites resampled with replacement, a site's seatings moving together)
//! of the mean, variance, max and r of Tables I-II, beside the naive t interval of the
//! mean that treats every seating as independent, and Fisher's z interval of r. Table I's
//! stars are the paper's seating-level test; a star holds at site level when the site
//! bootstrap interval of r excludes 0 (SPEC §23).

use serde::{Deserialize, Serialize};

use super::csv::{float_cell, header, int_cell, opt_bool_cell, opt_float_cell, row, text_cell};
use super::error::{TablesError, stats_error};
use super::inputs::{VariantErrors, alpha, is_significant};
use crate::random::Stream;
use crate::stats::{SiteSums, fisher_z_interval, site_bootstrap, t_interval_mean};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyRow {
    pub variant: String,
    pub label: String,
    pub n: usize,
    pub n_sites: usize,
    pub mean_mm: f64,
    pub mean_ci: [f64; 2],
    pub iid_mean_ci: Option<[f64; 2]>,
    pub variance_mm2: Option<f64>,
    pub variance_ci: Option<[f64; 2]>,
    /// No bootstrap interval: a resample only repeats observed sites, so its max can never
    /// exceed the observed one, and the interval would read as a bound it is not.
    pub max_mm: f64,
    pub r: Option<f64>,
    /// Fisher's z interval of r (n seatings).
    pub r_ci: Option<[f64; 2]>,
    /// The site bootstrap's percentile interval of r.
    pub r_bootstrap_ci: Option<[f64; 2]>,
    /// For a Table I star (seating-level p < α): whether it holds at site level, the site
    /// bootstrap interval of r excluding 0. `None` where Table I has no star; `Some(false)`
    /// for a star without a site interval.
    #[serde(default)]
    pub star_holds_at_site_level: Option<bool>,
}

impl UncertaintyRow {
    /// How much wider the site interval of the mean is than the iid one.
    pub fn width_ratio(&self) -> Option<f64> {
        self.iid_mean_ci.map(|iid| (self.mean_ci[1] - self.mean_ci[0]) / (iid[1] - iid[0]))
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    pub resamples: usize,
    pub seed: u64,
    pub confidence: f64,
    pub rows: Vec<UncertaintyRow>,
}

/// The stream of a variant's bootstrap: its own, so adding a variant changes no other's.
pub fn stream_id(variant: &str) -> String {
    format!("uncertainty/{variant}")
}

pub fn uncertainty(variants: &[VariantErrors], resamples: usize, seed: u64, confidence: f64) -> Result<Uncertainty, TablesError> {
    let alpha = alpha(confidence)?;
    let mut rows = Vec::with_capacity(variants.len());
    for v in variants {
        let context = format!("site bootstrap of {}", v.label);
        let sites = SiteSums::from_rows(v.seatings.iter().map(|s| (s.site.as_str(), s.e_mm, s.distance_mm))).map_err(stats_error(&context))?;
        let sums: Vec<SiteSums> = sites.into_iter().map(|(_, s)| s).collect();
        let boot = site_bootstrap(&sums, &mut Stream::for_node(seed, &stream_id(v.id)), resamples, confidence).map_err(stats_error(&context))?;
        let errors = v.errors();
        // Table I's r and p of the seatings themselves, with n seatings for Fisher's interval.
        let (r, p) = if errors.len() < super::table1::MIN_SEATINGS_FOR_R {
            (None, None)
        } else {
            let result = crate::stats::pearson(&errors, &v.distances()).map_err(stats_error(&context))?;
            (result.r, result.p)
        };
        let r_bootstrap_ci = boot.r.map(|i| i.bounds());
        let star_holds_at_site_level = is_significant(p, alpha).then(|| r_bootstrap_ci.is_some_and(|[lo, hi]| lo > 0.0 || hi < 0.0));
        rows.push(UncertaintyRow {
            variant: v.id.to_string(),
            label: v.label.to_string(),
            n: errors.len(),
            n_sites: boot.n_sites,
            mean_mm: crate::stats::descriptive::mean(&errors).unwrap_or(f64::NAN),
            mean_ci: boot.mean.bounds(),
            iid_mean_ci: t_interval_mean(&errors, confidence).map_err(stats_error(&context))?,
            variance_mm2: crate::stats::descriptive::sample_variance(&errors),
            variance_ci: boot.variance.map(|i| i.bounds()),
            max_mm: errors.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            r,
            r_ci: match r {
                Some(r) => fisher_z_interval(r, errors.len(), confidence).map_err(stats_error(&context))?,
                None => None,
            },
            r_bootstrap_ci,
            star_holds_at_site_level,
        });
    }
    Ok(Uncertainty { resamples, seed, confidence, rows })
}

impl Uncertainty {
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "variant",
            "label",
            "n",
            "n_sites",
            "mean_mm",
            "mean_lo",
            "mean_hi",
            "iid_mean_lo",
            "iid_mean_hi",
            "variance_mm2",
            "variance_lo",
            "variance_hi",
            "max_mm",
            "r",
            "r_lo",
            "r_hi",
            "r_bootstrap_lo",
            "r_bootstrap_hi",
            "star_holds_at_site_level",
        ]);
        let pair = |p: Option<[f64; 2]>| [opt_float_cell(p.map(|p| p[0])), opt_float_cell(p.map(|p| p[1]))];
        for r in &self.rows {
            let mut cells = vec![text_cell(&r.variant), text_cell(&r.label), int_cell(r.n), int_cell(r.n_sites), float_cell(r.mean_mm)];
            cells.extend(pair(Some(r.mean_ci)));
            cells.extend(pair(r.iid_mean_ci));
            cells.push(opt_float_cell(r.variance_mm2));
            cells.extend(pair(r.variance_ci));
            cells.push(float_cell(r.max_mm));
            cells.push(opt_float_cell(r.r));
            cells.extend(pair(r.r_ci));
            cells.extend(pair(r.r_bootstrap_ci));
            cells.push(opt_bool_cell(r.star_holds_at_site_level));
            out.push_str(&row(&cells));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::ScoredSeating;

    fn seating(site: &str, rep: u32, e: f64, d: f64) -> ScoredSeating {
        ScoredSeating { variant: "v".into(), site: site.into(), rep, phase: "p".into(), e_mm: e, distance_mm: d, mapped_mm: [0.0; 3], truth_mm: [0.0; 3] }
    }

    #[test]
    fn intervals_contain_their_estimates_and_sites_widen_the_mean_interval() {
        // 16 sites whose errors differ between sites far more than within.
        let rows: Vec<ScoredSeating> = (0..16)
            .flat_map(|s| (0..5).map(move |k| seating(&format!("S{s:02}"), k + 1, 0.3 + 0.05 * s as f64 + 0.002 * k as f64, 100.0 * s as f64)))
            .collect();
        let v = VariantErrors::new("v", "V", &rows);
        let u = uncertainty(&[v], 2000, 7, 0.95).unwrap();
        let r = &u.rows[0];
        assert_eq!((r.n, r.n_sites), (80, 16));
        assert!(r.mean_ci[0] <= r.mean_mm && r.mean_mm <= r.mean_ci[1]);
        let (vl, vh) = (r.variance_ci.unwrap()[0], r.variance_ci.unwrap()[1]);
        assert!(vl <= r.variance_mm2.unwrap() && r.variance_mm2.unwrap() <= vh);
        let rc = r.r_ci.unwrap();
        assert!(rc[0] <= r.r.unwrap() && r.r.unwrap() <= rc[1]);
        assert!(r.width_ratio().unwrap() > 1.5, "{:?}", r.width_ratio());
        // Same seed, same bytes.
        assert_eq!(u, uncertainty(&[VariantErrors::new("v", "V", &rows)], 2000, 7, 0.95).unwrap());
    }

    /// The site interval of r against a direct resampling: the same draws of sites, each
    /// resample's seatings pooled and correlated afresh by `pearson`, numpy's percentiles.
    #[test]
    fn the_site_interval_of_r_is_a_direct_resampling_of_sites() {
        // 9 sites, 3 seatings each, error growing with distance plus a per-site offset.
        let offsets = [0.21, -0.13, 0.34, 0.02, -0.27, 0.18, -0.05, 0.41, -0.33];
        let rows: Vec<ScoredSeating> = (0..9)
            .flat_map(|s| (0..3).map(move |k| seating(&format!("S{s}"), k + 1, 0.5 + 0.001 * 60.0 * s as f64 + offsets[s] + 0.01 * k as f64, 60.0 * s as f64)))
            .collect();
        let (resamples, seed) = (400, 11);
        let u = uncertainty(&[VariantErrors::new("v", "V", &rows)], resamples, seed, 0.9).unwrap();
        let row = &u.rows[0];
        let mut stream = Stream::for_node(seed, &stream_id("v"));
        let mut rs = Vec::new();
        for _ in 0..resamples {
            let (mut e, mut d) = (Vec::new(), Vec::new());
            for _ in 0..9 {
                let site = format!("S{}", stream.below(9));
                for x in rows.iter().filter(|x| x.site == site) {
                    e.push(x.e_mm);
                    d.push(x.distance_mm);
                }
            }
            rs.extend(crate::stats::pearson(&e, &d).unwrap().r);
        }
        let lo = crate::stats::quantile_linear(&rs, 0.05).unwrap();
        let hi = crate::stats::quantile_linear(&rs, 0.95).unwrap();
        let [blo, bhi] = row.r_bootstrap_ci.unwrap();
        assert!((blo - lo).abs() <= 1e-9 * lo.abs().max(1.0) && (bhi - hi).abs() <= 1e-9 * hi.abs().max(1.0), "{blo} {bhi} against {lo} {hi}");
        // The seatings give a star; whether it holds is the interval's side of 0.
        let t1 = crate::tables::table1::table1(&[VariantErrors::new("v", "V", &rows)], 0.9).unwrap();
        assert!(t1.rows[0].significant);
        assert_eq!(row.star_holds_at_site_level, Some(lo > 0.0 || hi < 0.0));
    }

    #[test]
    fn a_star_that_holds_and_one_that_does_not() {
        // r strong at every site: the star holds. Errors unrelated to distance: no star.
        let strong: Vec<ScoredSeating> =
            (0..12).flat_map(|s| (0..4).map(move |k| seating(&format!("S{s}"), k + 1, 0.2 + 0.01 * s as f64 + 0.001 * k as f64, 50.0 * s as f64))).collect();
        let u = uncertainty(&[VariantErrors::new("v", "V", &strong)], 500, 3, 0.95).unwrap();
        assert_eq!(u.rows[0].star_holds_at_site_level, Some(true));
        let flat: Vec<ScoredSeating> =
            (0..12).flat_map(|s| (0..4).map(move |k| seating(&format!("S{s}"), k + 1, 0.4 + 0.01 * ((k + s) % 2) as f64, 50.0 * s as f64))).collect();
        let u = uncertainty(&[VariantErrors::new("v", "V", &flat)], 500, 3, 0.95).unwrap();
        assert_eq!(u.rows[0].star_holds_at_site_level, None);
    }

    #[test]
    fn identical_sites_give_zero_width_intervals() {
        let rows: Vec<ScoredSeating> =
            (0..6).flat_map(|s| [seating(&format!("S{s}"), 1, 0.4, 50.0 * s as f64), seating(&format!("S{s}"), 2, 0.6, 50.0 * s as f64)]).collect();
        let u = uncertainty(&[VariantErrors::new("v", "V", &rows)], 500, 1, 0.95).unwrap();
        let r = &u.rows[0];
        assert!((r.mean_ci[1] - r.mean_ci[0]).abs() < 1e-12 && (r.mean_ci[0] - 0.5).abs() < 1e-12);
        assert_eq!(r.max_mm, 0.6);
    }
}
