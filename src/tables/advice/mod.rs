//! `tables/advice.json` (SPEC §20-21): what the numbers say to do. "What to use" (measured
//! data only; docs/methods.md): among the variants `regpipe export` can write as one pose
//! with a held-out score at the most sites, the one with the lowest held-out mean (ties:
//! the first in experiment order).
//! Those variants are compared on the same sites, so their means are comparable; whether
//! the choice is really better than the runner-up is read from the pair's own
//! like-for-like test on their common sites, and a variant scored held out at fewer sites
//! whose mean is lower is named beside it, with the same test on the sites both have.
//! The error to expect is given three ways: the held-out mean with its site-bootstrap
//! interval (of the mean over these sites), a t prediction interval for one new site's
//! mean, and the 95th percentile and maximum of the held-out single touches. A variant
//! export cannot write (a residual field, a clustering) with a lower mean is named as
//! such, and so is a cheaper one (fewer training sites) the tests cannot tell from the
//! choice. Then the reading of each variant's observed / predicted error ratio against
//! its thresholds, the seatings far from their site's others, what to do next, and the
//! `regpipe export` command.
//!
//! Every reading is made here, from the like-for-like table, the TRE table and the
//! orientation check; the report renders the file.

#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize};

use super::heldout::VariantScores;
use super::like_for_like::{Lean, LikeForLike, VariantHeldOut, held_out_scores};
use super::tre::{MIN_SITES_FOR_OUTLIERS, TreTable};
use crate::data::outliers::OutlierSeating;
use crate::format::{fixed, p_equals_at};
use crate::formats::ensemble_summary::ErrorBudget;
use crate::registration::Method;

/// Below this observed / predicted ratio the error reads as "near 1": the touches' own
/// noise explains it (docs/methods.md, predicted versus observed error).
pub const RATIO_NEAR_ONE: f64 = 1.5;
/// Below this ratio (1 / 1.5) the touches scatter more than the fit errs: the prediction,
/// built from that scatter, is too large, which outlier seatings do.
pub const RATIO_SCATTER: f64 = 1.0 / RATIO_NEAR_ONE;
/// Above this ratio the robot's systematic error dominates: no absence of outlier sites
/// makes the data one rigid map.
pub const SYSTEMATIC_RATIO: f64 = 2.0;

/// A variant as the advice names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdviceVariant {
    pub id: String,
    pub label: String,
    pub method: Method,
    /// The base of an annealing or residual-field variant.
    pub base: Option<String>,
    /// The sites it trains on: how many is what registering with it costs.
    pub training_sites: Vec<String>,
    /// Whose registration it is, in a dataset of several robots: the choice is compared
    /// only with the same robot's variants.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
}

impl AdviceVariant {
    /// `regpipe export` writes it as one pose (a clustering maps by kernel, a residual
    /// field adds a field to its base).
    pub fn exportable(&self) -> bool {
        !matches!(self.method, Method::Clustering | Method::ResidualField)
    }
}

/// What the `advice` node computes from, besides the like-for-like table, the TRE table
/// and the orientation check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdviceInput {
    pub confidence: f64,
    /// "What to use" is for measured data only.
    pub measured: bool,
    /// The experiment file as the export command names it.
    pub experiment_file: String,
    /// How many sites the scored seatings cover, and where they are in N.
    pub scored_sites: usize,
    pub scored_n: Vec<[f64; 3]>,
    /// Seatings beyond `[statistics] outlier_mad` robust SDs of their site's others.
    pub outliers: Vec<OutlierSeating>,
    pub outlier_mad: f64,
    /// Experiment order.
    pub variants: Vec<AdviceVariant>,
    /// The error budget of the `[report] ensemble` (its `summary.json`), when it has one:
    /// which testbed error source is largest for each variant.
    pub budget: Option<ErrorBudget>,
}

