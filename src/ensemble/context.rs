//! What every output of an ensemble needs besides the members' records: the ensemble's
//! own description, the study's variants and conclusions, the paper's numbers. Written
//! into each shard, so `merge` needs nothing but the shard folders.

use serde::{Deserialize, Serialize};

use super::file::Ensemble;
use super::member::MemberStudy;
use crate::formats::ensemble_summary::{BudgetSource, Seeds, Vary};
use crate::study::paths::display_path;
use crate::tables::Published;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConclusionInfo {
    pub number: usize,
    pub claim: String,
    pub rule: String,
    /// The variant ids `[a, b]` of each contrast it compares (the claim: a is lower), as
    /// the probe member's study chose them.
    #[serde(default)]
    pub contrasts: Vec<[String; 2]>,
}

/// A variant's id and label, as the tables show it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantName {
    pub id: String,
    pub label: String,
    /// The registration method (`three-point`, `annealing`, ...).
    #[serde(default)]
    pub method: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleContext {
    pub id: String,
    pub title: String,
    pub ensemble_file: String,
    pub testbed: String,
    pub experiment: String,
    pub regpipe_version: String,
    pub fingerprint: String,
    pub members: u64,
    pub seeds: Seeds,
    pub grid: Vec<Vary>,
    pub confidence: f64,
    /// Experiment order.
    pub variants: Vec<VariantName>,
    pub table2_order: Vec<String>,
    pub conclusions: Vec<ConclusionInfo>,
    pub published: Option<Published>,
    /// The experiment's sweeps: id and sizes, as each member's record lists them.
    #[serde(default)]
    pub sweeps: Vec<SweepShape>,
    /// `[ensemble] tuned`: the published quantities the testbed was tuned to.
    #[serde(default)]
    pub tuned: Vec<String>,
    /// `[[ensemble.budget]]` sources in file order, and how many members carry them.
    #[serde(default)]
    pub budget: Vec<BudgetSource>,
    #[serde(default)]
    pub budget_members: u64,
    /// Whether the members have peg trials (Table III); without, its stars are not counted.
    #[serde(default = "peg_trials_by_default", skip_serializing_if = "Clone::clone")]
    pub peg_trials: bool,
    /// The experiment's `[[link]]`s, file order, as each member's record lists them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkShape>,
}

/// A link as the members' rows and the summary name it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkShape {
    pub id: String,
    pub method: String,
    pub from: String,
    pub to: String,
    pub from_robot: String,
    pub to_robot: String,
}

/// Contexts written before `peg_trials` was recorded all had peg trials.
fn peg_trials_by_default() -> bool {
    true
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepShape {
    pub id: String,
    pub method: String,
    pub sizes: Vec<usize>,
    /// Fits per size at most (the ensemble's cap).
    pub max_subsets: usize,
    /// The three-point ordering rules, in the members' order.
    #[serde(default)]
    pub rules: Vec<String>,
}

impl EnsembleContext {
    /// From the ensemble and one member's study (every member has the same variants,
    /// order and conclusions).
    pub fn new(ensemble: &Ensemble, study: &MemberStudy) -> EnsembleContext {
        EnsembleContext {
            id: ensemble.id.clone(),
            title: ensemble.title.clone(),
            // By name: shards started with differently spelled paths still merge.
            ensemble_file: ensemble.file.file_name().map_or_else(|| display_path(&ensemble.file), |n| n.to_string_lossy().into_owned()),
            testbed: ensemble.testbed_ref.clone(),
            experiment: ensemble.experiment_ref.clone(),
            regpipe_version: crate::pipeline::hash::VERSION.to_string(),
            fingerprint: ensemble.fingerprint.clone(),
            members: ensemble.members(),
            seeds: ensemble.seeds,
            grid: ensemble.grid.clone(),
            confidence: study.confidence,
            variants: study
                .variants
                .iter()
                .zip(&study.methods)
                .map(|(v, method)| VariantName { id: v.id.clone(), label: v.label.clone(), method: method.clone() })
                .collect(),
            table2_order: study.table2_order.clone(),
            conclusions: study
                .conclusions
                .iter()
                .map(|c| ConclusionInfo {
                    number: c.number,
                    claim: c.claim.to_string(),
                    rule: c.rule.clone(),
                    contrasts: c.primary.contrasts.iter().map(|r| [r.pair.a.clone(), r.pair.b.clone()]).collect(),
                })
                .collect(),
            published: ensemble.sources.published.as_deref().cloned(),
            sweeps: study
                .sweeps
                .iter()
                .map(|s| SweepShape {
                    id: s.id.clone(),
                    method: s.method.clone(),
                    sizes: s.sizes.iter().map(|z| z.size).collect(),
                    max_subsets: ensemble.sweep_max_subsets,
                    rules: s.order_effect.iter().flat_map(|o| o.rules.iter().map(|r| r.rule.clone())).collect(),
                })
                .collect(),
            tuned: ensemble.tuned.clone(),
            budget: ensemble.budget_sources(),
            budget_members: ensemble.budget_members,
            peg_trials: study.table3.is_some(),
            links: study
                .links
                .iter()
                .map(|(l, _)| LinkShape {
                    id: l.id.clone(),
                    method: l.method.as_str().to_string(),
                    from: l.from.variant.clone(),
                    to: l.to.variant.clone(),
                    from_robot: l.from.robot.clone(),
                    to_robot: l.to.robot.clone(),
                })
                .collect(),
        }
    }

    pub fn label<'a>(&'a self, variant: &'a str) -> &'a str {
        self.variants.iter().find(|v| v.id == variant).map_or(variant, |v| v.label.as_str())
    }

    /// The paper's star in `table` (`field` a members-table column) on the row labelled
    /// `label`; `None` without published numbers, for a row the paper does not have, and
    /// for the first row of Table II (tested against nothing). The first row of Table III
    /// counts as "no star".
    pub fn paper_star(&self, table: &str, field: &str, label: &str) -> Option<bool> {
        let p = self.published.as_ref()?;
        match (table, field) {
            ("table1", _) => p.table1.order.iter().position(|l| l == label).and_then(|i| p.table1.significant.get(i).copied()),
            ("table2", _) => {
                let i = p.table2.order.iter().position(|l| l == label).filter(|&i| i > 0)?;
                match field {
                    "ks_significant" => p.table2.ks_significant.get(i).copied(),
                    "variance_significant" => p.table2.variance_significant.get(i).copied(),
                    _ => p.table2.mean_significant.get(i).copied(),
                }
            }
            ("table3", _) => p.table3.order.iter().position(|l| l == label).and_then(|i| p.table3.ps_significant.get(i).map(|&s| i > 0 && s)),
            _ => None,
        }
    }

    /// The paper's Table II mean and Table III max error of the row labelled `label`.
    pub fn paper_errors(&self, label: &str) -> (Option<f64>, Option<f64>) {
        let Some(p) = &self.published else {
            return (None, None);
        };
        let mean = p.table2.order.iter().position(|l| l == label).and_then(|i| p.table2.mean_mm.get(i).copied());
        let max = p.table3.order.iter().position(|l| l == label).and_then(|i| p.table3.max_mm.get(i).copied());
        (mean, max)
    }
}
