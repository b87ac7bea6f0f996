//! Scored where it trained, or not: each variant's error in-sample (every scored seating,
//! what Table II uses), at the sites it did not train on only, and leave-one-site-out
//! (every training site scored by a refit without it, every other site as usual).

use serde::{Deserialize, Serialize};

use super::csv::{float_cell, header, int_cell, opt_text_cell, row, text_cell};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScoreSummary {
    pub n: usize,
    pub mean_mm: f64,
    pub max_mm: f64,
}

impl ScoreSummary {
    /// `None` for no errors.
    pub fn of(errors: impl IntoIterator<Item = f64>) -> Option<ScoreSummary> {
        let errors: Vec<f64> = errors.into_iter().collect();
        // The same mean as Table II's.
        let mean_mm = crate::stats::descriptive::mean(&errors)?;
        Some(ScoreSummary { n: errors.len(), mean_mm, max_mm: errors.iter().copied().fold(f64::NEG_INFINITY, f64::max) })
    }
}

/// One training site's mean error fitted with it and refitted without it: what leaving
/// the site out changes where it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LosoSite {
    pub site: String,
    pub in_sample_mean_mm: f64,
    pub loso_mean_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeldoutRow {
    pub variant: String,
    pub label: String,
    pub training_sites: Vec<String>,
    pub in_sample: ScoreSummary,
    /// Only the seatings at sites the variant did not train on; `None` when it trained on
    /// every scored site.
    pub held_out_sites: Option<ScoreSummary>,
    pub loso: Option<ScoreSummary>,
    pub loso_reason: Option<String>,
    /// Per scored training site, with leave-one-site-out refits.
    #[serde(default)]
    pub loso_sites: Vec<LosoSite>,
}

impl HeldoutRow {
    /// How much worse the leave-one-site-out mean is than the in-sample mean (fraction).
    pub fn loso_increase(&self) -> Option<f64> {
        self.loso.map(|l| l.mean_mm / self.in_sample.mean_mm - 1.0)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Heldout {
    pub rows: Vec<HeldoutRow>,
}

/// One scored seating: its site, its rep and its error.
pub type SiteScore<'a> = (&'a str, u32, f64);

/// A variant's scores, as the held-out table reads them.
#[derive(Debug)]
pub struct VariantScores<'a> {
    pub id: &'a str,
    pub label: &'a str,
    pub training_sites: &'a [String],
    /// Every scored seating with the variant's own fit.
    pub scored: Vec<SiteScore<'a>>,
    /// The seatings at each training site scored by the refit without that site, or why
    /// the method cannot refit.
    pub loso: Result<Vec<SiteScore<'a>>, &'a str>,
}

/// `None` for a variant without scored seatings.
pub fn heldout_row(v: &VariantScores) -> Option<HeldoutRow> {
    let trained = |site: &str| v.training_sites.iter().any(|t| t == site);
    let in_sample = ScoreSummary::of(v.scored.iter().map(|s| s.2))?;
    let held_out_sites = ScoreSummary::of(v.scored.iter().filter(|s| !trained(s.0)).map(|s| s.2));
    let (loso, loso_reason) = match &v.loso {
        Ok(refits) => {
            let others = v.scored.iter().filter(|s| !trained(s.0)).map(|s| s.2);
            // A training site that was scored contributes its refit scores.
            let at_training = refits.iter().filter(|r| v.scored.iter().any(|s| s.0 == r.0 && s.1 == r.1)).map(|r| r.2);
            (ScoreSummary::of(others.chain(at_training)), None)
        }
        Err(reason) => (None, Some(reason.to_string())),
    };
    let loso_sites = match &v.loso {
        Ok(refits) => v
            .training_sites
            .iter()
            .filter_map(|site| {
                let at = |scores: &mut dyn Iterator<Item = f64>| ScoreSummary::of(scores).map(|s| s.mean_mm);
                let in_sample_mean_mm = at(&mut v.scored.iter().filter(|s| s.0 == site).map(|s| s.2))?;
                let loso_mean_mm = at(&mut refits.iter().filter(|s| s.0 == site).map(|s| s.2))?;
                Some(LosoSite { site: site.clone(), in_sample_mean_mm, loso_mean_mm })
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    Some(HeldoutRow {
        loso_sites,
        variant: v.id.to_string(),
        label: v.label.to_string(),
        training_sites: v.training_sites.to_vec(),
        in_sample,
        held_out_sites,
        loso,
        loso_reason,
    })
}

pub fn heldout(variants: &[VariantScores]) -> Heldout {
    Heldout { rows: variants.iter().filter_map(heldout_row).collect() }
}

impl Heldout {
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "variant",
            "label",
            "in_sample_n",
            "in_sample_mean_mm",
            "in_sample_max_mm",
            "held_out_sites_n",
            "held_out_sites_mean_mm",
            "held_out_sites_max_mm",
            "loso_n",
            "loso_mean_mm",
            "loso_max_mm",
            "loso_reason",
        ]);
        let summary = |s: Option<ScoreSummary>| match s {
            Some(s) => [int_cell(s.n), float_cell(s.mean_mm), float_cell(s.max_mm)],
            None => [String::new(), String::new(), String::new()],
        };
        for r in &self.rows {
            let mut cells = vec![text_cell(&r.variant), text_cell(&r.label)];
            cells.extend(summary(Some(r.in_sample)));
            cells.extend(summary(r.held_out_sites));
            cells.extend(summary(r.loso));
            cells.push(opt_text_cell(r.loso_reason.as_deref()));
            out.push_str(&row(&cells));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_out_and_loso_replace_only_the_training_sites() {
        let training = vec!["A".to_string()];
        let v = VariantScores {
            id: "v",
            label: "V",
            training_sites: &training,
            scored: vec![("A", 1, 0.1), ("A", 2, 0.3), ("B", 1, 1.0), ("B", 2, 2.0)],
            loso: Ok(vec![("A", 1, 0.5), ("A", 2, 0.7)]),
        };
        let r = heldout_row(&v).unwrap();
        assert_eq!(r.in_sample, ScoreSummary { n: 4, mean_mm: 0.85, max_mm: 2.0 });
        assert_eq!(r.held_out_sites, Some(ScoreSummary { n: 2, mean_mm: 1.5, max_mm: 2.0 }));
        let loso = r.loso.unwrap();
        assert_eq!((loso.n, loso.max_mm), (4, 2.0));
        assert!((loso.mean_mm - 1.05).abs() < 1e-15);
        assert!((r.loso_increase().unwrap() - (1.05 / 0.85 - 1.0)).abs() < 1e-12);
        // What leaving A out changes at A.
        assert_eq!(r.loso_sites.len(), 1);
        let at_a = &r.loso_sites[0];
        assert_eq!(at_a.site, "A");
        assert!((at_a.in_sample_mean_mm - 0.2).abs() < 1e-15 && (at_a.loso_mean_mm - 0.6).abs() < 1e-15);
    }

    #[test]
    fn a_variant_that_cannot_refit_says_why() {
        let training = vec!["A".to_string(), "B".to_string()];
        let v = VariantScores { id: "v", label: "V", training_sites: &training, scored: vec![("A", 1, 0.1), ("B", 1, 0.2)], loso: Err("three points") };
        let r = heldout_row(&v).unwrap();
        assert_eq!(r.held_out_sites, None);
        assert_eq!((r.loso, r.loso_reason.as_deref()), (None, Some("three points")));
        assert!(r.to_owned().loso_increase().is_none());
    }
}
