//! One member: a testbed simulated afresh (its seed and varied parameters), its peg
//! outcomes from the capture model, then the experiment's study on that dataset in
//! memory through the very nodes `regpipe run` computes (registrations, evaluations,
//! Tables I-III, Section V) and the report's verdicts on the paper's Section VI. Beside
//! them, the truth the simulator knows: the same fits scored at the seatings the testbed
//! would report without seating noise, and each conclusion's rule applied to those errors
//! (`tables::conclusions::truth`). Nothing of the member is kept but one record of numbers
//! per variant.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::file::{Ensemble, MemberSpec, Sources};
use crate::data::Dataset;
use crate::data::model::{PegTrial, Seating};
use crate::experiment::{Plan, PlanOptions};
use crate::pipeline::dag::{Node, Order};
use crate::registration::ScoredSeating;
use crate::simulate::{Testbed, noise_free_seatings, peg_trials, set_parameter, simulate_seatings};
use crate::study::StudyError;
use crate::study::artifact::Artifact;
use crate::study::compute;
use crate::study::graph::{self, EvaluateInput, NodeInput, VariantLabel};
use crate::tables::conclusions::{Conclusion, Truth, Verdict};
use crate::tables::links::{Link, link_error};
use crate::tables::sweep::SweepSummary;
use crate::tables::{Section5, Table1, Table2, Table3};

/// One variant's numbers in one member: one row of `members.parquet`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantRecord {
    pub mean_mm: f64,
    pub variance_mm2: Option<f64>,
    pub max_mm: f64,
    pub r: Option<f64>,
    pub r_significant: bool,
    pub ks_significant: Option<bool>,
    pub variance_significant: Option<bool>,
    pub mean_significant: Option<bool>,
    pub successes: Option<u64>,
    pub ps: Option<f64>,
    pub ps_significant: Option<bool>,
    /// The same fit's mean and largest error at the scored seatings without seating noise
    /// (`None` in records written before truth was kept).
    #[serde(default)]
    pub true_mean_mm: Option<f64>,
    #[serde(default)]
    pub true_max_mm: Option<f64>,
}

/// What is kept of a member; variants in experiment order, verdicts in conclusion order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberRecord {
    pub member: u64,
    pub seed: u64,
    /// The varied parameters' values, in grid order.
    pub parameters: Vec<f64>,
    pub variants: Vec<VariantRecord>,
    pub verdicts: Vec<Judged>,
    /// Each sweep's median held-out mean per size and its knee, in file order.
    #[serde(default)]
    pub sweeps: Vec<SweepRecord>,
    /// Each conclusion's truth on the noise-free errors, in conclusion order (empty in
    /// records written before truth was kept).
    #[serde(default)]
    pub truths: Vec<Truth>,
    /// The error budget's runs, one per `[[ensemble.budget]]` source in file order; empty
    /// for the members beyond `budget_members` (and in records written before budgets).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub budget: Vec<BudgetRecord>,
    /// Each `[[link]]`'s figures, in file order (empty without links).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkRecord>,
}

/// One link's mean and largest inter-robot error at its common sites in one member: in
/// sample, with each site left out of every fit that used it, and the same link scored at
/// the touches both robots would report without seating noise (`None` where the figure
/// has no site).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkRecord {
    pub in_sample_mean_mm: Option<f64>,
    pub in_sample_max_mm: Option<f64>,
    pub loso_mean_mm: Option<f64>,
    pub true_mean_mm: Option<f64>,
    pub true_max_mm: Option<f64>,
}

/// One error source's two runs of a member: each variant's mean scored error (Table II's
/// mean), experiment order, with only that source on and with only it off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetRecord {
    pub alone: Vec<f64>,
    pub without: Vec<f64>,
}

/// What a member keeps of one sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// Per size of the sweep, in order; `None` where no subset could be fitted.
    pub medians: Vec<Option<f64>>,
    pub knee: Option<usize>,
    /// Three-point sweeps: each ordering rule's share of best orders, in the rules' order.
    #[serde(default)]
    pub rule_best_fractions: Vec<f64>,
}

/// A verdict on one of the paper's conclusions, as the report gives it (its primary
/// analysis).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Judged {
    Supported,
    Contradicted,
    Inconclusive,
    NotAssessable,
}