/// The dependencies' results the advice reads.
#[derive(Debug, Clone, Copy)]
pub struct AdviceEvidence<'a> {
    pub like_for_like: Option<&'a LikeForLike>,
    pub tre: Option<&'a TreTable>,
    /// The variants whose fit has the breadboard upside down.
    pub flipped: &'a [String],
    /// Each variant's scores and refit scores, experiment order: its held-out single
    /// touches are its own fit's where it did not train, the refit's where it did.
    pub scores: &'a [VariantScores<'a>],
}

/// `tables/advice.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Advice {
    pub confidence: f64,
    /// `None` on simulated or reconstructed data, or without held-out scores.
    pub choice: Option<Choice>,
    pub runner_up: Option<Alternative>,
    /// Exportable variants with fewer held-out sites and a lower held-out mean, experiment order.
    pub fewer_sites: Vec<Alternative>,
    /// Exportable variants with fewer training sites than the choice that the tests
    /// cannot tell from it.
    pub cheaper: Vec<Alternative>,
    /// Variants `regpipe export` cannot write as one pose with a lower held-out mean.
    pub not_exportable: Vec<Alternative>,
    /// Seatings beyond `outlier_mad` robust SDs of their site's others.
    pub outliers: Vec<OutlierSeating>,
    pub outlier_mad: f64,
    /// The export command for the choice, and what it writes.
    pub export_command: Option<String>,
    pub export_note: Option<String>,
    /// Each single-transform variant's observed / predicted ratio read against the thresholds.
    pub tre_reading: Vec<TreReading>,
    pub thresholds: Thresholds,
    /// The run's ratios in one sentence, and the rigid-body check's finding.
    pub tre_finding: String,
    pub rigid_finding: String,
}

/// The variant to use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Choice {
    pub variant: String,
    pub label: String,
    pub method: Method,
    /// The held-out sites the candidates are scored at (the most any variant has), and how
    /// many variants have that many.
    pub n_sites: usize,
    pub candidates: usize,
    /// Its held-out mean over `n_seatings` seatings, with its site-bootstrap interval.
    pub held_out_mean_mm: f64,
    pub mean_ci: Option<[f64; 2]>,
    pub n_seatings: usize,
    /// Where one new site's mean error falls: the t prediction interval over the per-site
    /// held-out means (`None` with fewer than 2 sites).
    pub new_site_pi: Option<[f64; 2]>,
    /// The held-out single touches' 95th percentile (numpy's linear) and maximum.
    pub p95_mm: Option<f64>,
    pub max_mm: Option<f64>,
    /// The scored sites span three dimensions: off the board's plane the figures rest on
    /// measurements too.
    pub off_plane_supported: bool,
    /// Some held-out scores come from leave-one-site-out refits (at its training sites).
    pub from_refits: bool,
    /// Its fit has the breadboard upside down.
    pub flipped: bool,
    pub observed_over_predicted: Option<f64>,
    /// Why this one, the error to expect, what the ratio says to do next, and the
    /// warning of a flipped fit, as the "What to use" box says them.
    pub why: String,
    pub expect: Vec<String>,
    pub next: String,
    pub flipped_warning: Option<String>,
}

/// Another variant beside the choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Alternative {
    pub variant: String,
    pub label: String,
    pub held_out_mean_mm: Option<f64>,
    pub n_sites: usize,
    pub separation: Separation,
    /// The comparison as the box says it.
    pub text: String,
}

/// How the chosen variant compares with another on their common sites.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reading", rename_all = "kebab-case")]
pub enum Separation {
    /// Significantly lower (Wilcoxon p < α, leaning as [`crate::tables::like_for_like::LikeForLikePair::lean`] says).
    Lower { n_sites: usize, p: f64 },
    /// Significantly higher.
    Higher { n_sites: usize, p: f64 },
    /// Neither; `p` is `None` when the pair could not be tested (`reason`).
    NotDistinguishable { n_sites: usize, p: Option<f64>, reason: Option<String> },
}

