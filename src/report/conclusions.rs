//! The paper's Section VI takeaways, each judged by one primary analysis (docs/methods.md,
//! "Verdicts"). Conclusions 1-3 compare variants: the unit is the site, the sample the
//! evaluation seatings at the sites none of a contrast's two variants trained on (per-site
//! means, paired), tested by the Wilcoxon signed-rank test with Holm over the
//! conclusion's own contrasts, and for equivalence by two one-sided paired t-tests at
//! ±`min_effect_mm`. Conclusion 4 compares two dependent correlations (Section V).
//! Beside each verdict, the same contrasts on the like-for-like held-out scores, which
//! also score training sites by leave-one-site-out refits. Variants are found by method
//! and training sites, not by label, so the rules also apply to experiments that name
//! their variants differently.
//!
//! The result is data (`tables/conclusions.json`); the report renders it, and every
//! number its evidence quotes is a field of the same row.

use serde::{Deserialize, Serialize};

use super::like_for_like::{self, Contrast};
use super::model::{ReportModel, VariantInfo};
use crate::format::{fixed, p_equals_at};
use crate::registration::Method;
use crate::tables::heldout::VariantScores;
use crate::tables::like_for_like::{LikeForLikePair, PairSettings, VariantHeldOut, compare, held_out_sites};
use crate::tables::section5::DECISIVE_POWER;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The primary test is significant in the claimed direction.
    Supported,
    /// Significant in the opposite direction, or shown smaller than `min_effect_mm`.
    Contradicted,
    /// Neither: absence of evidence, not evidence against.
    Inconclusive,
    /// Fewer than 3 common sites, or a test too weak to find the paper's effect.
    NotAssessable,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "inconclusive",
            Verdict::NotAssessable => "not assessable",
        }
    }
}

/// What one contrast x − y shows, the claim being x < y.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reading {
    /// Significantly lower (the claimed direction).
    Lower,
    /// Significantly higher.
    Higher,
    /// Shown within ±`min_effect_mm` by the equivalence test.
    Equivalent,
    /// Neither.
    Undecided,
    /// Neither, with so few sites that the test could not have reached the level after
    /// Holm whatever the data (its power is 0): not evidence either way.
    Underpowered,
    NotAssessable,
}

impl Reading {
    fn text(self) -> &'static str {
        match self {
            Reading::Lower => "significantly lower",
            Reading::Higher => "significantly higher",
            Reading::Equivalent => "shown smaller than the smallest difference that matters",
            Reading::Undecided => "no difference shown either way",
            Reading::Underpowered => "not assessable: too few sites for the test to reach significance",
            Reading::NotAssessable => "not assessable",
        }
    }
}

/// One contrast of a conclusion, a − b (the claim: a is lower).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContrastRow {
    pub a: String,
    pub a_label: String,
    pub b: String,
    pub b_label: String,
    pub n_sites: usize,
    /// The common sites, in site order.
    pub sites: Vec<String>,
    /// Mean over the common sites of each variant's per-site mean.
    pub a_mean_mm: Option<f64>,
    pub b_mean_mm: Option<f64>,
    /// Mean over the common sites of (a − b), with its site-bootstrap interval.
    pub effect_mm: Option<f64>,
    pub interval_mm: Option<[f64; 2]>,
    /// Wilcoxon signed-rank, two-sided: raw and Holm-adjusted over the conclusion's contrasts.
    pub p: Option<f64>,
    pub adjusted_p: Option<f64>,
    /// Paired t TOST at ±`min_effect_mm`: raw and Holm-adjusted over the same contrasts.
    pub equivalence_p: Option<f64>,
    pub adjusted_equivalence_p: Option<f64>,
    /// The smallest Holm-adjusted signed-rank p these sites allow (all differences on one
    /// side, no ties or zeros): 2 / 2^n times the family's size, at most 1.
    pub smallest_attainable_p: Option<f64>,
    pub reading: Reading,
    pub reason: Option<String>,
    /// Held-out only: the variants (labels) scored by a refit at some common sites.
    #[serde(default)]
    pub refit: Vec<String>,
}

/// Section V's two correlations and their comparison, as conclusion 4 reads them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correlations {
    /// `section5` or `section5_model`.
    pub source: String,
    pub n_variants: usize,
    pub r_max_error: Option<f64>,
    pub r_mean_error: Option<f64>,
    pub r_max_mean: Option<f64>,
    pub z: Option<f64>,
    pub p: Option<f64>,
    pub power_at_paper_r: Option<f64>,
    pub decisive_power: f64,
}

