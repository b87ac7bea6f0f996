//! Table II's adjacent rows compared as what they are, paired: both variants are scored
//! on the same seatings, so each row is tested against the previous one on the per-site
//! mean errors of the sites both score (paired t and Wilcoxon signed-rank), with the
//! Wilcoxon p-values Holm-adjusted over the rows.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::csv::{bool_cell, float_cell, header, int_cell, opt_float_cell, row, text_cell};
use super::error::{TablesError, stats_error};
use super::inputs::{VariantErrors, alpha};
use super::table2::order_variants;
use crate::stats::{WilcoxonMethod, holm, ttest_rel, wilcoxon};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairedRow {
    pub variant: String,
    pub label: String,
    pub previous: String,
    pub n_sites: usize,
    /// Mean over sites of (row − previous), mm.
    pub mean_diff_mm: f64,
    pub t_statistic: Option<f64>,
    pub t_p: Option<f64>,
    pub wilcoxon_statistic: f64,
    pub wilcoxon_p: Option<f64>,
    pub wilcoxon_method: WilcoxonMethod,
    pub holm_p: Option<f64>,
    pub significant: bool,
    pub reason: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    pub rows: Vec<PairedRow>,
}

/// Mean error per site, keyed by site id.
fn site_means<'a>(v: &VariantErrors<'a>) -> BTreeMap<&'a str, (f64, usize)> {
    let mut sums: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
    for s in v.seatings {
        let entry = sums.entry(s.site.as_str()).or_default();
        entry.0 += s.e_mm;
        entry.1 += 1;
    }
    sums.into_iter().map(|(site, (sum, n))| (site, (sum / n as f64, n))).collect()
}

pub fn paired(variants: &[VariantErrors], table2_order: &[String], confidence: f64) -> Result<Paired, TablesError> {
    let a = alpha(confidence)?;
    let ordered = order_variants(variants, table2_order)?;
    let mut rows = Vec::new();
    for pair in ordered.windows(2) {
        let (prev, this) = (pair[0], pair[1]);
        let context = format!("paired comparison of {} with {}", this.label, prev.label);
        let (mine, theirs) = (site_means(this), site_means(prev));
        // Sites both score, in site order.
        let (x, y): (Vec<f64>, Vec<f64>) = mine.iter().filter_map(|(site, m)| theirs.get(site).map(|t| (m.0, t.0))).unzip();
        let t = ttest_rel(&x, &y).map_err(stats_error(&context))?;
        let w = wilcoxon(&x, &y).map_err(stats_error(&context))?;
        let reason = [t.reason.clone(), w.reason.clone()].into_iter().flatten().collect::<Vec<_>>();
        rows.push(PairedRow {
            variant: this.id.to_string(),
            label: this.label.to_string(),
            previous: prev.id.to_string(),
            n_sites: x.len(),
            mean_diff_mm: t.mean_difference,
            t_statistic: t.statistic,
            t_p: t.p,
            wilcoxon_statistic: w.statistic,
            wilcoxon_p: w.p,
            wilcoxon_method: w.method,
            holm_p: None,
            significant: false,
            reason: (!reason.is_empty()).then(|| reason.join("; ")),
        });
    }
    // Holm over the rows that have a p-value.
    let tested: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].wilcoxon_p.is_some()).collect();
    let raw: Vec<f64> = tested.iter().filter_map(|&i| rows[i].wilcoxon_p).collect();
    let adjusted = holm(&raw).map_err(stats_error("Holm adjustment of the paired tests"))?;
    for (&i, p) in tested.iter().zip(adjusted) {
        rows[i].holm_p = Some(p);
        rows[i].significant = p < a;
    }
    Ok(Paired { rows })
}

impl Paired {
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "variant",
            "label",
            "previous",
            "n_sites",
            "mean_diff_mm",
            "t_statistic",
            "t_p",
            "wilcoxon_statistic",
            "wilcoxon_p",
            "holm_p",
            "significant",
        ]);
        for r in &self.rows {
            out.push_str(&row(&[
                text_cell(&r.variant),
                text_cell(&r.label),
                text_cell(&r.previous),
                int_cell(r.n_sites),
                float_cell(r.mean_diff_mm),
                opt_float_cell(r.t_statistic),
                opt_float_cell(r.t_p),
                float_cell(r.wilcoxon_statistic),
                opt_float_cell(r.wilcoxon_p),
                opt_float_cell(r.holm_p),
                bool_cell(r.significant),
            ]));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::ScoredSeating;

    fn rows(variant: &str, shift: f64) -> Vec<ScoredSeating> {
        (0..12)
            .flat_map(|s| {
                (0..3).map(move |k| ScoredSeating {
                    variant: variant.into(),
                    site: format!("S{s:02}").into(),
                    rep: k + 1,
                    phase: "p".into(),
                    e_mm: 0.5 + 0.1 * ((s * 7) % 5) as f64 + 0.01 * k as f64 + shift * (1.0 + 0.1 * s as f64),
                    distance_mm: 10.0 * s as f64,
                    mapped_mm: [0.0; 3],
                    truth_mm: [0.0; 3],
                })
            })
            .collect()
    }

    #[test]
    fn a_consistent_shift_at_every_site_is_significant_and_holm_never_lowers_p() {
        let (a, b, c) = (rows("a", 0.0), rows("b", -0.2), rows("c", -0.2));
        let v = [VariantErrors::new("a", "A", &a), VariantErrors::new("b", "B", &b), VariantErrors::new("c", "C", &c)];
        let order: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
        let p = paired(&v, &order, 0.95).unwrap();
        assert_eq!(p.rows.len(), 2);
        let first = &p.rows[0];
        assert_eq!((first.variant.as_str(), first.previous.as_str(), first.n_sites), ("b", "a", 12));
        assert!(first.mean_diff_mm < 0.0 && first.significant, "{first:?}");
        // Exact signed-rank p for 12 negative differences: 2 / 2^12.
        assert!((first.wilcoxon_p.unwrap() - 2.0 / 4096.0).abs() < 1e-15);
        assert!(first.holm_p.unwrap() >= first.wilcoxon_p.unwrap());
        // Identical variants: every difference zero, nothing to test.
        let second = &p.rows[1];
        assert!(!second.significant);
        assert_eq!(second.mean_diff_mm, 0.0);
    }
}
