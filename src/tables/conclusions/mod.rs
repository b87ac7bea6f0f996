//! The paper's Section VI takeaways, each judged by one primary analysis (docs/methods.md,
//! "Verdicts"): the `conclusions` node, which writes `tables/conclusions.json`.
//! Conclusions 1-3 compare variants: the unit is the site, the sample the evaluation
//! seatings at the sites none of a contrast's two variants trained on (per-site means,
//! paired), tested by the Wilcoxon signed-rank test with Holm over the conclusion's own
//! contrasts, and for equivalence by two one-sided paired t-tests at ±`min_effect_mm`.
//! The paired t-test on the same differences is a named sensitivity analysis, Holm over
//! the same family; the interval beside a verdict is its t interval at Holm's step-down
//! level ([`contrasts`]). Where the exact signed-rank test cannot reach the level at n
//! sites whatever the data, the reading is inconclusive for that reason, with the t result.
//! Conclusion 4 compares two dependent correlations (Section V, [`correlations`]).
//! Beside each verdict, the same contrasts on the like-for-like held-out scores, which
//! also score training sites by leave-one-site-out refits. Variants are found by method
//! and training sites, not by label ([`rules`]), so the rules also apply to experiments
//! that name their variants differently.
//!
//! The result is data; the report renders it, and every number the evidence quotes is a
//! field of the same row ([`sourced`]). In a simulated testbed, [`truth`] applies each
//! conclusion's own contrasts to the noise-free errors: whether the claim is true there,
//! beside whether the verdict detected it.

mod correlations;
mod rules;
mod sentences;
pub mod sourced;
#[cfg(test)]
mod tests;
pub mod truth;

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use super::contrasts::{self, Contrast};
use super::heldout::VariantScores;
use super::like_for_like::{Lean, LikeForLike, LikeForLikePair, PairSettings, VariantHeldOut, compare, held_out_sites};
use super::{Section5, Table2Row};
use crate::registration::{Method, ScoredSeating};
pub use sourced::unsourced_numbers;
pub use truth::Truth;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The primary test is significant in the claimed direction.
    Supported,
    /// Significant in the opposite direction, or shown smaller than `min_effect_mm`.
    Contradicted,
    /// Neither: absence of evidence, not evidence against.
    Inconclusive,
    /// No contrast with 3 common sites (or no analysis at all).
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
    /// Neither, with so few sites that the exact signed-rank test could not have reached
    /// the level after Holm whatever the data (2 / 2^n times the family exceeds it): an
    /// inconclusive reading for that reason, the paired t-test reported beside it.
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
            Reading::Underpowered => "inconclusive",
            Reading::NotAssessable => "not assessable",
        }
    }
}

/// One contrast of a conclusion, a − b (the claim: a is lower): the like-for-like pair's
/// own fields, and what the conclusion adds to them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContrastRow {
    #[serde(flatten)]
    pub pair: LikeForLikePair,
    /// `wilcoxon_p` and `tost_p` Holm-adjusted over the conclusion's contrasts.
    pub adjusted_p: Option<f64>,
    pub adjusted_equivalence_p: Option<f64>,
    /// The smallest Holm-adjusted signed-rank p these sites allow (all differences on one
    /// side, no ties or zeros): 2 / 2^n times the family's size, at most 1.
    pub smallest_attainable_p: Option<f64>,
    /// The paired t-test (sensitivity analysis): `t_p` Holm-adjusted over the same
    /// family, and its t interval at the level Holm tests the contrast at.
    #[serde(default)]
    pub adjusted_t_p: Option<f64>,
    #[serde(default)]
    pub t_interval: Option<[f64; 2]>,
    #[serde(default)]
    pub t_interval_confidence: Option<f64>,
    pub reading: Reading,
    /// Held-out only: the variants (labels) scored by a refit at some common sites.
    #[serde(default)]
    pub refit: Vec<String>,
    /// Clustering variants of the contrast whose kernels ran their pairs over all training
    /// sites (a cluster without a usable triangle of its own): labels and counts.
    #[serde(default)]
    pub all_pairs: Vec<AllPairs>,
}

/// A clustering variant some of whose kernels fell back to all training pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AllPairs {
    pub label: String,
    /// Kernels whose pairs ran over all training sites, of `kernels`.
    pub falling_back: usize,
    pub kernels: usize,
}