/// One analysis of a conclusion: its test, its headline contrast's effect and p, every
/// contrast, and the evidence in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    pub test: Option<String>,
    pub equivalence_test: Option<String>,
    /// The headline contrast's effect (mm, a − b), or |r_max| − |r_mean| (conclusion 4).
    pub effect: Option<f64>,
    /// `mm` or `|r|`.
    pub effect_unit: Option<String>,
    /// The effect's site-bootstrap interval.
    pub interval: Option<[f64; 2]>,
    pub n_sites: Option<usize>,
    pub adjusted_p: Option<f64>,
    pub adjusted_equivalence_p: Option<f64>,
    /// How many contrasts Holm adjusts over.
    pub holm_family: usize,
    pub contrasts: Vec<ContrastRow>,
    pub correlations: Option<Correlations>,
    pub evidence: Vec<String>,
}

/// One row of `tables/conclusions.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Conclusion {
    pub number: usize,
    pub claim: String,
    pub rule: String,
    /// From the primary analysis.
    pub verdict: Verdict,
    /// From the like-for-like held-out scores (refits at training sites).
    pub held_out_verdict: Verdict,
    /// The fields the judgement read, as `table.field` (never a field that came from the
    /// paper rather than the run, never a Table II star).
    pub cites: Vec<String>,
    /// Common sites of the held-out analysis's headline contrast.
    pub common_sites: Option<usize>,
    pub min_effect_mm: f64,
    /// The primary analysis.
    #[serde(flatten)]
    pub primary: Analysis,
    pub held_out: Analysis,
}

/// `tables/conclusions.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Conclusions {
    pub confidence: f64,
    pub min_effect_mm: f64,
    pub resamples: usize,
    pub seed: u64,
    pub rows: Vec<Conclusion>,
}

/// The stream prefix of the primary analysis's bootstrap (each pair its own stream).
const PRIMARY_STREAM: &str = "primary";
const WILCOXON: &str = "wilcoxon-signed-rank";
const TOST: &str = "paired-t-tost";

/// Which contrasts a conclusion compares, or why it has none.
type Contrasts<'a> = Result<Vec<(&'a VariantInfo, &'a VariantInfo)>, String>;

pub fn judge(model: &ReportModel) -> Conclusions {
    let e = &model.experiment;
    let rows = vec![
        compared(model, 1, MORE_POINTS, more_points(model)),
        compared(model, 2, LEARNING, learning_gains(model)),
        compared(model, 3, LARGER, larger_patterns(model)),
        max_error_indicator(model),
    ];
    Conclusions { confidence: e.confidence, min_effect_mm: e.min_effect_mm, resamples: e.bootstrap_resamples, seed: e.seed, rows }
}

struct Claim {
    claim: &'static str,
    rule: &'static str,
}

const MORE_POINTS: Claim = Claim {
    claim: "Adding registration data points reduces registration error.",
    rule: "the direct fit (three-point, combinatorial or least-squares) with the most training sites against the largest-pattern \
           three-point fit: lower error where neither trained",
};
const LEARNING: Claim = Claim {
    claim: "Applying machine learning or optimization (clustering, SA) to the registration data can give significant gains.",
    rule: "each annealing variant against its base and each clustering variant against the three-point fit with the lowest Table II \
           mean: at least one significantly lower where neither trained (Holm over these contrasts); contradicted when every \
           contrast is significantly higher or shown smaller than the smallest difference that matters",
};
const LARGER: Claim = Claim {
    claim: "Larger registration patterns result in lower registration error.",
    rule: "the three-point fit on the largest pattern against the one on the smallest: lower error where neither trained",
};

fn settings(model: &ReportModel) -> PairSettings<'static> {
    let e = &model.experiment;
    PairSettings { resamples: e.bootstrap_resamples, seed: e.seed, confidence: e.confidence, min_effect_mm: e.min_effect_mm, stream: PRIMARY_STREAM }
}

/// A variant's own scores at the sites it did not train on (no refits): the primary sample.
fn own_held_out(model: &ReportModel, v: &VariantInfo) -> VariantHeldOut {
    let scored = model.errors.iter().filter(|e| e.variant == v.id).map(|e| (e.site.as_str(), e.rep, e.e_mm)).collect();
    let scores = VariantScores { id: &v.id, label: &v.label, training_sites: &v.training_sites, scored, loso: Err("the primary analysis uses no refits") };
    VariantHeldOut { variant: v.id.clone(), label: v.label.clone(), sites: held_out_sites(&scores), mean_mm: None, mean_ci: None }
}