/// What an observed / predicted ratio says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RatioReading {
    /// Below `scatter`: the touches scatter more than the fit errs (outlier seatings?).
    Scatter,
    /// Below `near_one`: localisation noise dominates.
    Noise,
    /// At or above it: systematic robot error dominates.
    Systematic,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreReading {
    pub variant: String,
    pub label: String,
    pub ratio: Option<f64>,
    pub reading: Option<RatioReading>,
    /// The ensemble budget's largest source for this variant, where there is a budget.
    pub largest_source: Option<LargestSource>,
    /// The reading in words, as the report's table shows it.
    pub text: Option<String>,
}

/// The largest error source of a variant in the ensemble's budget: its median mean error
/// with that source alone, against every source on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LargestSource {
    pub source: String,
    pub name: String,
    pub alone_mm: f64,
    pub all_mm: f64,
    /// The budget's members.
    pub members: u64,
}

impl LargestSource {
    /// "the plate's bow: 0.36 of 0.71 mm alone".
    pub fn words(&self) -> String {
        format!("{}: {} of {} mm alone", self.name, fixed(self.alone_mm, 2), fixed(self.all_mm, 2))
    }
}

/// `variant`'s largest source in `budget`.
fn largest_source(budget: Option<&ErrorBudget>, variant: &str) -> Option<LargestSource> {
    let budget = budget?;
    let v = budget.variants.iter().find(|v| v.variant == variant)?;
    let source = budget.sources.iter().find(|s| Some(&s.source) == v.largest.as_ref())?;
    let alone_mm = *v.alone.get(&source.source)?;
    Some(LargestSource { source: source.source.clone(), name: source.name.clone(), alone_mm, all_mm: v.all_mm, members: budget.members })
}

/// A ratio's reading in words; a systematic one names the budget's largest source.
fn reading_text(reading: RatioReading, largest: Option<&LargestSource>) -> String {
    match reading {
        RatioReading::Scatter => "touches scatter more than the fit errs: look for outlier seatings".to_string(),
        RatioReading::Noise => "localisation noise dominates".to_string(),
        RatioReading::Systematic => match largest {
            Some(l) => format!("systematic error (robot, plate or sites) dominates; in the testbed ensemble the largest source is {}", l.words()),
            None => "systematic error (robot, plate or sites) dominates".to_string(),
        },
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    pub scatter: f64,
    pub near_one: f64,
    pub systematic: f64,
}

pub const THRESHOLDS: Thresholds = Thresholds { scatter: RATIO_SCATTER, near_one: RATIO_NEAR_ONE, systematic: SYSTEMATIC_RATIO };

impl RatioReading {
    pub fn of(ratio: f64) -> RatioReading {
        if ratio < RATIO_SCATTER {
            RatioReading::Scatter
        } else if ratio < RATIO_NEAR_ONE {
            RatioReading::Noise
        } else {
            RatioReading::Systematic
        }
    }
}

pub fn advice(input: &AdviceInput, evidence: AdviceEvidence) -> Advice {
    let alpha = 1.0 - input.confidence;
    let tre_reading = evidence.tre.map_or_else(Vec::new, |t| {
        t.variants
            .iter()
            .map(|v| {
                let reading = v.ratio.map(RatioReading::of);
                let largest_source = largest_source(input.budget.as_ref(), &v.variant);
                let text = reading.map(|r| reading_text(r, largest_source.as_ref()));
                TreReading { variant: v.variant.clone(), label: v.label.clone(), ratio: v.ratio, reading, largest_source, text }
            })
            .collect()
    });
    let mut advice = Advice {
        confidence: input.confidence,
        choice: None,
        runner_up: None,
        fewer_sites: Vec::new(),
        cheaper: Vec::new(),
        not_exportable: Vec::new(),
        outliers: input.outliers.clone(),
        outlier_mad: input.outlier_mad,
        export_command: None,
        export_note: None,
        tre_finding: evidence.tre.map_or_else(String::new, |t| tre_finding(t, &tre_reading)),
        rigid_finding: String::new(),
        tre_reading,
        thresholds: THRESHOLDS,
    };
    if let Some(table) = evidence.like_for_like.filter(|_| input.measured) {
        what_to_use(input, table, evidence, alpha, &mut advice);
    }
    // After the choice: the check quotes the ratio of the variant "What to use" names.
    advice.rigid_finding = evidence.tre.map_or_else(String::new, |t| rigid_finding(t, advice.choice.as_ref().map(|c| c.variant.as_str())));
    advice
}

/// The candidates: the variants with a held-out mean at the most sites.
struct Candidates<'a> {
    best: &'a VariantHeldOut,
    best_mean: f64,
    sites: usize,
    count: usize,
    runner_up: Option<&'a VariantHeldOut>,
    fewer_sites: Vec<&'a VariantHeldOut>,
}