impl AllPairs {
    /// "both kernels use all training pairs": the clustering does not cluster.
    pub fn text(&self) -> String {
        match (self.falling_back, self.kernels) {
            (2, 2) => "both kernels fall back to all training pairs".into(),
            (f, k) if f == k => format!("all {k} kernels fall back to all training pairs"),
            (1, k) => format!("1 of its {k} kernels falls back to all training pairs"),
            (f, k) => format!("{f} of its {k} kernels fall back to all training pairs"),
        }
    }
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
    /// The paper's two correlations (success against max and against mean error), at
    /// which the test's power is simulated; `None` without published values.
    pub paper_r_max_error: Option<f64>,
    pub paper_r_mean_error: Option<f64>,
    /// The Meng-Rosenthal-Rubin test's power by simulation (`stats::mrr_power`) at the
    /// paper's r, this run's `r_max_mean` and `n_variants`: a design figure.
    pub mrr_power: Option<f64>,
    pub mrr_power_draws: Option<usize>,
    pub mrr_power_monte_carlo_se: Option<f64>,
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
    /// The verdict in words: the family's reading contrast by contrast ("supported for X,
    /// not for Y"), the reason an exact test could not decide.
    #[serde(default)]
    pub verdict_text: String,
    /// 1 − confidence.
    #[serde(default)]
    pub level: f64,
    /// The headline contrast's interval: the sensitivity test's own (paired t) at
    /// `interval_confidence`, Holm's step-down level for it.
    pub interval: Option<[f64; 2]>,
    #[serde(default)]
    pub interval_confidence: Option<f64>,
    pub n_sites: Option<usize>,
    pub adjusted_p: Option<f64>,
    pub adjusted_equivalence_p: Option<f64>,
    /// The sensitivity test (`paired-t`) and the headline contrast's Holm-adjusted p.
    #[serde(default)]
    pub sensitivity_test: Option<String>,
    #[serde(default)]
    pub adjusted_t_p: Option<f64>,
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
    /// Table II's adjacent rows (each row against the previous) compared like for like,
    /// Holm over those rows: the report's held-out adjacent-row table.
    #[serde(default)]
    pub table2_adjacent: Vec<ContrastRow>,
}

/// A variant as the rules find it: by method, base and training sites.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConclusionVariant {
    pub id: String,
    pub label: String,
    pub method: Method,
    /// The refined variant of an annealing variant.
    pub base: Option<String>,
    pub training_sites: Vec<String>,
    /// The training sites' positions in N (mm), in the same order: the pattern's size.
    pub training_n: Vec<[f64; 3]>,
}

/// Which Section V conclusion 4 may read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Section5Source {
    /// The run's own (`section5`).
    Section5,
    /// The capture model's (`section5_model`): the dataset's outcomes came from the paper.
    Section5Model,
}

/// What the `conclusions` node computes from, besides its dependencies' results (every
/// variant's scored seatings, Table II, the like-for-like table and Section V).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConclusionsInput {
    pub confidence: f64,
    /// The primary analysis's site-bootstrap draws (0: no intervals, as an ensemble member keeps).
    pub resamples: usize,
    pub seed: u64,
    /// The equivalence margin (`[statistics] min_effect_mm`).
    pub min_effect_mm: f64,
    /// Experiment order.
    pub variants: Vec<ConclusionVariant>,
    pub section5_source: Section5Source,
    /// The paper's Section V r with max and with mean error, where published: conclusion
    /// 4's power is simulated there.
    #[serde(default)]
    pub paper_r: Option<[f64; 2]>,
}

/// The dependencies' results the verdicts read.
#[derive(Debug, Clone, Copy)]
pub struct Evidence<'a> {
    /// Every scored seating, variant by variant.
    pub errors: &'a [&'a [ScoredSeating]],
    /// Table II's rows (the best three-point fit is chosen by its mean).
    pub table2: &'a [Table2Row],
    pub like_for_like: Option<&'a LikeForLike>,
    /// The Section V that `section5_source` names, when the run has it.
    pub section5: Option<&'a Section5>,
    /// Clustering variants whose kernels fell back to all training pairs: (variant id,
    /// kernels falling back, kernels).
    pub all_pairs: &'a [(String, usize, usize)],
}

/// The stream prefix of the primary analysis's bootstrap (each pair its own stream).
const PRIMARY_STREAM: &str = "primary";
/// How the node names the signed-rank test (`test`).
pub const WILCOXON: &str = "wilcoxon-signed-rank";
const TOST: &str = "paired-t-tost";
/// How the node names the sensitivity test.
pub const PAIRED_T: &str = "paired-t";