impl Judged {
    pub fn of(verdict: Verdict) -> Judged {
        match verdict {
            Verdict::Supported => Judged::Supported,
            Verdict::Contradicted => Judged::Contradicted,
            Verdict::Inconclusive => Judged::Inconclusive,
            Verdict::NotAssessable => Judged::NotAssessable,
        }
    }

    /// The members table's cell, as `tables/conclusions.json` spells the verdict.
    pub fn as_str(self) -> &'static str {
        match self {
            Judged::Supported => "supported",
            Judged::Contradicted => "contradicted",
            Judged::Inconclusive => "inconclusive",
            Judged::NotAssessable => "not-assessable",
        }
    }

    /// Every verdict, in the order the summary counts them.
    pub const ALL: [Judged; 4] = [Judged::Supported, Judged::Contradicted, Judged::Inconclusive, Judged::NotAssessable];
}

/// A member's whole study, before it is reduced to a record.
#[derive(Debug, Clone)]
pub struct MemberStudy {
    pub variants: Vec<VariantLabel>,
    /// Each variant's registration method, as the experiment file names it.
    pub methods: Vec<String>,
    pub table2_order: Vec<String>,
    pub confidence: f64,
    pub table1: Table1,
    pub table2: Table2,
    pub table3: Option<Table3>,
    pub section5: Option<Section5>,
    pub conclusions: Vec<Conclusion>,
    /// Each variant's largest scored error, experiment order.
    pub max_mm: Vec<f64>,
    /// The experiment's sweeps, capped at the ensemble's `sweep_max_subsets`.
    pub sweeps: Vec<SweepSummary>,
    /// Each variant's noise-free scored seatings (experiment order).
    pub noise_free: Vec<Vec<ScoredSeating>>,
    /// Each conclusion's truth on them, in conclusion order.
    pub truths: Vec<Truth>,
    /// Each link (file order) with its errors at the noise-free touches, common-site order.
    pub links: Vec<(Link, Vec<f64>)>,
}

// ---------------------------------------------------------------------------------------
// The simulator, behind one adapter: the member's dataset exactly as `regpipe simulate`
// would write it and the data layer read it back.

/// The dataset of one member, with the peg outcomes of the capture model, and the
/// registration and evaluation results that were computed on its seatings to place the
/// pegs (reused where the study's nodes have the same input).
pub struct MemberDataset {
    pub data: MemberData,
    pub fitted: Vec<Computed>,
    /// One seating per phase and site without seating noise, rounded as the dataset's
    /// are: where every rep there would be without it.
    pub noise_free: Vec<Seating>,
}

/// A member's data, or the experiment already resolved against it: when the pegs are
/// placed by the experiment's own fits, it is resolved once, before the trials exist,
/// and they are added to its dataset after.
pub enum MemberData {
    Dataset(Box<Dataset>),
    Resolved(Box<Plan>),
}

/// A node computed in memory: its id, its input and its result.
pub struct Computed {
    pub id: String,
    pub input: NodeInput,
    pub result: Artifact,
}