/// The candidates among the variants `eligible` admits.
fn candidates<'a>(table: &'a LikeForLike, eligible: &dyn Fn(&str) -> bool) -> Option<Candidates<'a>> {
    let scored: Vec<(&VariantHeldOut, f64)> = table.variants.iter().filter(|v| eligible(&v.variant)).filter_map(|v| v.mean_mm.map(|m| (v, m))).collect();
    let sites = scored.iter().map(|(v, _)| v.sites.len()).max()?;
    let at_most: Vec<(&VariantHeldOut, f64)> = scored.iter().copied().filter(|(v, _)| v.sites.len() == sites).collect();
    // min_by keeps the first of equal means: experiment order breaks ties.
    let &(best, best_mean) = at_most.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let runner_up = at_most.iter().filter(|(v, _)| v.variant != best.variant).min_by(|a, b| a.1.total_cmp(&b.1)).map(|(v, _)| *v);
    let fewer_sites = scored.iter().filter(|(v, m)| v.sites.len() < sites && *m < best_mean).map(|(v, _)| *v).collect();
    Some(Candidates { best, best_mean, sites, count: at_most.len(), runner_up, fewer_sites })
}

/// `best` against `other` on their common sites (best − other).
fn separation(table: &LikeForLike, best: &VariantHeldOut, other: &VariantHeldOut, alpha: f64) -> Separation {
    let Some(pair) = table.between(&best.variant, &other.variant) else {
        return Separation::NotDistinguishable { n_sites: 0, p: None, reason: Some("no like-for-like comparison".into()) };
    };
    let n_sites = pair.n_sites;
    let (Some(p), Some(_), true) = (pair.wilcoxon_p, pair.mean_diff_mm, pair.assessable) else {
        return Separation::NotDistinguishable { n_sites, p: None, reason: pair.reason.clone() };
    };
    match (p < alpha, pair.lean()) {
        (true, Some(Lean::Lower)) => Separation::Lower { n_sites, p },
        (true, Some(Lean::Higher)) => Separation::Higher { n_sites, p },
        _ => Separation::NotDistinguishable { n_sites, p: Some(p), reason: None },
    }
}

fn mm(x: f64) -> String {
    format!("{} mm", fixed(x, 3))
}

/// "not distinguishable (Wilcoxon p = 0.625)" and its kin, `best` being the subject.
fn separation_text(best: &str, other: &str, s: &Separation, alpha: f64) -> String {
    match s {
        Separation::Lower { n_sites, p } => {
            format!("on their {n_sites} common sites {best} is significantly lower (Wilcoxon p {})", p_equals_at(Some(*p), alpha))
        }
        Separation::Higher { n_sites, p } => {
            format!("on their {n_sites} common sites {other} is significantly lower (Wilcoxon p {})", p_equals_at(Some(*p), alpha))
        }
        Separation::NotDistinguishable { n_sites, p: Some(p), .. } => {
            format!("on their {n_sites} common sites the two are not distinguishable (Wilcoxon p {})", p_equals_at(Some(*p), alpha))
        }
        Separation::NotDistinguishable { reason, .. } => format!("the two cannot be compared ({})", reason.as_deref().unwrap_or("no test")),
    }
}