/// A conclusion's input and evidence together, as every rule reads them, with each
/// variant's own held-out scores (`own_held_out`), gathered once for all the contrasts.
#[derive(Clone, Copy)]
struct Judging<'a> {
    input: &'a ConclusionsInput,
    evidence: Evidence<'a>,
    own: &'a [VariantHeldOut],
}

impl<'a> Judging<'a> {
    /// Runs `rule` on `input` and `evidence` with every variant's own held-out scores.
    fn with<T>(input: &'a ConclusionsInput, evidence: Evidence<'a>, rule: impl FnOnce(Judging) -> T) -> T {
        let own: Vec<VariantHeldOut> = input.variants.iter().map(|v| own_held_out_of(evidence, v)).collect();
        rule(Judging { input, evidence, own: &own })
    }
}

impl Judging<'_> {
    fn alpha(&self) -> f64 {
        1.0 - self.input.confidence
    }
}

pub fn judge(input: &ConclusionsInput, evidence: Evidence) -> Conclusions {
    Judging::with(input, evidence, |j| {
        let sites = rules::scored_sites(evidence.errors);
        let rows = vec![
            compared(j, 1, rules::MORE_POINTS, rules::more_points(input, &sites)),
            compared(j, 2, rules::LEARNING, rules::learning_gains(input, evidence.table2)),
            compared(j, 3, rules::LARGER, rules::larger_patterns(input)),
            correlations::max_error_indicator(input, evidence.section5),
        ];
        Conclusions {
            confidence: input.confidence,
            min_effect_mm: input.min_effect_mm,
            resamples: input.resamples,
            seed: input.seed,
            rows,
            table2_adjacent: table2_adjacent(j),
        }
    })
}

/// Table II's adjacent rows (row against previous row) on the like-for-like table, Holm
/// over them.
fn table2_adjacent(j: Judging) -> Vec<ContrastRow> {
    let Some(table) = j.evidence.like_for_like else { return Vec::new() };
    let ids: Vec<(&str, &str)> = j.evidence.table2.windows(2).map(|w| (w[1].variant.as_str(), w[0].variant.as_str())).collect();
    let alpha = j.alpha();
    let adjusted = contrasts::family(Some(table), &ids, alpha);
    let family = family_size(&adjusted);
    let label = |id: &str| table.variants.iter().find(|v| v.variant == id).map_or(id.to_string(), |v| v.label.clone());
    ids.iter()
        .zip(adjusted)
        .map(|(&(x, y), c)| match c {
            Some(c) => contrast_row(&c, alpha, family, Vec::new(), Vec::new()),
            None => ContrastRow::missing(x, &label(x), y, &label(y), "no like-for-like comparison".into()),
        })
        .collect()
}

/// A variant's own scores at the sites it did not train on (no refits): the primary sample.
fn own_held_out<'a>(j: Judging<'a>, v: &ConclusionVariant) -> Cow<'a, VariantHeldOut> {
    match j.own.iter().find(|h| h.variant == v.id) {
        Some(own) => Cow::Borrowed(own),
        None => Cow::Owned(own_held_out_of(j.evidence, v)),
    }
}

fn own_held_out_of(evidence: Evidence, v: &ConclusionVariant) -> VariantHeldOut {
    let scored = evidence.errors.iter().flat_map(|rows| rows.iter()).filter(|e| e.variant == v.id).map(|e| (e.site.as_str(), e.rep, e.e_mm)).collect();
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
    if !c.significant || p.mean_diff_mm.is_none() {
        return if smallest_attainable_p(p.n_sites, family) >= alpha { Reading::Underpowered } else { Reading::Undecided };
    }
    match p.lean() {
        Some(Lean::Lower) => Reading::Lower,
        Some(Lean::Higher) => Reading::Higher,
        None => Reading::Undecided,
    }
}

/// How many contrasts of a family Holm adjusts over (those with a p).
fn family_size(family: &[Option<Contrast>]) -> usize {
    family.iter().flatten().filter(|c| c.holm_p.is_some()).count()
}