/// The smallest two-sided exact signed-rank p of `n` pairs, Holm-adjusted over `family`
/// tests: a lower bound whatever the data (ties and zeros only raise it).
fn smallest_attainable_p(n: usize, family: usize) -> f64 {
    let n = i32::try_from(n).unwrap_or(i32::MAX);
    (family.max(1) as f64 * 2.0 * 0.5f64.powi(n)).min(1.0)
}

fn reading(c: &Contrast, alpha: f64, family: usize) -> Reading {
    let p = &c.pair;
    if !p.assessable {
        return Reading::NotAssessable;
    }
    if c.holm_tost_p.is_some_and(|q| q < alpha) {
        return Reading::Equivalent;
    }
    let Some(d) = p.mean_diff_mm.filter(|_| c.significant) else {
        return if smallest_attainable_p(p.n_sites, family) >= alpha { Reading::Underpowered } else { Reading::Undecided };
    };
    // The rank sums and the mean must lean the same way for the test to have a direction.
    let (plus, minus) = (p.wilcoxon_r_plus.unwrap_or(d.max(0.0)), p.wilcoxon_r_minus.unwrap_or((-d).max(0.0)));
    if d < 0.0 && minus > plus {
        Reading::Lower
    } else if d > 0.0 && plus > minus {
        Reading::Higher
    } else {
        Reading::Undecided
    }
}

/// How many contrasts of a family Holm adjusts over (those with a p).
fn family_size(family: &[Option<Contrast>]) -> usize {
    family.iter().flatten().filter(|c| c.holm_p.is_some()).count()
}

fn contrast_row(c: &Contrast, alpha: f64, family: usize, refit: Vec<String>) -> ContrastRow {
    let p: &LikeForLikePair = &c.pair;
    ContrastRow {
        a: p.a.clone(),
        a_label: p.a_label.clone(),
        b: p.b.clone(),
        b_label: p.b_label.clone(),
        n_sites: p.n_sites,
        sites: p.sites.clone(),
        a_mean_mm: p.a_mean_mm,
        b_mean_mm: p.b_mean_mm,
        effect_mm: p.mean_diff_mm,
        interval_mm: p.diff_ci,
        p: p.wilcoxon_p,
        adjusted_p: c.holm_p,
        equivalence_p: p.tost_p,
        adjusted_equivalence_p: c.holm_tost_p,
        smallest_attainable_p: p.assessable.then(|| smallest_attainable_p(p.n_sites, family)),
        reading: reading(c, alpha, family),
        reason: p.reason.clone(),
        refit,
    }
}

fn missing_row(x: &VariantInfo, y: &VariantInfo, reason: String) -> ContrastRow {
    ContrastRow {
        a: x.id.clone(),
        a_label: x.label.clone(),
        b: y.id.clone(),
        b_label: y.label.clone(),
        n_sites: 0,
        sites: Vec::new(),
        a_mean_mm: None,
        b_mean_mm: None,
        effect_mm: None,
        interval_mm: None,
        p: None,
        adjusted_p: None,
        equivalence_p: None,
        adjusted_equivalence_p: None,
        smallest_attainable_p: None,
        reading: Reading::NotAssessable,
        reason: Some(reason),
        refit: Vec::new(),
    }
}

/// The verdict of a family of contrasts, each claiming a < b: supported when one is
/// significantly lower; contradicted when every one is significantly higher or shown
/// smaller than `min_effect_mm`; not assessable when none could be decided (too few
/// common sites, or too few for the test to reach the level); else inconclusive.
pub fn verdict_of(readings: &[Reading]) -> Verdict {
    if readings.contains(&Reading::Lower) {
        Verdict::Supported
    } else if !readings.is_empty() && readings.iter().all(|r| matches!(r, Reading::Higher | Reading::Equivalent)) {
        Verdict::Contradicted
    } else if readings.iter().all(|r| matches!(r, Reading::NotAssessable | Reading::Underpowered)) {
        Verdict::NotAssessable
    } else {
        Verdict::Inconclusive
    }
}

/// The contrast a verdict rests on: the significant gain with the smallest adjusted p, or
/// (inconclusive) the assessable contrast with the smallest adjusted p, else the first.
fn headline(rows: &[ContrastRow], verdict: Verdict) -> Option<&ContrastRow> {
    let smallest_p = |keep: &dyn Fn(&ContrastRow) -> bool| {
        rows.iter().filter(|r| keep(r)).min_by(|a, b| a.adjusted_p.unwrap_or(1.0).total_cmp(&b.adjusted_p.unwrap_or(1.0)))
    };
    match verdict {
        Verdict::Supported => smallest_p(&|r| r.reading == Reading::Lower),
        Verdict::Inconclusive => smallest_p(&|r| !matches!(r.reading, Reading::NotAssessable | Reading::Underpowered)),
        Verdict::Contradicted | Verdict::NotAssessable => rows.first(),
    }
}