/// A word a shell reads as one: quoted when it holds anything but plain path characters.
fn shell_word(word: &str) -> String {
    if !word.is_empty() && word.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+:=,".contains(c)) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

fn what_to_use(input: &AdviceInput, table: &LikeForLike, evidence: AdviceEvidence, alpha: f64, advice: &mut Advice) {
    let variant_of = |id: &str| input.variants.iter().find(|v| v.id == id);
    let Some(first) = candidates(table, &|id| variant_of(id).is_some_and(AdviceVariant::exportable)) else { return };
    // With several robots, the choice is weighed only against its own robot's variants:
    // another robot's registration is no alternative for this one.
    let robot = variant_of(&first.best.variant).and_then(|v| v.robot.clone());
    let same_robot = |id: &str| variant_of(id).is_some_and(|v| v.exportable() && v.robot == robot);
    let Some(c) = candidates(table, &same_robot) else { return };
    let best = c.best;
    let Some(variant) = variant_of(&best.variant) else { return };
    let at = if c.sites == input.scored_sites { format!("all {} scored sites", c.sites) } else { format!("{} sites, the most any variant has", c.sites) };
    let of = robot.as_ref().map_or_else(String::new, |r| format!(" of robot {r}"));
    let why = match c.count {
        1 => format!("the only variant{of} export can write with a held-out score at {at}, and so the one whose held-out error is known best."),
        n => format!("the lowest held-out mean error of the {n} variants{of} export can write with a held-out score at {at}."),
    };
    let n_seatings: usize = best.sites.iter().map(|s| s.n).sum();
    let mean = c.best_mean;
    let site_means: Vec<f64> = best.sites.iter().map(|s| s.mean_mm).collect();
    // A mean error is never negative: the interval's lower end is clipped at 0.
    let new_site_pi = crate::stats::t_prediction_interval(&site_means, input.confidence).ok().flatten().map(|[lo, hi]| [lo.max(0.0), hi]);
    let touches: Vec<f64> =
        evidence.scores.iter().find(|v| v.id == best.variant).map_or_else(Vec::new, |v| held_out_scores(v).into_iter().map(|(_, e)| e).collect());
    let p95_mm = crate::stats::bootstrap::quantile_linear(&touches, 0.95).ok();
    let max_mm = crate::stats::descriptive::max(&touches);
    let from_refits = best.sites.iter().any(|s| s.refit);
    let off_plane_supported =
        crate::registration::orientation::coplanarity(&input.scored_n).is_some_and(|spread| spread >= crate::registration::orientation::COPLANAR_SPREAD_RATIO);
    let expect = expect_text(input, best, mean, n_seatings, new_site_pi, p95_mm.zip(max_mm), from_refits, off_plane_supported);
    let alternative = |v: &VariantHeldOut, text: &dyn Fn(&Separation) -> String| {
        let separation = separation(table, best, v, alpha);
        Alternative {
            variant: v.variant.clone(),
            label: v.label.clone(),
            held_out_mean_mm: v.mean_mm,
            n_sites: v.sites.len(),
            text: text(&separation),
            separation,
        }
    };
    let mean_text = |v: &VariantHeldOut| v.mean_mm.map_or("n/a".to_string(), mm);
    advice.runner_up =
        c.runner_up.map(|r| alternative(r, &|s| format!("Runner-up: {}, {}; {}.", r.label, mean_text(r), separation_text(&best.label, &r.label, s, alpha))));
    // Cheaper: fewer training sites, and no test tells it from the choice.
    let training = |v: &VariantHeldOut| variant_of(&v.variant).map_or(0, |o| o.training_sites.len());
    let cheaper = |v: &VariantHeldOut| {
        v.variant != best.variant
            && variant_of(&v.variant).is_some_and(AdviceVariant::exportable)
            && training(v) < variant.training_sites.len()
            && matches!(separation(table, best, v, alpha), Separation::NotDistinguishable { p: Some(_), .. })
    };
    let cheaper_text =
        |v: &VariantHeldOut| format!("it trains on {} sites against {}, and no test tells the two apart: cheaper", training(v), variant.training_sites.len());
    advice.fewer_sites = c
        .fewer_sites
        .iter()
        .map(|v| {
            alternative(v, &|s| {
                let also = if cheaper(v) { format!(" ({})", cheaper_text(v)) } else { String::new() };
                format!(
                    "{} has a lower held-out mean, {}, but only at {} sites{also}; {}.",
                    v.label,
                    mean_text(v),
                    v.sites.len(),
                    separation_text(&best.label, &v.label, s, alpha)
                )
            })
        })
        .collect();
    advice.cheaper = table
        .variants
        .iter()
        .filter(|v| cheaper(v) && !c.fewer_sites.iter().any(|f| f.variant == v.variant))
        .map(|v| {
            alternative(v, &|s| {
                format!("{}, held-out mean {}: {}; {}.", v.label, mean_text(v), cheaper_text(v), separation_text(&best.label, &v.label, s, alpha))
            })
        })
        .collect();
    advice.not_exportable = table
        .variants
        .iter()
        .filter(|v| v.mean_mm.is_some_and(|m| m < mean) && variant_of(&v.variant).is_some_and(|o| !o.exportable()))
        .map(|v| {
            let how = match variant_of(&v.variant).map(|o| o.method) {
                Some(Method::ResidualField) => "if your controller applies the field: registrations.json carries it with its formula",
                _ => "if your controller switches transforms by target: registrations.json lists every kernel's pose",
            };
            alternative(v, &|s| format!("Lower, {how}: {}, {}; {}.", v.label, mean_text(v), separation_text(&best.label, &v.label, s, alpha)))
        })
        .collect();
    let ratio = advice.tre_reading.iter().find(|v| v.variant == best.variant).and_then(|v| v.ratio);
    let next = next_text(ratio, &advice.outliers, advice.outlier_mad);
    let flipped = evidence.flipped.contains(&best.variant);
    let export = |id: &str| format!("regpipe export {} --variant {}", shell_word(&input.experiment_file), shell_word(id));
    let (command, note) = if flipped {
        (
            export(&best.variant) + " --accept-flipped",
            "Not recommended: export refuses this fit without --accept-flipped, because it has the breadboard upside down.".to_string(),
        )
    } else {
        (export(&best.variant), "Add --format urscript or --format ros for a controller.".to_string())
    };
    advice.export_command = Some(command);
    advice.export_note = Some(note);
    advice.choice = Some(Choice {
        variant: best.variant.clone(),
        label: best.label.clone(),
        method: variant.method,
        n_sites: c.sites,
        candidates: c.count,
        held_out_mean_mm: mean,
        mean_ci: best.mean_ci,
        n_seatings,
        new_site_pi,
        p95_mm,
        max_mm,
        off_plane_supported,
        from_refits,
        flipped,
        observed_over_predicted: ratio,
        why,
        expect,
        next,
        flipped_warning: flipped
            .then(|| "Its fit has the breadboard upside down (the warning at the top): fix the site file and run again before using it.".to_string()),
    });
}

/// The error to expect, three ways, and where the figures come from: one sentence a line.
#[allow(clippy::too_many_arguments)]
fn expect_text(
    input: &AdviceInput,
    best: &VariantHeldOut,
    mean: f64,
    n_seatings: usize,
    new_site_pi: Option<[f64; 2]>,
    p95_max: Option<(f64, f64)>,
    from_refits: bool,
    off_plane_supported: bool,
) -> Vec<String> {
    let level = fixed(100.0 * input.confidence, 0);
    let k = best.sites.len();
    let mut text = match best.mean_ci {
        Some([lo, hi]) => format!(
            "Expect a mean error of {} over places like the {k} scored ones ({level} % site-bootstrap interval of that mean {} to {}; {n_seatings} held-out seatings)",
            mm(mean),
            fixed(lo, 3),
            mm(hi)
        ),
        None => format!("Expect a mean error of {} over places like the {k} scored ones ({n_seatings} held-out seatings)", mm(mean)),
    };
    text += &match new_site_pi {
        Some([lo, hi]) => format!(
            "; at one new site, its mean error lies between {} and {} ({level} % prediction interval over the {k} sites' held-out means).",
            fixed(lo, 3),
            mm(hi)
        ),
        None => ".".to_string(),
    };
    let mut lines = vec![text];
    if let Some((p95, max)) = p95_max {
        lines.push(format!("Single touches: 95 % at or below {}, the largest {}.", mm(p95), mm(max)));
    }
    let mut provenance = if from_refits {
        "Every figure is held out: at its training sites, a refit without the site scored it.".to_string()
    } else {
        "Every figure is held out: scored only at sites it did not train on.".to_string()
    };
    if !off_plane_supported {
        provenance += " The scored sites lie in one plane: nothing measured supports these figures above or below the board.";
    }
    lines.push(provenance);
    lines
}

/// What the choice's observed / predicted ratio says to do next. Outlier seatings come
/// first: they inflate the touches' own repeatability, and with it the prediction, so no
/// ratio reads true until they are re-touched or left out.
fn next_text(ratio: Option<f64>, outliers: &[OutlierSeating], outlier_mad: f64) -> String {
    if !outliers.is_empty() {
        let entries: Vec<String> = outliers.iter().map(|o| format!("\"{}/{}/{}\"", o.phase, o.site, o.rep)).collect();
        let (what, its, it) = if outliers.len() == 1 {
            ("seating".to_string(), "its site's", "it inflates")
        } else {
            (format!("{} seatings", outliers.len()), "their sites'", "they inflate")
        };
        return format!(
            "Re-touch or leave out the {what} named above first ([data] exclude = [{}]): beyond {} robust SDs of {its} other reps, {it} the \
             touches' own repeatability and with it the predicted error, so no observed / predicted ratio{} reads true until then.",
            entries.join(", "),
            fixed(outlier_mad, 0),
            ratio.map_or(String::new(), |r| format!(" (now {})", fixed(r, 2)))
        );
    }
    let Some(r) = ratio else {
        return "No predicted error for this variant (predicted versus observed covers variants with one transform).".to_string();
    };
    let times = fixed(r, 2);
    match RatioReading::of(r) {
        RatioReading::Scatter => format!(
            "Observed error is {times} times what the touches’ own repeatability predicts (below {}): the touches scatter more than the fit errs. \
             Look for seatings far from their site's others (none is beyond the outlier rule: check the touches by hand) before trusting either figure.",
            fixed(RATIO_SCATTER, 2)
        ),
        RatioReading::Noise => format!(
            "Observed error is {times} times what the touches’ own repeatability predicts (near 1, below {RATIO_NEAR_ONE}): measurement noise explains it, so more \
             training sites, spread wider, or more touches per site will help as predicted."
        ),
        RatioReading::Systematic => format!(
            "Observed error is {times} times what the touches’ own repeatability predicts (above {RATIO_NEAR_ONE}): measurement noise does not explain the error. \
             Look for a systematic cause (the robot’s kinematic calibration, the breadboard’s bow, the sites’ positions): more touches will not remove it."
        ),
    }
}

/// "In this run the ratio runs from 2.10 (Large 5-point) to 4.31 (Small 3-point): ...",
/// and, with an ensemble budget, its largest source for the variant of the largest ratio.
fn tre_finding(t: &TreTable, readings: &[TreReading]) -> String {
    let mut text = ratio_finding(t);
    let highest = readings.iter().filter(|r| r.ratio.is_some()).max_by(|a, b| a.ratio.unwrap_or(0.0).total_cmp(&b.ratio.unwrap_or(0.0)));
    if let Some((r, l)) = highest.and_then(|r| r.largest_source.as_ref().map(|l| (r, l))) {
        let same = readings.iter().filter(|x| x.largest_source.as_ref().is_some_and(|y| y.source == l.source)).count();
        let with = readings.iter().filter(|x| x.largest_source.is_some()).count();
        text.push_str(&format!(
            " In the testbed ensemble ({} members' error budget) the largest source for {} is {}; it is the largest for {same} of the {with} variants with a ratio.",
            l.members,
            r.label,
            l.words()
        ));
    }
    text
}

fn ratio_finding(t: &TreTable) -> String {
    let with_ratio: Vec<(&str, f64)> = t.variants.iter().filter_map(|v| v.ratio.map(|r| (v.label.as_str(), r))).collect();
    match (with_ratio.iter().min_by(|a, b| a.1.total_cmp(&b.1)), with_ratio.iter().max_by(|a, b| a.1.total_cmp(&b.1))) {
        (Some(low), Some(high)) => format!(
            "In this run the ratio runs from {} ({}) to {} ({}): {}.",
            fixed(low.1, 2),
            low.0,
            fixed(high.1, 2),
            high.0,
            if low.1 >= RATIO_NEAR_ONE {
                "every variant's error is mostly systematic error (robot, plate or sites), not the touches' noise"
            } else if high.1 < RATIO_NEAR_ONE {
                "every variant's error is about what the touches' noise explains"
            } else {
                "some variants are limited by the touches' noise, others by systematic error (robot, plate or sites)"
            }
        ),
        _ => "No variant has both a prediction and scored errors.".to_string(),
    }
}

/// What the rigid-body check finds, read with the ratios: no outlier site is not one
/// rigid map when the observed error is far above the touches' own prediction.
/// The rigid-body check's reading. Its ratio is the chosen variant's where "What to use"
/// chose one (one story per number: the variant the reader is told to use), else the
/// largest over the variants.
fn rigid_finding(t: &TreTable, chosen: Option<&str>) -> String {
    let judged = |c: &crate::registration::rigid_check::RigidCheck| c.sites.len() >= MIN_SITES_FOR_OUTLIERS;
    let flagged: Vec<String> = t
        .rigid_checks
        .iter()
        .filter_map(|r| r.check.as_ref().filter(|c| !c.outliers.is_empty()).map(|c| format!("{}: {}", r.label, c.outliers.join(", "))))
        .collect();
    let judged_count = t.rigid_checks.iter().filter(|r| r.check.as_ref().is_some_and(judged)).count();
    let chosen = chosen.and_then(|id| t.variants.iter().find(|v| v.variant == id));
    let systematic = match chosen {
        Some(v) => v.ratio.map(|r| (r, format!("the observed error of {} (the variant “What to use” names) is {} times", v.label, fixed(r, 2)))),
        None => t.variants.iter().filter_map(|v| v.ratio).reduce(f64::max).map(|r| (r, format!("the observed error is up to {} times", fixed(r, 2)))),
    }
    .filter(|&(r, _)| r > SYSTEMATIC_RATIO);
    if judged_count == 0 {
        format!("No variant trains on the {MIN_SITES_FOR_OUTLIERS} or more sites the rule needs: the check cannot decide whether one rigid map fits.")
    } else if flagged.is_empty() {
        match systematic {
            Some((_, observed)) => format!(
                "No training site of the {judged_count} variant(s) with {MIN_SITES_FOR_OUTLIERS} or more sites lies beyond 3 robust standard deviations of the others, \
                 so no single site stands out; but {observed} the predicted (above {}): systematic error (robot, plate or sites), spread over \
                 the work volume, dominates, and the data are not shown to be consistent with one rigid map.",
                fixed(SYSTEMATIC_RATIO, 0)
            ),
            None => format!(
                "No training site of the {judged_count} variant(s) with {MIN_SITES_FOR_OUTLIERS} or more sites lies beyond 3 robust standard deviations of the others, \
                 and the observed error is within {} times the predicted: the training data are consistent with one rigid map.",
                fixed(SYSTEMATIC_RATIO, 0)
            ),
        }
    } else {
        format!(
            "Sites beyond 3 robust standard deviations ({}): re-seat them and check their positions in N; a site that stays an outlier marks a \
             part of the work volume where the robot's own error bends the map.",
            flagged.join("; ")
        )
    }
}
