//! Like-for-like held-out comparisons of two variants: each variant's per-site held-out
//! score (its own fit's mean error at a site it did not train on; at a training site,
//! the mean of the leave-one-site-out refit's scores there, where the method can refit),
//! and for every pair of variants, the sites where both have one, compared paired on
//! those sites: the mean of per-site means, the mean difference with a site-bootstrap
//! interval, the Wilcoxon signed-rank test, and two one-sided t-tests of equivalence at
//! ±`min_effect_mm`. Comparing one variant's held-out sites with another's would compare
//! different sites.
//!
//! p-values are raw: a reader applies Holm over the contrasts of its own family. The
//! conclusions' primary analysis compares pairs the same way, on per-site scores without
//! refits ([`compare`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::csv::{bool_cell, header, int_cell, opt_float_cell, opt_text_cell, row, text_cell};
use super::error::{TablesError, stats_error};
use super::heldout::VariantScores;
use super::inputs::alpha;
use crate::random::Stream;
use crate::stats::{SiteSums, WilcoxonMethod, site_bootstrap, tost_paired, ttest_rel, wilcoxon};

/// Fewer common sites than this and a comparison is not assessable.
pub const MIN_SITES: usize = 3;

/// One variant's held-out score at one site.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeldOutSite {
    pub site: String,
    pub mean_mm: f64,
    /// Seatings averaged.
    pub n: usize,
    /// The score comes from the refit without this (training) site.
    pub refit: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantHeldOut {
    pub variant: String,
    pub label: String,
    /// In site order.
    pub sites: Vec<HeldOutSite>,
    /// The mean over every held-out seating (the figure to expect where the robot has not
    /// touched), and its site-bootstrap interval (sites resampled, their seatings
    /// together); `None` without held-out scores.
    #[serde(default)]
    pub mean_mm: Option<f64>,
    #[serde(default)]
    pub mean_ci: Option<[f64; 2]>,
}

/// Two variants on the sites where both have a held-out score; differences are a − b.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LikeForLikePair {
    pub a: String,
    pub a_label: String,
    pub b: String,
    pub b_label: String,
    pub n_sites: usize,
    /// The common sites, in site order.
    pub sites: Vec<String>,
    /// Mean over the common sites of each variant's per-site mean; `None` without sites.
    pub a_mean_mm: Option<f64>,
    pub b_mean_mm: Option<f64>,
    /// Mean over the common sites of (a − b).
    pub mean_diff_mm: Option<f64>,
    /// Site-bootstrap percentile interval of `mean_diff_mm`; only when assessable.
    pub diff_ci: Option<[f64; 2]>,
    pub wilcoxon_statistic: Option<f64>,
    /// Raw two-sided p (no multiplicity adjustment).
    pub wilcoxon_p: Option<f64>,
    pub wilcoxon_method: Option<WilcoxonMethod>,
    /// The signed-rank sums of the positive and negative differences (a − b): the side the
    /// test leans to.
    #[serde(default)]
    pub wilcoxon_r_plus: Option<f64>,
    #[serde(default)]
    pub wilcoxon_r_minus: Option<f64>,
    /// Raw equivalence p: two one-sided paired t-tests that the mean difference lies
    /// within ±`min_effect_mm`; `None` when not assessable or the differences have no spread.
    #[serde(default)]
    pub tost_p: Option<f64>,
    /// The paired t-test on the same per-site differences (the sensitivity analysis beside
    /// the signed-rank test): raw two-sided p, the standard error s_d / sqrt(n) and the
    /// degrees of freedom its intervals use; `None` when not assessable or without spread.
    #[serde(default)]
    pub t_p: Option<f64>,
    #[serde(default)]
    pub t_se_mm: Option<f64>,
    #[serde(default)]
    pub t_df: Option<f64>,
    pub assessable: bool,
    pub reason: Option<String>,
}

/// Which way a pair a − b leans.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lean {
    /// a is lower than b.
    Lower,
    /// a is higher than b.
    Higher,
}

impl LikeForLikePair {
    /// A comparison of `a` with `b` that has no common site, and why.
    pub fn without_sites(a: &str, a_label: &str, b: &str, b_label: &str, reason: String) -> LikeForLikePair {
        LikeForLikePair {
            a: a.to_string(),
            a_label: a_label.to_string(),
            b: b.to_string(),
            b_label: b_label.to_string(),
            n_sites: 0,
            sites: Vec::new(),
            a_mean_mm: None,
            b_mean_mm: None,
            mean_diff_mm: None,
            diff_ci: None,
            wilcoxon_statistic: None,
            wilcoxon_p: None,
            wilcoxon_method: None,
            wilcoxon_r_plus: None,
            wilcoxon_r_minus: None,
            tost_p: None,
            t_p: None,
            t_se_mm: None,
            t_df: None,
            assessable: false,
            reason: Some(reason),
        }
    }