fn mm(x: Option<f64>) -> String {
    x.map_or("n/a".to_string(), |v| fixed(v, 3))
}

fn interval_text(ci: Option<[f64; 2]>) -> String {
    ci.map_or("n/a".to_string(), |[lo, hi]| format!("[{}, {}]", fixed(lo, 3), fixed(hi, 3)))
}

/// One contrast in words; every number a field of the row (or of its conclusion).
fn contrast_evidence(r: &ContrastRow, sample: &str, family: usize, min_effect_mm: f64, alpha: f64) -> Vec<String> {
    if r.reading == Reading::NotAssessable {
        return vec![format!("{} vs {}: not assessable, {}", r.a_label, r.b_label, r.reason.as_deref().unwrap_or("too few common sites"))];
    }
    let mut lines = vec![format!(
        "{} vs {}, on the {} sites {sample}: {} vs {} mm, difference {} mm {}; Wilcoxon p (Holm over {}) {}; within ±{} mm, \
         equivalence p (Holm) {}: {}{}",
        r.a_label,
        r.b_label,
        r.n_sites,
        mm(r.a_mean_mm),
        mm(r.b_mean_mm),
        mm(r.effect_mm),
        interval_text(r.interval_mm),
        if family == 1 { "this conclusion's contrast".to_string() } else { format!("this conclusion's {family} contrasts") },
        p_equals_at(r.adjusted_p, alpha),
        fixed(min_effect_mm, 3),
        p_equals_at(r.adjusted_equivalence_p, alpha),
        r.reading.text(),
        match (r.reading, r.smallest_attainable_p) {
            (Reading::Underpowered, Some(p)) => format!(" (the smallest p these sites allow is {})", fixed(p, 3)),
            _ => String::new(),
        }
    )];
    match r.refit.as_slice() {
        [] => {}
        [one] => lines.push(format!("at its own training sites, {one} is scored by its refit without that site")),
        both => lines.push(format!("at their own training sites, {} are scored by their refits without that site", both.join(" and "))),
    }
    lines
}

/// A family's verdict and analysis from its contrast rows.
fn analysis(rows: Vec<ContrastRow>, sample: &str, model: &ReportModel) -> (Verdict, Analysis) {
    let alpha = 1.0 - model.experiment.confidence;
    let readings: Vec<Reading> = rows.iter().map(|r| r.reading).collect();
    let verdict = verdict_of(&readings);
    let family = rows.iter().filter(|r| r.adjusted_p.is_some()).count().max(1);
    let mut evidence: Vec<String> = rows.iter().flat_map(|r| contrast_evidence(r, sample, family, model.experiment.min_effect_mm, alpha)).collect();
    if rows.len() > 1 {
        evidence.push(format!(
            "a contrast significantly lower: {}; every contrast significantly higher or shown smaller than the smallest difference that matters: {}",
            if verdict == Verdict::Supported { "yes" } else { "no" },
            if verdict == Verdict::Contradicted { "yes" } else { "no" }
        ));
    }
    let top = headline(&rows, verdict).cloned();
    let analysis = Analysis {
        test: Some(WILCOXON.into()),
        equivalence_test: Some(TOST.into()),
        effect: top.as_ref().and_then(|r| r.effect_mm),
        effect_unit: Some("mm".into()),
        interval: top.as_ref().and_then(|r| r.interval_mm),
        n_sites: top.as_ref().map(|r| r.n_sites),
        adjusted_p: top.as_ref().and_then(|r| r.adjusted_p),
        adjusted_equivalence_p: top.as_ref().and_then(|r| r.adjusted_equivalence_p),
        holm_family: family,
        contrasts: rows,
        correlations: None,
        evidence,
    };
    (verdict, analysis)
}

fn not_assessable(reason: String) -> Analysis {
    Analysis {
        test: None,
        equivalence_test: None,
        effect: None,
        effect_unit: None,
        interval: None,
        n_sites: None,
        adjusted_p: None,
        adjusted_equivalence_p: None,
        holm_family: 0,
        contrasts: Vec::new(),
        correlations: None,
        evidence: vec![reason],
    }
}