fn contrast_row(c: &Contrast, alpha: f64, family: usize, refit: Vec<String>, all_pairs: Vec<AllPairs>) -> ContrastRow {
    ContrastRow {
        pair: c.pair.clone(),
        adjusted_p: c.holm_p,
        adjusted_equivalence_p: c.holm_tost_p,
        smallest_attainable_p: c.pair.assessable.then(|| smallest_attainable_p(c.pair.n_sites, family)),
        adjusted_t_p: c.holm_t_p,
        t_interval: c.t_interval,
        t_interval_confidence: c.t_interval_confidence,
        reading: reading(c, alpha, family),
        refit,
        all_pairs,
    }
}

impl ContrastRow {
    /// A contrast of `a` with `b` that has no comparison, and why.
    pub fn missing(a: &str, a_label: &str, b: &str, b_label: &str, reason: String) -> ContrastRow {
        ContrastRow {
            pair: LikeForLikePair::without_sites(a, a_label, b, b_label, reason),
            adjusted_p: None,
            adjusted_equivalence_p: None,
            smallest_attainable_p: None,
            adjusted_t_p: None,
            t_interval: None,
            t_interval_confidence: None,
            reading: Reading::NotAssessable,
            refit: Vec::new(),
            all_pairs: Vec::new(),
        }
    }

    /// Whether the paired t sensitivity interval excludes 0 (at its Holm level).
    pub fn t_interval_excludes_zero(&self) -> Option<bool> {
        self.t_interval.map(|[lo, hi]| lo > 0.0 || hi < 0.0)
    }
}

fn missing_row(x: &ConclusionVariant, y: &ConclusionVariant, reason: String) -> ContrastRow {
    ContrastRow::missing(&x.id, &x.label, &y.id, &y.label, reason)
}

/// The clustering variants of a contrast that fell back to all training pairs.
fn all_pairs_of(j: Judging, x: &ConclusionVariant, y: &ConclusionVariant) -> Vec<AllPairs> {
    [x, y]
        .into_iter()
        .filter_map(|v| {
            j.evidence.all_pairs.iter().find(|(id, falling_back, _)| *id == v.id && *falling_back > 0).map(|(_, falling_back, kernels)| AllPairs {
                label: v.label.clone(),
                falling_back: *falling_back,
                kernels: *kernels,
            })
        })
        .collect()
}

/// The verdict of a family of contrasts, each claiming a < b: supported when one is
/// significantly lower and none significantly higher (a significant loss in the family
/// says the gain is not general: inconclusive); contradicted when every one is
/// significantly higher or shown smaller than `min_effect_mm`; not assessable when no
/// contrast has 3 common sites; else inconclusive (including contrasts whose sites are
/// too few for the exact test to reach the level).
pub fn verdict_of(readings: &[Reading]) -> Verdict {
    let higher = readings.contains(&Reading::Higher);
    if readings.contains(&Reading::Lower) && !higher {
        Verdict::Supported
    } else if !readings.is_empty() && readings.iter().all(|r| matches!(r, Reading::Higher | Reading::Equivalent)) {
        Verdict::Contradicted
    } else if readings.iter().all(|r| *r == Reading::NotAssessable) {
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
        Verdict::Inconclusive => smallest_p(&|r| r.reading != Reading::NotAssessable),
        Verdict::Contradicted | Verdict::NotAssessable => rows.first(),
    }
}

/// A family's verdict and analysis from its contrast rows.
fn analysis(rows: Vec<ContrastRow>, sample: &str, j: Judging) -> (Verdict, Analysis) {
    let alpha = j.alpha();
    let readings: Vec<Reading> = rows.iter().map(|r| r.reading).collect();
    let verdict = verdict_of(&readings);
    let family = rows.iter().filter(|r| r.adjusted_p.is_some()).count().max(1);
    let mut evidence: Vec<String> = rows.iter().flat_map(|r| sentences::contrast(r, sample, family, j.input.min_effect_mm, alpha)).collect();
    if rows.len() > 1 {
        evidence.push(sentences::family(verdict, &rows));
    }
    let top = headline(&rows, verdict).cloned();
    let analysis = Analysis {
        test: Some(WILCOXON.into()),
        equivalence_test: Some(TOST.into()),
        effect: top.as_ref().and_then(|r| r.pair.mean_diff_mm),
        effect_unit: Some("mm".into()),
        verdict_text: sentences::verdict_text(verdict, &rows, alpha),
        level: alpha,
        interval: top.as_ref().and_then(|r| r.t_interval),
        interval_confidence: top.as_ref().and_then(|r| r.t_interval_confidence),
        n_sites: top.as_ref().map(|r| r.pair.n_sites),
        adjusted_p: top.as_ref().and_then(|r| r.adjusted_p),
        adjusted_equivalence_p: top.as_ref().and_then(|r| r.adjusted_equivalence_p),
        sensitivity_test: Some(PAIRED_T.into()),
        adjusted_t_p: top.as_ref().and_then(|r| r.adjusted_t_p),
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
        verdict_text: Verdict::NotAssessable.text().into(),
        level: 0.0,
        interval: None,
        interval_confidence: None,
        n_sites: None,
        adjusted_p: None,
        adjusted_equivalence_p: None,
        sensitivity_test: None,
        adjusted_t_p: None,
        holm_family: 0,
        contrasts: Vec::new(),
        correlations: None,
        evidence: vec![reason],
    }
}

