//! `summary.json` of an ensemble (SPEC §13, §15 and §18): written by `regpipe ensemble`
//! (`ensemble::summary` computes it, `ensemble::percentiles`, `ensemble::sweeps` and
//! `ensemble::typical` add their parts) and read back by the run report
//! (`tables::ensemble_summary`), both through these types. The fields are serialised in
//! the order they are declared here, so the order of a field is part of the file.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub ensemble: String,
    pub title: String,
    pub regpipe_version: String,
    pub seeds: Seeds,
    pub grid: Vec<Vary>,
    pub confidence: f64,
    /// Over every member (`members` is their count).
    #[serde(flatten)]
    pub all: Point,
    /// One entry per grid point (empty without a grid), in member order.
    pub grid_points: Vec<GridPoint>,
    /// The experiment's sweeps over every member (SPEC §15).
    pub sweeps: Vec<SweepEnsemble>,
    /// Published numbers no member computes, each with why.
    pub paper_percentiles_skipped: Vec<SkippedNumber>,
    /// With a grid: where the paper is most typical, and which points make it typical.
    pub grid_typicality: Option<GridTypicality>,
    /// With a grid: which parameter moves each variant's median mean error most.
    pub sensitivity: Vec<Sensitivity>,
    /// The paper's effects among every member: each contrast the conclusions compare and
    /// each Table II pair the paper stars. Empty in summaries written before them.
    #[serde(default)]
    pub paper_effects: Vec<PaperEffect>,
    /// The published quantities the testbed was tuned to make typical (`table.field`, as
    /// the ensemble file's `tuned` names them); the effects were not among them.
    #[serde(default)]
    pub tuned: Vec<String>,
    /// With `[[ensemble.budget]]`: each variant's error with every source, with each
    /// source alone and without it (SPEC §22).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<ErrorBudget>,
    /// With `[[link]]`s: each link's errors across the members (SPEC §24).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkEnsemble>,
    /// Every two links between the same two robots, member by member.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub link_pairs: Vec<LinkPairEnsemble>,
}

/// One `[[link]]` across the members: 5/50/95 % quantiles of its mean inter-robot error at
/// the common sites, in sample, with each site left out of every fit, and without seating
/// noise (the same fits; `None` where no member has the figure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkEnsemble {
    pub link: String,
    pub method: String,
    pub from: String,
    pub to: String,
    pub from_robot: String,
    pub to_robot: String,
    pub in_sample_mean_mm: Option<Quantiles>,
    pub loso_mean_mm: Option<Quantiles>,
    pub true_mean_mm: Option<Quantiles>,
}

/// Two links `a` and `b` between the same two robots: how often `a` has the lower mean
/// error, left out and true (members where both have the figure), and the median of
/// a's minus b's left-out mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkPairEnsemble {
    pub a: String,
    pub b: String,
    pub a_lower_loso: Rate,
    pub a_lower_true: Rate,
    pub median_loso_difference_mm: Option<f64>,
    pub median_true_difference_mm: Option<f64>,
}

/// The error budget: the first `members` members re-run with one testbed error source
/// alone on (every other source zero) and with it off (the others as set), same seeds.
/// Every figure is the median over those members of the variant's mean error (Table II's
/// mean). Mean errors do not add: sources alone need not sum to all of them together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorBudget {
    pub members: u64,
    /// The sources, in the ensemble file's order.
    pub sources: Vec<BudgetSource>,
    /// Experiment order.
    pub variants: Vec<BudgetVariant>,
}

/// One error source of the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetSource {
    /// The testbed parameter (`errors.bow_mm`): the key of `alone` and `without`.
    pub source: String,
    /// In words (`the plate's bow`).
    pub name: String,
    /// Its size in member 0's testbed, in the parameter's unit.
    pub size: f64,
}

/// One variant's error budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetVariant {
    pub variant: String,
    pub label: String,
    /// Every source as the testbed sets it (the members' own mean errors).
    pub all_mm: f64,
    /// Each source alone, every other source zero.
    pub alone: BTreeMap<String, f64>,
    /// Each source zero, every other as set.
    pub without: BTreeMap<String, f64>,
    /// `all_mm` minus the sum of `alone`: what the sources alone do not add up to
    /// (negative when together they make less than their sum, as errors adding in
    /// quadrature do).
    pub remainder_mm: f64,
    /// The sources alone added in quadrature, sqrt(sum of `alone` squared): what the whole
    /// would be were the sources' errors independent and each the same alone as together.
    pub quadrature_mm: f64,
    /// The source with the largest `alone` (the first in file order on a tie).
    pub largest: Option<String>,
}