/// The primary analysis of `contrasts`: own scores where neither trained, Holm over them.
fn primary(model: &ReportModel, contrasts: &[(&VariantInfo, &VariantInfo)]) -> (Verdict, Analysis) {
    let settings = settings(model);
    let pairs: Vec<Result<LikeForLikePair, String>> =
        contrasts.iter().map(|(x, y)| compare(&own_held_out(model, x), &own_held_out(model, y), &settings).map_err(|e| e.to_string())).collect();
    let alpha = 1.0 - model.experiment.confidence;
    let adjusted = like_for_like::adjust(pairs.iter().map(|p| p.as_ref().ok().cloned()).collect(), alpha);
    let family = family_size(&adjusted);
    let rows = contrasts
        .iter()
        .zip(pairs.iter().zip(&adjusted))
        .map(|((x, y), (pair, c))| match (pair, c) {
            (_, Some(c)) => contrast_row(c, alpha, family, Vec::new()),
            (Err(e), None) => missing_row(x, y, e.clone()),
            (Ok(_), None) => missing_row(x, y, "no comparison".into()),
        })
        .collect();
    analysis(rows, "neither trained on", model)
}

/// The same contrasts on the like-for-like held-out table (refits at training sites).
fn held_out(model: &ReportModel, contrasts: &[(&VariantInfo, &VariantInfo)]) -> (Verdict, Analysis) {
    let Some(table) = model.like_for_like.as_ref() else {
        return (Verdict::NotAssessable, not_assessable("no like-for-like held-out table in this run".into()));
    };
    let ids: Vec<(&str, &str)> = contrasts.iter().map(|(x, y)| (x.id.as_str(), y.id.as_str())).collect();
    let alpha = 1.0 - model.experiment.confidence;
    let adjusted = like_for_like::family(model, &ids);
    let family = family_size(&adjusted);
    let rows = contrasts
        .iter()
        .zip(adjusted)
        .map(|((x, y), c)| match c {
            Some(c) => {
                let refit = [x, y]
                    .into_iter()
                    .filter(|v| table.variants.iter().any(|h| h.variant == v.id && h.sites.iter().any(|s| s.refit && c.pair.sites.contains(&s.site))))
                    .map(|v| v.label.clone())
                    .collect();
                contrast_row(&c, alpha, family, refit)
            }
            None => missing_row(x, y, "no like-for-like comparison".into()),
        })
        .collect();
    analysis(rows, "where both have a held-out score", model)
}

fn compared(model: &ReportModel, number: usize, claim: Claim, contrasts: Contrasts) -> Conclusion {
    let ((verdict, primary), (held_out_verdict, held_out)) = match &contrasts {
        Ok(c) => (primary(model, c), held_out(model, c)),
        Err(reason) => ((Verdict::NotAssessable, not_assessable(reason.clone())), (Verdict::NotAssessable, not_assessable(reason.clone()))),
    };
    let mut cites = vec!["errors.e_mm".to_string()];
    if number == 2 {
        // The best three-point fit is chosen by its Table II mean.
        cites.push("table2.mean_mm".into());
    }
    cites.extend(["mean_diff_mm", "diff_ci", "wilcoxon_p", "tost_p"].map(|f| format!("like_for_like.{f}")));
    let common_sites = held_out_headline_sites(&held_out);
    Conclusion {
        number,
        claim: claim.claim.into(),
        rule: claim.rule.into(),
        verdict,
        held_out_verdict,
        cites,
        common_sites,
        min_effect_mm: model.experiment.min_effect_mm,
        primary,
        held_out,
    }
}

fn held_out_headline_sites(a: &Analysis) -> Option<usize> {
    a.n_sites.filter(|_| !a.contrasts.is_empty())
}

// ---------------------------------------------------------------------------------------
// Which variants each conclusion compares (as before: by method, sites and pattern size).

fn direct_with_most_sites(model: &ReportModel) -> Option<&VariantInfo> {
    model.variants.iter().filter(|v| matches!(v.method, Method::ThreePoint | Method::Combinatorial | Method::LeastSquares)).fold(
        None::<&VariantInfo>,
        |best, v| match best {
            Some(b) if b.training_sites.len() >= v.training_sites.len() => Some(b),
            _ => Some(v),
        },
    )
}

fn more_points(model: &ReportModel) -> Contrasts<'_> {
    match (direct_with_most_sites(model), three_point_by_extent(model).last().copied()) {
        (Some(most), Some(three)) if most.training_sites.len() > three.training_sites.len() => Ok(vec![(most, three)]),
        _ => Err("no direct fit with more training sites than a three-point fit".into()),
    }
}