/// The primary analysis of `contrasts`: own scores where neither trained, Holm over them.
fn primary(j: Judging, contrasts: &[(&ConclusionVariant, &ConclusionVariant)]) -> (Verdict, Analysis) {
    let i = j.input;
    let settings = PairSettings { resamples: i.resamples, seed: i.seed, confidence: i.confidence, min_effect_mm: i.min_effect_mm, stream: PRIMARY_STREAM };
    let pairs: Vec<Result<LikeForLikePair, String>> =
        contrasts.iter().map(|(x, y)| compare(&own_held_out(j, x), &own_held_out(j, y), &settings).map_err(|e| e.to_string())).collect();
    let alpha = j.alpha();
    let adjusted = contrasts::adjust(pairs.iter().map(|p| p.as_ref().ok().cloned()).collect(), alpha);
    let family = family_size(&adjusted);
    let rows = contrasts
        .iter()
        .zip(pairs.iter().zip(&adjusted))
        .map(|((x, y), (pair, c))| match (pair, c) {
            (_, Some(c)) => contrast_row(c, alpha, family, Vec::new(), all_pairs_of(j, x, y)),
            (Err(e), None) => missing_row(x, y, e.clone()),
            (Ok(_), None) => missing_row(x, y, "no comparison".into()),
        })
        .collect();
    analysis(rows, "neither trained on", j)
}

/// The same contrasts on the like-for-like held-out table (refits at training sites).
fn held_out(j: Judging, contrasts: &[(&ConclusionVariant, &ConclusionVariant)]) -> (Verdict, Analysis) {
    let Some(table) = j.evidence.like_for_like else {
        return (Verdict::NotAssessable, not_assessable("no like-for-like held-out table in this run".into()));
    };
    let ids: Vec<(&str, &str)> = contrasts.iter().map(|(x, y)| (x.id.as_str(), y.id.as_str())).collect();
    let alpha = j.alpha();
    let adjusted = contrasts::family(Some(table), &ids, alpha);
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
                contrast_row(&c, alpha, family, refit, all_pairs_of(j, x, y))
            }
            None => missing_row(x, y, "no like-for-like comparison".into()),
        })
        .collect();
    analysis(rows, "where both have a held-out score", j)
}

fn compared(j: Judging, number: usize, claim: rules::Claim, contrasts: rules::Contrasts) -> Conclusion {
    let ((verdict, mut primary), (held_out_verdict, held_out)) = match &contrasts {
        Ok(c) => (primary(j, c), held_out(j, c)),
        Err(reason) => ((Verdict::NotAssessable, not_assessable(reason.clone())), (Verdict::NotAssessable, not_assessable(reason.clone()))),
    };
    let mut cites = vec!["errors.e_mm".to_string()];
    if number == 2 {
        // The best three-point fit is chosen by its Table II mean.
        cites.push("table2.mean_mm".into());
    }
    if let (1, Ok(c)) = (number, &contrasts) {
        primary.evidence.insert(0, rules::what_more_points_compares(j.input, c, &rules::scored_sites(j.evidence.errors)));
    }
    cites.extend(["mean_diff_mm", "wilcoxon_p", "tost_p", "t_p", "t_se_mm", "t_df"].map(|f| format!("like_for_like.{f}")));
    let common_sites = held_out.n_sites.filter(|_| !held_out.contrasts.is_empty());
    Conclusion {
        number,
        claim: claim.claim.into(),
        rule: claim.rule.into(),
        verdict,
        held_out_verdict,
        cites,
        common_sites,
        min_effect_mm: j.input.min_effect_mm,
        primary,
        held_out,
    }
}