    /// Which way the pair leans, the one rule for every reader of a significant pair: the
    /// signed-rank sums and the mean difference must lean the same way for the test to
    /// have a direction (without rank sums, the mean's sign decides).
    pub fn lean(&self) -> Option<Lean> {
        let d = self.mean_diff_mm?;
        let (plus, minus) = (self.wilcoxon_r_plus.unwrap_or(d.max(0.0)), self.wilcoxon_r_minus.unwrap_or((-d).max(0.0)));
        if d < 0.0 && minus > plus {
            Some(Lean::Lower)
        } else if d > 0.0 && plus > minus {
            Some(Lean::Higher)
        } else {
            None
        }
    }

    /// The same comparison read as `x` against `y` (either order of the stored pair).
    pub fn oriented(&self, x: &str, y: &str) -> Option<LikeForLikePair> {
        if self.a == x && self.b == y {
            return Some(self.clone());
        }
        if self.a != y || self.b != x {
            return None;
        }
        // The signed-rank p, min(r+, r-) and the equivalence p do not depend on the order.
        Some(LikeForLikePair {
            a: self.b.clone(),
            a_label: self.b_label.clone(),
            b: self.a.clone(),
            b_label: self.a_label.clone(),
            a_mean_mm: self.b_mean_mm,
            b_mean_mm: self.a_mean_mm,
            mean_diff_mm: self.mean_diff_mm.map(|d| -d),
            diff_ci: self.diff_ci.map(|[lo, hi]| [-hi, -lo]),
            wilcoxon_r_plus: self.wilcoxon_r_minus,
            wilcoxon_r_minus: self.wilcoxon_r_plus,
            ..self.clone()
        })
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LikeForLike {
    pub resamples: usize,
    pub seed: u64,
    pub confidence: f64,
    /// The equivalence margin of `tost_p` (mm).
    #[serde(default = "default_min_effect_mm")]
    pub min_effect_mm: f64,
    /// Experiment order.
    pub variants: Vec<VariantHeldOut>,
    /// Every unordered pair, a before b in experiment order.
    pub pairs: Vec<LikeForLikePair>,
}

impl LikeForLike {
    /// The comparison of `x` with `y` (x − y), if both are variants.
    pub fn between(&self, x: &str, y: &str) -> Option<LikeForLikePair> {
        self.pairs.iter().find_map(|p| p.oriented(x, y))
    }
}

fn default_min_effect_mm() -> f64 {
    crate::experiment::DEFAULT_MIN_EFFECT_MM
}

/// How pairs are compared: the bootstrap's draws and level, the equivalence margin, and
/// the name the bootstrap streams start with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairSettings<'a> {
    pub resamples: usize,
    pub seed: u64,
    pub confidence: f64,
    pub min_effect_mm: f64,
    pub stream: &'a str,
}

/// The streams of the held-out table's pairs.
pub const STREAM: &str = "like-for-like";

/// The stream of a pair's bootstrap: its own, so adding a variant changes no other pair.
pub fn stream_id(a: &str, b: &str) -> String {
    pair_stream(STREAM, a, b)
}

fn pair_stream(prefix: &str, a: &str, b: &str) -> String {
    format!("{prefix}/{a}/{b}")
}

/// The stream of a variant's held-out bootstrap, apart from the pairs'.
fn variant_stream_id(variant: &str) -> String {
    format!("like-for-like/{variant}")
}

/// One variant's per-site held-out scores and the bootstrap of their seating mean.
fn held_out_variant(v: &VariantScores, resamples: usize, seed: u64, confidence: f64) -> Result<VariantHeldOut, TablesError> {
    let sites = held_out_sites(v);
    let (mut mean_mm, mut mean_ci) = (None, None);
    if !sites.is_empty() {
        let context = format!("site bootstrap of {}'s held-out scores", v.label);
        let held: Vec<(&str, f64, f64)> = held_out_scores(v).into_iter().map(|(site, e)| (site, e, 0.0)).collect();
        let sums: Vec<SiteSums> = SiteSums::from_rows(held.iter().copied()).map_err(stats_error(&context))?.into_iter().map(|(_, s)| s).collect();
        let boot = site_bootstrap(&sums, &mut Stream::for_node(seed, &variant_stream_id(v.id)), resamples, confidence).map_err(stats_error(&context))?;
        mean_mm = crate::stats::descriptive::mean(&held.iter().map(|h| h.1).collect::<Vec<_>>());
        mean_ci = Some(boot.mean.bounds());
    }
    Ok(VariantHeldOut { variant: v.id.to_string(), label: v.label.to_string(), sites, mean_mm, mean_ci })
}

/// Every held-out seating's (site, error): the own fit's where the variant did not train,
/// the refit's without the site where it did (when the method refits).
pub fn held_out_scores<'a>(v: &VariantScores<'a>) -> Vec<(&'a str, f64)> {
    let trained = |site: &str| v.training_sites.iter().any(|t| t == site);
    let mut scores: Vec<(&str, f64)> = v.scored.iter().filter(|s| !trained(s.0)).map(|s| (s.0, s.2)).collect();
    if let Ok(refits) = &v.loso {
        scores.extend(refits.iter().filter(|s| trained(s.0)).map(|s| (s.0, s.2)));
    }
    scores
}