/// `testbed` with `seed` and `parameters`, simulated as `regpipe simulate` does, its peg
/// outcomes the capture model's own (never forced to the paper's counts).
pub fn simulate_member(testbed: &Testbed, sources: &Sources, seed: u64, parameters: &[(String, f64)]) -> Result<MemberDataset, StudyError> {
    let mut member = testbed.clone();
    member.seed = seed;
    for (name, value) in parameters {
        set_parameter(&mut member, name, *value)?;
    }
    if let Some(peg) = member.peg.as_mut() {
        peg.match_successes = None;
    }
    // Rounded exactly as the written files read back.
    let simulated = crate::simulate::as_written(&simulate_seatings(&member)?);
    let noise_free = crate::simulate::as_written(&noise_free_seatings(&member)?).seatings;
    let dir = PathBuf::from(format!("{} (simulated, seed {seed})", testbed.path.display()));
    let dataset = Dataset::in_memory(dir.clone(), simulated.sites, simulated.seatings, simulated.robots);
    let Some(peg_experiment) = &sources.peg else {
        return Ok(MemberDataset { data: MemberData::Dataset(Box::new(dataset)), fitted: Vec::new(), noise_free });
    };
    // The dataset to add the trials to when the plan placing the pegs is not the member's.
    let (mut plan, apart) = if Arc::ptr_eq(peg_experiment, &sources.experiment) {
        (sources.experiment.resolve(PlanOptions { dataset: Some(dataset), ..PlanOptions::default() })?, None)
    } else {
        (peg_experiment.resolve(PlanOptions { seatings_only: true, dataset: Some(dataset.clone()), ..PlanOptions::default() })?, Some(dataset))
    };
    let nodes = graph::fit_nodes(&plan);
    let results = compute_nodes(&nodes, Vec::new())?;
    let mut errors = Vec::new();
    let mut fitted = Vec::new();
    for (node, result) in nodes.into_iter().zip(results) {
        let Some(result) = result else { continue };
        if let Artifact::Errors(rows) = &result {
            errors.extend(crate::study::simulate::site_errors_of(rows, &plan.dataset.sites));
        }
        fitted.push(Computed { id: node.id, input: node.input, result });
    }
    let trials: Vec<PegTrial> = peg_trials(&member, &errors)?;
    // Line numbers as in the peg_trials.csv `regpipe simulate` writes (header on line 1).
    let with_trials = |dataset: &mut Dataset| {
        dataset.peg_trials = Some(trials.into_iter().enumerate().map(|(i, t)| (t, i + 2)).collect());
        dataset.peg_trials_file = Some(dir.join("peg_trials.csv"));
    };
    let data = match apart {
        None => {
            with_trials(&mut plan.dataset);
            sources.experiment.check_peg_trials(&plan)?;
            MemberData::Resolved(Box::new(plan))
        }
        Some(mut dataset) => {
            with_trials(&mut dataset);
            MemberData::Dataset(Box::new(dataset))
        }
    };
    Ok(MemberDataset { data, fitted, noise_free })
}

/// Each variant's mean scored error (experiment order) of member `spec` re-simulated with
/// `source` alone on (`alone`) or with it off, everything else as the member has it: the
/// same seed, so every other draw is the member's own. Only the fits and their scores are
/// computed (the mean a budget compares is Table II's mean, which reads nothing else).
pub fn budget_means(ensemble: &Ensemble, spec: &MemberSpec, source: &str, alone: bool) -> Result<Vec<f64>, StudyError> {
    let mut member = ensemble.testbed.clone();
    member.seed = spec.seed;
    for (name, value) in &spec.parameters {
        set_parameter(&mut member, name, *value)?;
    }
    if alone {
        crate::simulate::only_source(&mut member, source)?;
    } else {
        set_parameter(&mut member, source, 0.0)?;
    }
    let simulated = crate::simulate::as_written(&simulate_seatings(&member)?);
    let dir = PathBuf::from(format!("{} (simulated, seed {}, error budget)", ensemble.testbed.path.display(), spec.seed));
    let dataset = Dataset::in_memory(dir, simulated.sites, simulated.seatings, simulated.robots);
    let options = PlanOptions { seatings_only: true, dataset: Some(dataset), ..PlanOptions::default() };
    let plan = ensemble.sources.experiment.resolve(options)?;
    let nodes = graph::fit_nodes(&plan);
    let results = compute_nodes(&nodes, Vec::new())?;
    let missing = |id: String| StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "error budget".into(), dependency: id });
    plan.variants
        .iter()
        .map(|v| {
            let id = graph::evaluate_id(&v.id);
            let errors: Vec<f64> = match nodes.iter().position(|n| n.id == id).and_then(|i| results[i].as_ref()) {
                Some(Artifact::Errors(rows)) => rows.iter().map(|e| e.e_mm).collect(),
                _ => return Err(missing(id)),
            };
            crate::stats::descriptive::mean(&errors).ok_or_else(|| missing(id))
        })
        .collect()
}

// ---------------------------------------------------------------------------------------