/// Each annealing variant against its base, each clustering variant against the best
/// three-point fit.
fn learning_gains(model: &ReportModel) -> Contrasts<'_> {
    let best_three = best_three_point(model);
    let by_id = |id: &str| model.variants.iter().find(|v| v.id == id);
    let contrasts: Vec<(&VariantInfo, &VariantInfo)> = model
        .variants
        .iter()
        .filter_map(|v| match (v.method, v.base.as_deref()) {
            (Method::Annealing, Some(base)) => by_id(base).map(|b| (v, b)),
            (Method::Clustering, _) => best_three.map(|t| (v, t)),
            _ => None,
        })
        .collect();
    if contrasts.is_empty() { Err("no annealing or clustering variant to compare".into()) } else { Ok(contrasts) }
}

/// The three-point fit with the lowest Table II mean.
fn best_three_point(model: &ReportModel) -> Option<&VariantInfo> {
    three_point_by_extent(model)
        .into_iter()
        .filter_map(|v| model.table2.iter().find(|r| r.variant == v.id).map(|r| (v, r)))
        .min_by(|a, b| a.1.mean_mm.total_cmp(&b.1.mean_mm))
        .map(|(v, _)| v)
}

fn larger_patterns(model: &ReportModel) -> Contrasts<'_> {
    let three = three_point_by_extent(model);
    match (three.first(), three.last()) {
        (Some(small), Some(large)) if pattern_extent(model, small) < pattern_extent(model, large) => Ok(vec![(large, small)]),
        (Some(_), Some(_)) if three.len() > 1 => Err("the three-point variants share one pattern size".into()),
        _ => Err("fewer than two three-point patterns of different size".into()),
    }
}

/// Diagonal of the bounding box of a variant's training sites in N (mm).
fn pattern_extent(model: &ReportModel, variant: &VariantInfo) -> f64 {
    let points: Vec<[f64; 3]> = variant.training_sites.iter().filter_map(|id| model.sites.iter().find(|s| &s.id == id).map(|s| s.position_n)).collect();
    let span = |axis: usize| {
        let values = points.iter().map(|p| p[axis]);
        let max = values.clone().fold(f64::NEG_INFINITY, f64::max);
        let min = values.fold(f64::INFINITY, f64::min);
        if max >= min { max - min } else { 0.0 }
    };
    (span(0).powi(2) + span(1).powi(2) + span(2).powi(2)).sqrt()
}

fn three_point_by_extent(model: &ReportModel) -> Vec<&VariantInfo> {
    let mut three: Vec<&VariantInfo> = model.variants.iter().filter(|v| v.method == Method::ThreePoint).collect();
    three.sort_by(|a, b| pattern_extent(model, a).total_cmp(&pattern_extent(model, b)));
    three
}

// ---------------------------------------------------------------------------------------
// Conclusion 4: Section V's two correlations over the same variants.

/// Which Section V a judgement may use: the run's own, unless its outcomes came from the
/// paper, in which case the capture model's (when there).
fn validation_section5(model: &ReportModel) -> (&'static str, Option<&crate::tables::Section5>) {
    if model.table3_inputs.is_empty() { ("section5", model.section5.as_ref()) } else { ("section5_model", model.section5_model.as_ref()) }
}

fn max_error_indicator(model: &ReportModel) -> Conclusion {
    let alpha = 1.0 - model.experiment.confidence;
    let (source, s5) = validation_section5(model);
    let claim = "Maximum registration error is a better performance indicator than mean error.";
    let rule = "Section V: success correlates more strongly (|r|) with max error than with mean error, and Meng, Rosenthal & Rubin's \
                test of the two dependent correlations is significant in that direction";
    let cites =
        ["r_max_error", "r_mean_error", "dependent_correlations.r_max_mean", "dependent_correlations.z", "dependent_correlations.p", "power_at_paper_r"]
            .map(|f| format!("{source}.{f}"))
            .to_vec();
    let held_out = not_assessable("Section V correlates the variants' errors with their success: held-out scoring does not apply".into());
    let (verdict, primary) = match s5 {
        None => (Verdict::NotAssessable, not_assessable("no peg-in-hole trials (no Section V)".into())),
        Some(s5) => correlations_analysis(source, s5, alpha, !model.table3_inputs.is_empty()),
    };
    Conclusion {
        number: 4,
        claim: claim.into(),
        rule: rule.into(),
        verdict,
        held_out_verdict: Verdict::NotAssessable,
        cites,
        common_sites: None,
        min_effect_mm: model.experiment.min_effect_mm,
        primary,
        held_out,
    }
}