/// Per-site held-out scores of one variant, in site order.
pub fn held_out_sites(v: &VariantScores) -> Vec<HeldOutSite> {
    let mut scores = held_out_scores(v);
    // A stable sort: each site's errors stay in the order its mean adds them.
    scores.sort_by(|a, b| a.0.cmp(b.0));
    let mut errors = Vec::new();
    scores
        .chunk_by(|a, b| a.0 == b.0)
        .filter_map(|site_scores| {
            let site = site_scores[0].0;
            errors.clear();
            errors.extend(site_scores.iter().map(|s| s.1));
            let mean_mm = crate::stats::descriptive::mean(&errors)?;
            Some(HeldOutSite { site: site.to_string(), mean_mm, n: errors.len(), refit: v.training_sites.iter().any(|t| t == site) })
        })
        .collect()
}

fn not_assessable(n: usize) -> String {
    match n {
        0 => "no site that neither variant trained on".to_string(),
        1 => "only 1 site that neither variant trained on".to_string(),
        n => format!("only {n} sites that neither variant trained on"),
    }
}

/// `a` against `b` on the sites where both have a score, differences a − b.
pub fn compare(a: &VariantHeldOut, b: &VariantHeldOut, settings: &PairSettings) -> Result<LikeForLikePair, TablesError> {
    let &PairSettings { resamples, seed, confidence, min_effect_mm, stream } = settings;
    let theirs: BTreeMap<&str, f64> = b.sites.iter().map(|s| (s.site.as_str(), s.mean_mm)).collect();
    let common: Vec<(&str, f64, f64)> = a.sites.iter().filter_map(|s| theirs.get(s.site.as_str()).map(|&y| (s.site.as_str(), s.mean_mm, y))).collect();
    let x: Vec<f64> = common.iter().map(|c| c.1).collect();
    let y: Vec<f64> = common.iter().map(|c| c.2).collect();
    let d: Vec<f64> = common.iter().map(|c| c.1 - c.2).collect();
    let mean = crate::stats::descriptive::mean;
    let n_sites = common.len();
    let assessable = n_sites >= MIN_SITES;
    let mut out = LikeForLikePair {
        n_sites,
        sites: common.iter().map(|c| c.0.to_string()).collect(),
        a_mean_mm: mean(&x),
        b_mean_mm: mean(&y),
        mean_diff_mm: mean(&d),
        assessable,
        ..LikeForLikePair::without_sites(&a.variant, &a.label, &b.variant, &b.label, not_assessable(n_sites))
    };
    if !assessable {
        return Ok(out);
    }
    let context = format!("like-for-like comparison of {} with {}", a.label, b.label);
    // One "seating" per site, its difference: the resampled mean is the mean of resampled differences.
    let sums = d.iter().map(|&di| SiteSums::from_values(&[di], &[0.0])).collect::<Result<Vec<_>, _>>().map_err(stats_error(&context))?;
    // No resamples, no interval (an ensemble member keeps only the verdicts).
    if resamples > 0 {
        let boot = site_bootstrap(&sums, &mut Stream::for_node(seed, &pair_stream(stream, &a.variant, &b.variant)), resamples, confidence)
            .map_err(stats_error(&context))?;
        out.diff_ci = Some(boot.mean.bounds());
    }
    let w = wilcoxon(&x, &y).map_err(stats_error(&context))?;
    out.wilcoxon_statistic = Some(w.statistic);
    out.wilcoxon_p = w.p;
    out.wilcoxon_method = Some(w.method);
    out.wilcoxon_r_plus = Some(w.r_plus);
    out.wilcoxon_r_minus = Some(w.r_minus);
    out.tost_p = tost_paired(&d, min_effect_mm).map_err(stats_error(&context))?.p;
    let t = ttest_rel(&x, &y).map_err(stats_error(&context))?;
    (out.t_p, out.t_se_mm, out.t_df) = (t.p, t.standard_error, t.df);
    out.reason = w.reason;
    Ok(out)
}