/// What the run report reads of the file: the top level's member count, verdicts and
/// paper percentiles (those of [`Summary::all`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    pub members: u64,
    /// Over every member, in conclusion order.
    pub verdicts: Vec<VerdictSummary>,
    /// Empty when the summary has none (ensembles written before SPEC §18).
    #[serde(default)]
    pub paper_percentiles: Vec<PaperPercentile>,
    /// Empty when the summary has none (ensembles written before them).
    #[serde(default)]
    pub paper_effects: Vec<PaperEffect>,
    #[serde(default)]
    pub tuned: Vec<String>,
    /// `None` when the ensemble has no budget.
    #[serde(default)]
    pub budget: Option<ErrorBudget>,
}

/// The members of the whole ensemble or of one grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub members: u64,
    pub stars: Vec<StarSummary>,
    pub verdicts: Vec<VerdictSummary>,
    pub variants: Vec<VariantSummary>,
    /// Every published number the members compute: where the paper's value sits.
    pub paper_percentiles: Vec<PaperPercentile>,
    /// Of the Table II means together (docs/methods.md); `None` without them, and per grid
    /// point on a grid too large for the joint table.
    pub joint_typicality: Option<f64>,
    /// Each compared number that some members do not have, with how many and why: they
    /// are left out of that number's percentile.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub paper_percentiles_without: Vec<MembersWithout>,
}

/// Members left out of one published number's percentile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MembersWithout {
    pub table: String,
    pub variant: Option<String>,
    pub field: String,
    /// Members without the number, of `of`.
    pub members: u64,
    pub of: u64,
    pub reason: String,
}

/// One point of the grid and its members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// The varied parameters' values, in grid order.
    pub parameters: Vec<ParameterValue>,
    #[serde(flatten)]
    pub point: Point,
    /// A percentile bootstrap interval of `joint_typicality` over the point's members (the
    /// same resampled seeds at every point; `grid_typicality.bootstrap`); `None` without
    /// a joint typicality and in summaries written before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_typicality_ci: Option<[f64; 2]>,
    /// Whether that interval overlaps the most typical point's: then the two are not told
    /// apart by this many members. `None` for the most typical point itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_distinguishable_from_best: Option<bool>,
}

/// Member i of a grid point uses seed `first + i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Seeds {
    pub first: u64,
    pub count: u64,
}

/// One varied testbed parameter (a dotted name of the testbed file) and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    pub parameter: String,
    pub values: Vec<f64>,
}

/// One varied parameter's value at a grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterValue {
    pub parameter: String,
    pub value: f64,
}

/// `count` members of `of`, as a fraction with its interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    pub count: u64,
    pub of: u64,
    pub fraction: f64,
    /// Two-sided Clopper-Pearson interval of `fraction` at the experiment's confidence.
    pub ci: [f64; 2],
}

/// One star of Tables I-III across the members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StarSummary {
    /// `table1`, `table2` or `table3`.
    pub table: String,
    /// The members-table column: `r_significant`, `ks_significant`, ...
    pub field: String,
    pub variant: String,
    pub label: String,
    /// The paper's star; `None` where the paper has no such star.
    pub paper: Option<bool>,
    pub with_star: Rate,
    /// Members whose star equals the paper's (the star's reproduction rate).
    pub agree: Option<Rate>,
}

/// One of the paper's conclusions across the members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerdictSummary {
    pub number: usize,
    pub claim: String,
    pub supported: Rate,
    /// Members with each other verdict.
    pub contradicted: u64,
    pub inconclusive: u64,
    pub not_assessable: u64,
    /// Members where the conclusion is true on the noise-free errors, of those where its
    /// truth is defined (docs/methods.md, "Truth"); absent when it is defined in none
    /// (conclusion 4) and in summaries written before truth was kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub true_rate: Option<Rate>,
    /// Supported among the members where it is true: the power of the paper's design.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detection_rate: Option<Rate>,
    /// Supported among the members where it is false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub false_support_rate: Option<Rate>,
    /// Contradicted among the members where it is true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contradicted_when_true: Option<Rate>,
}

/// 5/50/95 % quantiles over the members (numpy's linear).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    pub q05: f64,
    pub q50: f64,
    pub q95: f64,
}

/// One variant's errors across the members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantSummary {
    pub variant: String,
    pub label: String,
    pub mean_mm: Quantiles,
    pub max_mm: Quantiles,
    /// The paper's Table II mean and Table III max.
    pub paper_mean_mm: Option<f64>,
    pub paper_max_mm: Option<f64>,
}

/// Where one published number sits among the members' (SPEC §18).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperPercentile {
    pub table: String,
    /// `None` for a number over all the variants (Section V's r).
    pub variant: Option<String>,
    pub field: String,
    pub paper: f64,
    /// F: members whose value is <= the paper's, over the members with a value.
    pub fraction_at_or_below: f64,
    /// 2 min(F, G) capped at 1, G the fraction at or above; 2 min(F, 1 - F) when no
    /// member equals the paper's value.
    pub typicality: f64,
    /// typicality < 0.05.
    pub outside_central_95: bool,
}