fn correlations_analysis(source: &str, s5: &crate::tables::Section5, alpha: f64, model_outcomes: bool) -> (Verdict, Analysis) {
    let dependent = s5.dependent_correlations.as_ref();
    let correlations = Correlations {
        source: source.to_string(),
        n_variants: s5.n,
        r_max_error: s5.r_max_error,
        r_mean_error: s5.r_mean_error,
        r_max_mean: dependent.map(|d| d.r_max_mean),
        z: dependent.map(|d| d.z),
        p: dependent.map(|d| d.p),
        power_at_paper_r: s5.power_at_paper_r,
        decisive_power: DECISIVE_POWER,
    };
    let (Some(r_max), Some(r_mean)) = (s5.r_max_error, s5.r_mean_error) else {
        let reason = s5.reason.clone().unwrap_or_else(|| "a Section V correlation is missing".into());
        return (Verdict::NotAssessable, Analysis { correlations: Some(correlations), ..not_assessable(reason) });
    };
    let effect = r_max.abs() - r_mean.abs();
    let mut evidence = vec![format!(
        "success against max error: r = {}; against mean error: r = {}; over {} variants{}",
        fixed(r_max, 3),
        fixed(r_mean, 3),
        s5.n,
        dependent.map_or(String::new(), |d| format!(", whose max and mean errors correlate with r = {}", fixed(d.r_max_mean, 3)))
    )];
    if model_outcomes {
        evidence.push("on the capture model's own outcomes (the dataset's outcomes come from the paper's counts)".into());
    }
    let verdict = match dependent {
        None => {
            evidence.push(
                "the two correlations cannot be compared: fewer than four variants, a perfect correlation, or max and mean error that move as one".into(),
            );
            Verdict::NotAssessable
        }
        Some(d) => {
            evidence.push(format!(
                "|r| with max error minus |r| with mean error: {}; Meng, Rosenthal & Rubin z = {}, p {}",
                fixed(effect, 3),
                fixed(d.z, 3),
                p_equals_at(Some(d.p), alpha)
            ));
            let significant = d.p < alpha;
            // A test too weak to find the paper's effect cannot count against the claim.
            let weak = s5.power_at_paper_r.filter(|power| *power < DECISIVE_POWER);
            match (significant, d.z > 0.0 && effect > 0.0, weak) {
                (true, true, _) => Verdict::Supported,
                (true, false, _) => Verdict::Contradicted,
                (false, _, Some(power)) => {
                    evidence.push(format!(
                        "not assessable: with {} points the max-error test's power at the paper's r is {} (below {})",
                        s5.n,
                        fixed(power, 2),
                        fixed(DECISIVE_POWER, 1)
                    ));
                    Verdict::NotAssessable
                }
                (false, _, None) => Verdict::Inconclusive,
            }
        }
    };
    let analysis = Analysis {
        test: Some(crate::tables::section5::DEPENDENT_CORRELATIONS_TEST.into()),
        equivalence_test: None,
        effect: Some(effect),
        effect_unit: Some("|r|".into()),
        interval: None,
        n_sites: None,
        adjusted_p: dependent.map(|d| d.p),
        adjusted_equivalence_p: None,
        holm_family: 1,
        contrasts: Vec::new(),
        correlations: Some(correlations),
        evidence,
    };
    (verdict, analysis)
}

// ---------------------------------------------------------------------------------------
// What the report's table shows of each row.

#[derive(Debug, Serialize)]
pub struct ConclusionView {
    pub number: usize,
    pub claim: String,
    pub rule: String,
    /// CSS class and words.
    pub verdict: Verdict,
    pub verdict_text: &'static str,
    /// The primary analysis's effect, interval, sites, test and adjusted p.
    pub summary: Option<String>,
    pub evidence: Vec<String>,
    pub held_out: Verdict,
    pub held_out_text: &'static str,
    pub held_out_evidence: Vec<String>,
}

/// How the report names a test.
fn test_name(test: &str) -> &str {
    match test {
        WILCOXON => "Wilcoxon signed-rank",
        crate::tables::section5::DEPENDENT_CORRELATIONS_TEST => "Meng, Rosenthal & Rubin",
        other => other,
    }
}