pub fn like_for_like(variants: &[VariantScores], resamples: usize, seed: u64, confidence: f64, min_effect_mm: f64) -> Result<LikeForLike, TablesError> {
    alpha(confidence)?;
    let settings = PairSettings { resamples, seed, confidence, min_effect_mm, stream: STREAM };
    let held: Vec<VariantHeldOut> = variants.iter().map(|v| held_out_variant(v, resamples, seed, confidence)).collect::<Result<_, _>>()?;
    let mut pairs = Vec::new();
    for (i, a) in held.iter().enumerate() {
        for b in &held[i + 1..] {
            pairs.push(compare(a, b, &settings)?);
        }
    }
    Ok(LikeForLike { resamples, seed, confidence, min_effect_mm, variants: held, pairs })
}

impl LikeForLike {
    /// One row per pair (the per-site scores are in the JSON).
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "a",
            "a_label",
            "b",
            "b_label",
            "n_sites",
            "sites",
            "a_mean_mm",
            "b_mean_mm",
            "mean_diff_mm",
            "diff_lo",
            "diff_hi",
            "wilcoxon_statistic",
            "wilcoxon_p",
            "tost_p",
            "t_p",
            "assessable",
            "reason",
        ]);
        for p in &self.pairs {
            out.push_str(&row(&[
                text_cell(&p.a),
                text_cell(&p.a_label),
                text_cell(&p.b),
                text_cell(&p.b_label),
                int_cell(p.n_sites),
                text_cell(&p.sites.join(" ")),
                opt_float_cell(p.a_mean_mm),
                opt_float_cell(p.b_mean_mm),
                opt_float_cell(p.mean_diff_mm),
                opt_float_cell(p.diff_ci.map(|c| c[0])),
                opt_float_cell(p.diff_ci.map(|c| c[1])),
                opt_float_cell(p.wilcoxon_statistic),
                opt_float_cell(p.wilcoxon_p),
                opt_float_cell(p.tost_p),
                opt_float_cell(p.t_p),
                bool_cell(p.assessable),
                opt_text_cell(p.reason.as_deref()),
            ]));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scores<'a>(id: &'a str, training: &'a [String], scored: Vec<(&'a str, u32, f64)>, loso: Result<Vec<(&'a str, u32, f64)>, &'a str>) -> VariantScores<'a> {
        VariantScores { id, label: id, training_sites: training, scored, loso }
    }

    fn sites(ids: &[&str]) -> Vec<String> {
        ids.iter().map(|s| s.to_string()).collect()
    }

    /// Two reps per site: site k at base + k/10 (rep 1) and base + k/10 + 0.02 (rep 2).
    fn two_reps(base: f64) -> Vec<(&'static str, u32, f64)> {
        ["A", "B", "C", "D", "E", "F"].iter().enumerate().flat_map(|(k, &s)| [(s, 1, base + k as f64 / 10.0), (s, 2, base + k as f64 / 10.0 + 0.02)]).collect()
    }

    #[test]
    fn the_pair_is_compared_on_exactly_the_sites_neither_trained_on() {
        // x trains on A, B; y on B, C: neither can refit; common held-out sites D, E, F.
        let (tx, ty) = (sites(&["A", "B"]), sites(&["B", "C"]));
        let mut y_scored = two_reps(0.5);
        // y is worse by 0.1, 0.3, 0.2 at D, E, F.
        for s in &mut y_scored {
            s.2 += match s.0 {
                "D" => 0.1,
                "E" => 0.3,
                "F" => 0.2,
                _ => 0.0,
            };
        }
        let v = [scores("x", &tx, two_reps(0.5), Err("three points")), scores("y", &ty, y_scored, Err("three points"))];
        let t = like_for_like(&v, 500, 7, 0.95, 0.05).unwrap();
        assert_eq!(t.variants[0].sites.iter().map(|s| s.site.as_str()).collect::<Vec<_>>(), ["C", "D", "E", "F"]);
        let p = &t.pairs[0];
        assert_eq!((p.a.as_str(), p.b.as_str()), ("x", "y"));
        assert_eq!(p.sites, ["D", "E", "F"]);
        assert_eq!(p.n_sites, 3);
        assert!(p.assessable && p.reason.is_none());
        // Per-site means of x at D, E, F: 0.81, 0.91, 1.01; y: 0.91, 1.21, 1.21.
        let close = |got: Option<f64>, want: f64| assert!((got.unwrap() - want).abs() < 1e-12, "{got:?} vs {want}");
        close(p.a_mean_mm, (0.81 + 0.91 + 1.01) / 3.0);
        close(p.b_mean_mm, (0.91 + 1.21 + 1.21) / 3.0);
        close(p.mean_diff_mm, -0.2);
        // Every difference negative, no ties: exact p = 2 / 2^3.
        assert_eq!(p.wilcoxon_p, Some(0.25));
        // The paired t-test on the same differences -0.1, -0.3, -0.2: mean -0.2, s_d 0.1.
        close(p.t_se_mm, 0.1 / 3f64.sqrt());
        assert_eq!(p.t_df, Some(2.0));
        close(p.t_p, ttest_rel(&[0.81, 0.91, 1.01], &[0.91, 1.21, 1.21]).unwrap().p.unwrap());
        assert_eq!(p.wilcoxon_method, Some(WilcoxonMethod::Exact));
        let [lo, hi] = p.diff_ci.unwrap();
        // Resampled means lie between the smallest and largest difference.
        let within = |v: f64| (-0.3 - 1e-12..=-0.1 + 1e-12).contains(&v);
        assert!(within(lo) && within(hi) && lo <= -0.2 && -0.2 <= hi, "{lo} {hi}");
        // Read the other way round: the same test, the difference and interval negated.
        let r = t.between("y", "x").unwrap();
        assert_eq!((r.a.as_str(), r.a_mean_mm, r.wilcoxon_p), ("y", p.b_mean_mm, p.wilcoxon_p));
        assert_eq!(r.diff_ci, Some([-hi, -lo]));
        assert!(t.between("x", "z").is_none());
        // Same inputs, same numbers.
        assert_eq!(like_for_like(&v, 500, 7, 0.95, 0.05).unwrap(), t);
    }

    #[test]
    fn fewer_than_three_common_sites_are_not_assessable() {
        let (tx, ty) = (sites(&["A", "B", "C"]), sites(&["D", "E"]));
        let v = [scores("x", &tx, two_reps(0.5), Err("three points")), scores("y", &ty, two_reps(0.6), Err("three points"))];
        let t = like_for_like(&v, 100, 1, 0.95, 0.05).unwrap();
        let p = &t.pairs[0];
        assert_eq!(p.sites, ["F"]);
        assert!(!p.assessable);
        assert_eq!(p.reason.as_deref(), Some("only 1 site that neither variant trained on"));
        assert!(p.diff_ci.is_none() && p.wilcoxon_p.is_none());
        assert!((p.mean_diff_mm.unwrap() + 0.1).abs() < 1e-12);
        let csv = t.to_csv();
        assert!(csv.lines().nth(1).unwrap().ends_with(",false,only 1 site that neither variant trained on"), "{csv}");
    }

    #[test]
    fn a_refittable_variant_contributes_its_refit_scores_at_its_training_sites() {
        // ls trains on every site and refits; 3pt trains on A, B, C and cannot.
        let (tl, tt) = (sites(&["A", "B", "C", "D", "E", "F"]), sites(&["A", "B", "C"]));
        let refits: Vec<(&str, u32, f64)> = two_reps(0.5).into_iter().map(|(s, r, e)| (s, r, e + 0.05)).collect();
        let v = [scores("ls", &tl, two_reps(0.5), Ok(refits)), scores("3pt", &tt, two_reps(0.4), Err("three points"))];
        let t = like_for_like(&v, 200, 3, 0.95, 0.05).unwrap();
        let ls = &t.variants[0].sites;
        assert_eq!(ls.len(), 6);
        assert!(ls.iter().all(|s| s.refit && s.n == 2));
        // A's refit mean: 0.55 and 0.57.
        assert!((ls[0].mean_mm - 0.56).abs() < 1e-12);
        assert!(t.variants[1].sites.iter().all(|s| !s.refit));
        let p = &t.pairs[0];
        assert_eq!(p.sites, ["D", "E", "F"]);
        // ls refit minus 3pt at each site: 0.05 + 0.1.
        assert!((p.mean_diff_mm.unwrap() - 0.15).abs() < 1e-12);
        let [lo, hi] = p.diff_ci.unwrap();
        assert!((lo - 0.15).abs() < 1e-12 && (hi - 0.15).abs() < 1e-12);
    }

    #[test]
    fn bad_confidence_is_an_error() {
        assert!(matches!(like_for_like(&[], 10, 1, 1.5, 0.05), Err(TablesError::BadConfidence(_))));
    }
}