/// Computes every node, level by level, in memory. A node's result is
/// taken from `known` when a node there has its id and an equal input and every one of its
/// dependencies was taken from there too: then it is the same computation. Only
/// registrations and evaluations are compared (the nodes both passes compute), so no key
/// needs hashing. Ids are unique, so each known result serves at most one node and is
/// moved, not copied.
fn compute_nodes(nodes: &[Node<NodeInput>], mut known: Vec<Computed>) -> Result<Vec<Option<Artifact>>, StudyError> {
    let order = Order::of(nodes)?;
    let mut results: Vec<Option<Artifact>> = vec![None; nodes.len()];
    let mut reused = vec![false; nodes.len()];
    for level in &order.levels {
        for &i in level {
            let node = &nodes[i];
            let same = |k: &Computed| {
                k.id == node.id
                    && match (&k.input, &node.input) {
                        (NodeInput::Register(a), NodeInput::Register(b)) => a == b,
                        (NodeInput::Evaluate(a), NodeInput::Evaluate(b)) => a == b,
                        _ => false,
                    }
            };
            let found = if order.deps[i].iter().all(|&j| reused[j]) { known.iter().position(same) } else { None };
            reused[i] = found.is_some();
            results[i] = Some(match found {
                Some(k) => known.swap_remove(k).result,
                None => {
                    let inputs: Vec<&Artifact> = order.deps[i].iter().filter_map(|&j| results[j].as_ref()).collect();
                    compute::compute(node, &inputs)?
                }
            });
        }
    }
    Ok(results)
}

/// The study of member `spec`: simulate, resolve the experiment against the dataset, and
/// compute every node but the report (and the paper check, the same for every member);
/// the verdicts come from the report model those results make.
pub fn study(ensemble: &Ensemble, spec: &MemberSpec) -> Result<MemberStudy, StudyError> {
    let simulated = simulate_member(&ensemble.testbed, &ensemble.sources, spec.seed, &spec.parameters)?;
    let mut plan = match simulated.data {
        MemberData::Resolved(plan) => *plan,
        MemberData::Dataset(dataset) => ensemble.sources.experiment.resolve(PlanOptions { dataset: Some(*dataset), ..PlanOptions::default() })?,
    };
    for sweep in &mut plan.sweeps {
        sweep.max_subsets = sweep.max_subsets.min(ensemble.sweep_max_subsets);
    }
    // What the member's row and verdicts read: the paper's tables and the verdicts, not
    // the report or its further evidence (bootstrap, refits), which no member column records.
    let mut nodes = graph::nodes(&plan, graph::Scope::Tables, ensemble.sources.published.as_deref())?;
    drop_unread(&mut nodes);
    for node in &mut nodes {
        match &mut node.input {
            // Each member samples its own subsets: the same sample for every testbed would
            // make one unlucky draw of a size look like a property of the size. (A member's
            // sweep has no row details: no rank correlation, so no site-block resample.)
            NodeInput::Sweep(sweep) => sweep.seed = spec.seed,
            // A member keeps the verdict words, which read the tests' p values: no interval
            // is shown, so none is resampled.
            NodeInput::Conclusions(conclusions) => conclusions.resamples = 0,
            // A member keeps each link's errors, not its sweep.
            NodeInput::Link(link) => link.sweep = None,
            _ => {}
        }
    }
    let results = compute_nodes(&nodes, simulated.fitted)?;
    let quiet = NoiseFree::of(&simulated.noise_free);
    let noise_free = noise_free_errors(&plan.variants, &nodes, &results, &quiet)?;
    let by_id = |id: &str| nodes.iter().position(|n| n.id == id).and_then(|i| results[i].as_ref());
    let missing = |id: &str| StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "ensemble member".into(), dependency: id.to_string() });
    let (Some(Artifact::Table1(table1)), Some(Artifact::Table2(table2))) = (by_id("table1"), by_id("table2")) else {
        return Err(missing("table1, table2"));
    };
    let table3 = match by_id("table3") {
        Some(Artifact::Table3(t)) => Some(t.clone()),
        _ => None,
    };
    let section5 = match by_id("section5") {
        Some(Artifact::Section5(s)) => Some(s.clone()),
        _ => None,
    };
    let Some(Artifact::Conclusions(conclusions)) = by_id(graph::CONCLUSIONS_ID) else {
        return Err(missing(graph::CONCLUSIONS_ID));
    };
    let Some(NodeInput::Conclusions(conclusions_input)) = nodes.iter().find(|n| n.id == graph::CONCLUSIONS_ID).map(|n| &n.input) else {
        return Err(missing(graph::CONCLUSIONS_ID));
    };
    let noise_free_rows: Vec<&[ScoredSeating]> = noise_free.iter().map(Vec::as_slice).collect();
    let truths = crate::tables::conclusions::truth::truths(conclusions_input, &noise_free_rows, &table2.rows);
    let mut links = Vec::with_capacity(plan.links.len());
    for l in &plan.links {
        let id = graph::link_id(&l.id);
        let (Some(Artifact::Link(link)), Some(NodeInput::Link(input))) = (by_id(&id), nodes.iter().find(|n| n.id == id).map(|n| &n.input)) else {
            return Err(missing(&id));
        };
        links.push(((**link).clone(), noise_free_link(input, link, &quiet)));
    }
    let mut max_mm = Vec::with_capacity(plan.variants.len());
    for v in &plan.variants {
        let Some(Artifact::Errors(errors)) = by_id(&graph::evaluate_id(&v.id)) else {
            return Err(missing(&graph::evaluate_id(&v.id)));
        };
        let max = errors.iter().map(|e| e.e_mm).fold(f64::NEG_INFINITY, f64::max);
        if !max.is_finite() || !table2.rows.iter().any(|r| r.variant == v.id) {
            return Err(missing(&graph::evaluate_id(&v.id)));
        }
        max_mm.push(max);
    }
    Ok(MemberStudy {
        variants: plan.variants.iter().map(|v| VariantLabel { id: v.id.clone(), label: v.label.clone() }).collect(),
        methods: plan.variants.iter().map(|v| v.method.name().to_string()).collect(),
        table2_order: plan.table2_order.clone(),
        confidence: plan.confidence,
        table1: table1.clone(),
        table2: table2.clone(),
        table3,
        section5,
        conclusions: conclusions.rows.clone(),
        max_mm,
        sweeps: results
            .iter()
            .filter_map(|r| match r {
                Some(Artifact::Sweep(s)) => Some(s.summary.clone()),
                _ => None,
            })
            .collect(),
        noise_free,
        truths,
        links,
    })
}