/// The effect, interval, sample size, test and adjusted p of an analysis, in one line:
/// "difference -0.276 mm [-0.353, -0.201], 11 sites, Wilcoxon signed-rank, adjusted p < 0.001".
pub(super) fn summary(a: &Analysis, alpha: f64) -> Option<String> {
    let effect = a.effect?;
    let mut parts = vec![match a.effect_unit.as_deref() {
        Some("mm") => format!("difference {} mm", fixed(effect, 3)),
        _ => format!("|r| difference {}", fixed(effect, 3)),
    }];
    if let Some(ci) = a.interval {
        parts[0] += &format!(" {}", interval_text(Some(ci)));
    }
    if let Some(n) = a.n_sites {
        parts.push(format!("{n} sites"));
    }
    if let Some(n) = a.correlations.as_ref().map(|c| c.n_variants) {
        parts.push(format!("{n} variants"));
    }
    if let Some(test) = &a.test {
        parts.push(test_name(test).to_string());
    }
    parts.push(format!("adjusted p {}", p_equals_at(a.adjusted_p, alpha)));
    Some(parts.join(", "))
}

pub fn view(table: &Conclusions) -> Vec<ConclusionView> {
    let alpha = 1.0 - table.confidence;
    table
        .rows
        .iter()
        .map(|c| ConclusionView {
            number: c.number,
            claim: c.claim.clone(),
            rule: c.rule.clone(),
            verdict: c.verdict,
            verdict_text: c.verdict.text(),
            summary: summary(&c.primary, alpha),
            evidence: c.primary.evidence.clone(),
            held_out: c.held_out_verdict,
            held_out_text: c.held_out_verdict.text(),
            held_out_evidence: c.held_out.evidence.clone(),
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// Every number the evidence quotes is a field of its row.

/// The numbers in a row's evidence (`evidence` and `held_out.evidence` of a
/// `tables/conclusions.json` row) that are not one of the row's JSON numbers printed at
/// the digits shown ("< 0.001" stands for a p below it). Variant labels are left out
/// first: their digits ("3-point") are names, not numbers.
pub fn unsourced_numbers(row: &serde_json::Value) -> Vec<String> {
    let mut numbers = Vec::new();
    let mut labels = Vec::new();
    collect(row, &mut numbers, &mut labels);
    labels.sort_by_key(|l: &String| std::cmp::Reverse(l.len()));
    let texts = [&row["evidence"], &row["held_out"]["evidence"]];
    let lines: Vec<&str> = texts.iter().filter_map(|t| t.as_array()).flatten().filter_map(|l| l.as_str()).collect();
    let mut unsourced = Vec::new();
    for line in lines {
        let mut text = line.to_string();
        for label in &labels {
            text = text.replace(label.as_str(), " ");
        }
        for token in number_tokens(&text) {
            let decimals = token.split_once('.').map_or(0, |(_, d)| d.len());
            let sourced = numbers.iter().any(|&x| if decimals == 0 { x.fract() == 0.0 && fixed(x, 0) == token } else { fixed(x, decimals) == token })
                || (token == "0.001" && text.contains("< 0.001") && numbers.iter().any(|&x| x < 0.001));
            if !sourced {
                unsourced.push(format!("{token} in \"{line}\""));
            }
        }
    }
    unsourced
}

fn collect(value: &serde_json::Value, numbers: &mut Vec<f64>, labels: &mut Vec<String>) {
    match value {
        serde_json::Value::Number(n) => numbers.extend(n.as_f64()),
        serde_json::Value::Array(items) => items.iter().for_each(|v| collect(v, numbers, labels)),
        serde_json::Value::Object(map) => {
            for (key, v) in map {
                match (key.as_str(), v) {
                    ("a_label" | "b_label", serde_json::Value::String(s)) => labels.push(s.clone()),
                    ("refit", serde_json::Value::Array(items)) => labels.extend(items.iter().filter_map(|l| l.as_str().map(str::to_string))),
                    _ => collect(v, numbers, labels),
                }
            }
        }
        _ => {}
    }
}

/// "-0.364", "11", "0.05": a digit run with at most one decimal point, its sign when the
/// minus does not end a word.
fn number_tokens(text: &str) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts_word = i == 0 || !chars[i - 1].is_alphanumeric();
        let signed = chars[i] == '-' && starts_word && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit());
        if !(signed || chars[i].is_ascii_digit() && starts_word) {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        let mut point = false;
        while i < chars.len() && (chars[i].is_ascii_digit() || (chars[i] == '.' && !point && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit()))) {
            point |= chars[i] == '.';
            i += 1;
        }
        tokens.push(chars[start..i].iter().collect());
    }
    tokens
}

#[cfg(test)]
mod tests;