/// One of the paper's effects among the members: the claim is that `a` (a variant id) has
/// the lower Table II mean error than `b`; the gain is mean(b) − mean(a).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperEffect {
    pub a: String,
    pub b: String,
    /// The paper's gain: its Table II mean of `b` minus that of `a`.
    pub paper_diff_mm: f64,
    /// Members whose gain is at least the paper's, over the members with both means.
    pub fraction_at_least: f64,
    /// The members' median gain (numpy's linear).
    pub median_diff_mm: f64,
    /// `conclusion N` (a contrast conclusion N compares) or `table2 star` (adjacent rows of
    /// the paper's Table II whose mean comparison the paper stars); a pair that is both is
    /// listed once, `conclusion N; table2 star`.
    pub source: String,
}

/// A published number the ensemble does not compare, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkippedNumber {
    pub table: String,
    /// The paper's row label (not every skipped row has a variant of the experiment).
    pub row: Option<String>,
    pub field: String,
    pub paper: Option<f64>,
    pub reason: String,
}

/// One of the experiment's sweeps across the members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepEnsemble {
    pub id: String,
    pub method: String,
    /// Fits per size in each member, at most.
    pub max_subsets: usize,
    pub sizes: Vec<SweepSizeEnsemble>,
    /// Fraction of members per knee size (members without a knee are left out).
    pub knee: BTreeMap<usize, f64>,
    /// Three-point sweeps: each ordering rule across the members.
    pub rules: Vec<RuleEnsemble>,
}

/// One ordering rule of the triangle's shape across the members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleEnsemble {
    pub rule: String,
    /// Quantiles of the members' share of triples where the rule picks the best order
    /// (1/6 by chance).
    pub best_fraction: Option<Quantiles>,
    /// Members where the rule picks the best order at least half the time.
    pub consistent: Rate,
}

/// One size of a sweep across the members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSizeEnsemble {
    pub size: usize,
    /// Members whose median is below the previous size's (`None` for the first size).
    pub fraction_lower: Option<Rate>,
    /// Quantiles of the members' medians; `None` when no member fitted this size.
    pub median_mm: Option<Quantiles>,
}

/// Over a grid: where the paper is most typical, and which points make it typical.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridTypicality {
    /// Index (into `grid_points`) of the point with the highest joint typicality; ties go
    /// to the point with more typical Table II means, then to the first in grid order.
    pub most_typical_point: Option<usize>,
    pub parameters: Vec<ParameterValue>,
    pub joint_typicality: Option<f64>,
    /// The plain three-point variants (method `three-point`) and the refined ones (every
    /// other method), by id.
    pub three_point: Vec<String>,
    pub refined: Vec<String>,
    /// Points where every Table II mean of the group has typicality >= 0.05.
    pub three_point_typical_at: Vec<usize>,
    pub refined_typical_at: Vec<usize>,
    /// Points where both groups are typical at once.
    pub all_typical_at: Vec<usize>,
    /// Why the joint table is left out (more than three varied parameters), else `None`.
    pub note: Option<String>,
    /// How `grid_points[i].joint_typicality_ci` were drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap: Option<JointBootstrap>,
    /// Points whose interval overlaps the most typical point's, grid order.
    #[serde(default)]
    pub not_distinguishable_from_best: Vec<usize>,
}

/// The bootstrap of the grid points' joint typicality.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointBootstrap {
    pub resamples: usize,
    /// The percentile interval's level (the experiment's confidence).
    pub confidence: f64,
    /// The ChaCha stream the resampled seed positions come from (`seed`, stream name).
    pub seed: u64,
    pub stream: String,
    /// Every point resamples the same seed positions (the points share their seeds).
    pub common_seeds: bool,
}

/// How one variant's median mean error moves with each varied parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    pub variant: String,
    pub label: String,
    /// The parameter with the largest |change_over_grid_mm|.
    pub strongest: Option<String>,
    pub by_parameter: Vec<ParameterSlope>,
}

/// One varied parameter's effect on one variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterSlope {
    pub parameter: String,
    /// Least-squares slope of the grid points' medians on the parameter's value (mm per
    /// unit of the parameter); on a complete grid the other parameters average out.
    /// `None` for a parameter with one value.
    pub slope_mm_per_unit: Option<f64>,
    /// The slope times the parameter's range on the grid: comparable across parameters.
    pub change_over_grid_mm: Option<f64>,
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    /// The bytes `regpipe ensemble` writes for `summary` (`ensemble::outputs`).
    fn written(summary: &Summary) -> String {
        let mut text = serde_json::to_string_pretty(summary).unwrap();
        text.push('\n');
        text
    }

    #[test]
    fn every_committed_summary_reads_back_to_its_own_bytes() {
        let reports = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
        let mut read = Vec::new();
        for entry in std::fs::read_dir(&reports).unwrap() {
            let path = entry.unwrap().path().join("summary.json");
            if !path.exists() {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let summary: Summary = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(written(&summary) == text, "{}: written back differently", path.display());
            read.push(path);
        }
        // The committed ensembles: one without a grid, one with.
        assert!(read.len() >= 2, "{read:?}");
    }
}