/// `link` scored at the touches its two robots would report without seating noise, at
/// each common site (the phase its scored touches are in), common-site order.
fn noise_free_link(input: &graph::LinkInput, link: &Link, noise_free: &NoiseFree) -> Vec<f64> {
    let h = link.h();
    let quiet = |end: &graph::LinkEndInput, site: &str| {
        let scored = end.scored.iter().find(|s| s.site == site)?;
        noise_free.at(scored).map(|q| q.position)
    };
    link.common_sites.iter().filter_map(|site| Some(link_error(&h, &quiet(&input.from, site)?, &quiet(&input.to, site)?))).collect()
}

/// Leaves out the capture model's Table III and Section V, which a member keeps no
/// number of, unless a node that stays reads them (the verdicts do for reconstructed peg
/// outcomes, which a member's are not).
fn drop_unread(nodes: &mut Vec<Node<NodeInput>>) {
    let unread = [graph::SECTION5_MODEL, graph::TABLE3_MODEL];
    for id in unread {
        if !nodes.iter().any(|n| n.deps.iter().any(|d| d == id)) {
            nodes.retain(|n| n.id != id);
        }
    }
}

/// A member's noise-free seatings by robot, phase and site: one each (the noise-free
/// testbed seats once a site).
struct NoiseFree<'a>(HashMap<(u16, &'a str, &'a str), &'a Seating>);

impl<'a> NoiseFree<'a> {
    fn of(noise_free: &'a [Seating]) -> Self {
        NoiseFree(noise_free.iter().map(|s| ((s.robot, s.phase.as_str(), s.site.as_str()), s)).collect())
    }

    /// The noise-free seating of `seating`'s robot, phase and site.
    fn at(&self, seating: &Seating) -> Option<&'a Seating> {
        self.0.get(&(seating.robot, seating.phase.as_str(), seating.site.as_str())).copied()
    }
}

/// Each variant's fitted registration (the study's own fit, not a new one) scored at the
/// noise-free seatings of its scored seatings, experiment order.
fn noise_free_errors(
    variants: &[crate::experiment::plan::VariantPlan],
    nodes: &[Node<NodeInput>],
    results: &[Option<Artifact>],
    seat: &NoiseFree,
) -> Result<Vec<Vec<ScoredSeating>>, StudyError> {
    let missing = |what: String| StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "ensemble member".into(), dependency: what });
    let node = |id: &str| nodes.iter().position(|n| n.id == id);
    variants
        .iter()
        .map(|v| {
            let (evaluate, register) = (graph::evaluate_id(&v.id), graph::register_id(&v.id));
            let Some(NodeInput::Evaluate(input)) = node(&evaluate).map(|i| &nodes[i].input) else {
                return Err(missing(evaluate));
            };
            let Some(fitted) = node(&register).and_then(|i| results[i].as_ref()) else {
                return Err(missing(register));
            };
            let scored = input
                .scored
                .iter()
                .map(|s| {
                    let quiet = seat.at(s).ok_or_else(|| missing(format!("noise-free seating {} {}", s.phase, s.site)))?;
                    Ok(Seating { position: quiet.position, orientation: quiet.orientation, ..s.clone() })
                })
                .collect::<Result<Vec<_>, StudyError>>()?;
            match crate::study::fit::score(&EvaluateInput { variant: v.id.clone(), sites: input.sites.clone(), scored }, fitted)? {
                Artifact::Errors(rows) => Ok(rows),
                _ => Err(missing(evaluate)),
            }
        })
        .collect()
}

impl MemberStudy {
    pub fn record(&self, spec: &MemberSpec) -> MemberRecord {
        let variants = self
            .variants
            .iter()
            .zip(&self.max_mm)
            .zip(&self.noise_free)
            .map(|((v, &max_mm), noise_free)| {
                let errors: Vec<f64> = noise_free.iter().map(|e| e.e_mm).collect();
                let t1 = self.table1.rows.iter().find(|r| r.variant == v.id);
                let t2 = self.table2.rows.iter().find(|r| r.variant == v.id);
                let t3 = self.table3.as_ref().and_then(|t| t.rows.iter().find(|r| r.variant == v.id));
                VariantRecord {
                    mean_mm: t2.map_or(0.0, |r| r.mean_mm),
                    variance_mm2: t2.and_then(|r| r.variance_mm2),
                    max_mm,
                    r: t1.and_then(|r| r.r),
                    r_significant: t1.is_some_and(|r| r.significant),
                    ks_significant: t2.and_then(|r| r.ks_significant),
                    variance_significant: t2.and_then(|r| r.variance_significant),
                    mean_significant: t2.and_then(|r| r.mean_significant),
                    successes: t3.map(|r| r.successes as u64),
                    ps: t3.map(|r| r.ps),
                    ps_significant: t3.and_then(|r| r.significant),
                    true_mean_mm: crate::stats::descriptive::mean(&errors),
                    true_max_mm: errors.iter().copied().reduce(f64::max),
                }
            })
            .collect();
        MemberRecord {
            member: spec.index,
            seed: spec.seed,
            parameters: spec.parameters.iter().map(|(_, v)| *v).collect(),
            variants,
            verdicts: self.conclusions.iter().map(|c| Judged::of(c.verdict)).collect(),
            sweeps: self
                .sweeps
                .iter()
                .map(|s| SweepRecord {
                    medians: s.sizes.iter().map(|z| z.median_mm).collect(),
                    knee: s.knee.as_ref().map(|k| k.size),
                    rule_best_fractions: s.order_effect.iter().flat_map(|o| o.rules.iter().map(|r| r.best_fraction)).collect(),
                })
                .collect(),
            truths: self.truths.clone(),
            budget: Vec::new(),
            links: self
                .links
                .iter()
                .map(|(link, truth)| LinkRecord {
                    in_sample_mean_mm: link.in_sample.as_ref().map(|e| e.mean_mm),
                    in_sample_max_mm: link.in_sample.as_ref().map(|e| e.max_mm),
                    loso_mean_mm: link.loso.as_ref().map(|e| e.mean_mm),
                    true_mean_mm: crate::stats::descriptive::mean(truth),
                    true_max_mm: truth.iter().copied().reduce(f64::max),
                })
                .collect(),
        }
    }
}
