//! The study as pipeline nodes: one registration and one evaluation per variant (an
//! annealing variant's registration depends on its base's), each table, the paper
//! check and the report. Each node carries the one typed value it computes from (built
//! here from the plan, never read from the plan later), so its cache key covers what it
//! reads by construction: editing one seating recomputes only what depends on it, and
//! editing the description recomputes the report.

use std::sync::Arc;

use serde::Serialize;

use super::error::StudyError;
use super::paths::display_path;
use crate::data::model::{Provenance, Seating, Site, Source};
use crate::experiment::{LinkMethod, LinkPlan, LinkSweepPlan, MethodPlan, Plan, SweepPlan, VariantPlan};
use crate::pipeline::dag::{Dag, Node};
use crate::registration::orientation::BoardUp;
use crate::tables::{self, PegCounts, Published};

pub use crate::registration::orientation::{OrientationInput, OrientationVariant};
pub use crate::tables::advice::{AdviceInput, AdviceVariant};
pub use crate::tables::conclusions::{ConclusionVariant, ConclusionsInput, Section5Source};
pub use crate::tables::sweep::SweepInput;
pub use crate::tables::tre::{TreInput, TreVariantInput};

/// What each node computes from, besides its dependencies' results.
#[derive(Debug, Clone, Serialize)]
pub enum NodeInput {
    Register(RegisterInput),
    Evaluate(EvaluateInput),
    Table1(Table1Input),
    Table2(Table2Input),
    Table3(Table3Input),
    Section5(Section5Input),
    PaperCheck(Box<PaperCheckInput>),
    Report(Box<ReportInput>),
    Agreement(Box<AgreementInput>),
    Uncertainty(UncertaintyInput),
    Paired(Table2Input),
    Loso(Box<LosoInput>),
    Heldout(HeldoutInput),
    /// Held-out scores of every pair of variants on their common sites (`tables/like_for_like.json`).
    LikeForLike(LikeForLikeInput),
    /// Predicted versus observed error and the rigid-body check (`tables/tre.json`).
    Tre(TreInput),
    /// One `[[sweep]]` (`tables/sweep-<id>.json|csv|parquet`).
    Sweep(Box<SweepInput>),
    /// Which fits have the breadboard upside down (the report's warning box).
    Orientation(OrientationInput),
    /// The verdicts on the paper's conclusions (`tables/conclusions.json`).
    Conclusions(ConclusionsInput),
    /// What to use and what the error ratios say (`tables/advice.json`).
    Advice(AdviceInput),
    /// Which reading of eq. (8) the two ensembles favour (`tables/eq8_readings.json`).
    Eq8Readings(Box<crate::tables::eq8_readings::Eq8ReadingsInput>),
    /// One `[[link]]` (its two registrations are the dependencies).
    Link(Box<LinkInput>),
    /// Every link's table (`tables/links.json|csv`).
    Links(LinksInput),
}

/// The links' table reads every link, in file order, at the experiment's confidence.
#[derive(Debug, Clone, Serialize)]
pub struct LinksInput {
    pub confidence: f64,
}

/// A variant's id and label, as the tables show it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariantLabel {
    pub id: String,
    pub label: String,
}

/// One variant's fit: its method and options, its training sites and their seatings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegisterInput {
    pub variant: String,
    pub method: MethodPlan,
    /// Training sites in listed order, with their N positions.
    pub sites: Vec<Site>,
    /// The training seatings at those sites (registration selection).
    pub training: Vec<Seating>,
    /// The experiment seed, for the methods that draw random numbers (their stream is
    /// derived from it and the variant id).
    pub seed: Option<u64>,
}

impl RegisterInput {
    pub fn site_ids(&self) -> Vec<String> {
        self.sites.iter().map(|s| s.id.clone()).collect()
    }
}

/// One variant's scoring: every site and the scored seatings (evaluation selection).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluateInput {
    pub variant: String,
    pub sites: Vec<Site>,
    pub scored: Vec<Seating>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Table1Input {
    pub confidence: f64,
    /// Experiment order, matching the evaluation dependencies.
    pub variants: Vec<VariantLabel>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Table2Input {
    pub confidence: f64,
    pub variants: Vec<VariantLabel>,
    pub order: Vec<String>,
}

/// Which outcome of a peg trial a table counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcomes {
    /// The dataset's `success` column.
    Dataset,
    /// The capture model's own outcome (`model_success`), beside reconstructed ones.
    Model,
}

#[derive(Debug, Clone, Serialize)]
pub struct Table3Input {
    pub confidence: f64,
    pub variants: Vec<VariantLabel>,
    pub outcomes: Outcomes,
    /// Success counts of the variants that have peg trials, experiment order.
    pub pegs: Vec<PegCounts>,
    /// The Table III fields that come from the paper rather than from the run.
    pub inputs: Vec<String>,
}

/// Section V reads its Table III, and the paper's r for the power of its test.
#[derive(Debug, Clone, Serialize)]
pub struct Section5Input {
    pub confidence: f64,
    pub paper_r: Option<f64>,
}

/// This run against the paper: the run's tables are the dependencies.
#[derive(Debug, Clone, Serialize)]
pub struct AgreementInput {
    pub published: Published,
    /// The dataset's peg outcomes were reconstructed from the paper's counts.
    pub reconstructed: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct UncertaintyInput {
    pub confidence: f64,
    pub resamples: usize,
    pub seed: u64,
    pub variants: Vec<VariantLabel>,
}

/// What a variant's leave-one-site-out node computes from.
#[derive(Debug, Clone, Serialize)]
pub struct LosoInput {
    pub register: RegisterInput,
    /// The base's registration input, for an annealing variant.
    pub base: Option<RegisterInput>,
    pub evaluate: EvaluateInput,
}

/// Each variant's training sites, for the held-out table (the evaluations and the
/// leave-one-site-out refits are the dependencies, in this order).
#[derive(Debug, Clone, Serialize)]
pub struct HeldoutInput {
    pub variants: Vec<VariantLabel>,
    pub training_sites: Vec<Vec<String>>,
}

/// The like-for-like comparisons read what the held-out table reads (same dependencies),
/// plus the bootstrap's settings.
#[derive(Debug, Clone, Serialize)]
pub struct LikeForLikeInput {
    pub heldout: HeldoutInput,
    pub confidence: f64,
    pub resamples: usize,
    pub seed: u64,
    pub min_effect_mm: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct PaperCheckInput {
    pub published: Published,
}

/// Everything the report shows that does not come from another node.
#[derive(Debug, Clone, Serialize)]
pub struct ReportInput {
    pub id: String,
    pub title: String,
    pub description: Option<String>,
    pub seed: u64,
    pub confidence: f64,
    /// The experiment file as the report names it (`display_path`).
    pub experiment_file: String,
    pub provenance: Option<Provenance>,
    pub sites: Vec<Site>,
    pub seating_count: usize,
    pub training_seating_count: usize,
    pub scored_seating_count: usize,
    pub trial_count: usize,
    /// `[data] exclude`: the seatings left out, in file order.
    pub excluded: Vec<crate::experiment::plan::ExcludedSeating>,
    pub variants: Vec<VariantPlan>,
    pub published: Option<Published>,
    /// `[report] ensemble`, its summary read here: the report reads no file.
    pub ensemble: Option<crate::report::model::EnsembleInfo>,
}

/// What one end of a link reads: its variant's fit (and base), the robot's scored touches,
/// and every touch of the robot (for its FLE).
#[derive(Debug, Clone, Serialize)]
pub struct LinkEndInput {
    pub label: String,
    pub robot: String,
    pub register: RegisterInput,
    pub base: Option<RegisterInput>,
    /// The robot's seatings in the evaluation selection.
    pub scored: Vec<Seating>,
    /// Every seating of the robot in the registration selection (FLE from repeats, or
    /// from the residuals of a fit to all of them).
    pub robot_training: Vec<Seating>,
    pub orientation: OrientationVariant,
}

/// The input of a link's node; its dependencies are the two ends' registrations.
#[derive(Debug, Clone, Serialize)]
pub struct LinkInput {
    pub id: String,
    pub method: LinkMethod,
    /// Shared by every link of the same variant (serialized as the end itself).
    pub from: Arc<LinkEndInput>,
    pub to: Arc<LinkEndInput>,
    pub sites: Vec<Site>,
    pub board_up: BoardUp,
    /// The link's sweep and the experiment's seed, which draws its samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<(LinkSweepPlan, u64)>,
}

pub fn register_id(variant: &str) -> String {
    format!("register/{variant}")
}

pub fn evaluate_id(variant: &str) -> String {
    format!("evaluate/{variant}")
}

pub fn link_id(link: &str) -> String {
    format!("link/{link}")
}

pub const LINKS_ID: &str = "links";

/// What the end of a link at variant `id` reads.
fn link_end(plan: &Plan, id: &str) -> Option<LinkEndInput> {
    let v = plan.variant(id)?;
    let robot = plan.robot_of(v);
    let robot_training = plan.registration.of_robot(robot);
    Some(LinkEndInput {
        label: v.label.clone(),
        robot: plan.dataset.robot_name(robot.unwrap_or(0)).to_string(),
        register: register_input(plan, v),
        base: v.method.base().and_then(|b| plan.variant(b)).map(|b| register_input(plan, b)),
        scored: plan.scored_seatings_of(v).cloned().collect(),
        robot_training: plan.dataset.seatings.iter().filter(|s| robot_training.selects(s)).cloned().collect(),
        orientation: orientation_variant(plan, v),
    })
}

/// The input of `link`'s node.
pub fn link_input(plan: &Plan, link: &LinkPlan) -> Option<LinkInput> {
    let end = |id: &str| link_end(plan, id).map(Arc::new);
    Some(linked(plan, link, end(&link.from)?, end(&link.to)?))
}

fn linked(plan: &Plan, link: &LinkPlan, from: Arc<LinkEndInput>, to: Arc<LinkEndInput>) -> LinkInput {
    LinkInput {
        id: link.id.clone(),
        method: link.method,
        from,
        to,
        sites: plan.dataset.sites.clone(),
        board_up: plan.board_up,
        sweep: link.sweep.clone().map(|s| (s, plan.seed)),
    }
}

/// Each link's node; an end that several links share is built once.
fn each_link(plan: &Plan, nodes: &mut Vec<Node<NodeInput>>) {
    let mut ends: Vec<(&str, Option<Arc<LinkEndInput>>)> = Vec::new();
    for link in &plan.links {
        for id in [&link.from, &link.to] {
            if !ends.iter().any(|(v, _)| v == id) {
                ends.push((id, link_end(plan, id).map(Arc::new)));
            }
        }
    }
    let end = |id: &str| ends.iter().find(|(v, _)| *v == id).and_then(|(_, end)| end.clone());
    for link in &plan.links {
        let (Some(from), Some(to)) = (end(&link.from), end(&link.to)) else { continue };
        nodes.push(Node {
            id: link_id(&link.id),
            input: NodeInput::Link(Box::new(linked(plan, link, from, to))),
            deps: vec![register_id(&link.from), register_id(&link.to)],
        });
    }
}

/// Each link's node, then the links' table.
fn link_nodes(plan: &Plan, nodes: &mut Vec<Node<NodeInput>>, report_deps: &mut Vec<String>) {
    if plan.links.is_empty() {
        return;
    }
    each_link(plan, nodes);
    nodes.push(Node {
        id: LINKS_ID.into(),
        input: NodeInput::Links(LinksInput { confidence: plan.confidence }),
        deps: plan.links.iter().map(|l| link_id(&l.id)).collect(),
    });
    report_deps.push(LINKS_ID.into());
}

pub fn loso_id(variant: &str) -> String {
    format!("loso/{variant}")
}

pub fn sweep_id(sweep: &str) -> String {
    format!("sweep/{sweep}")
}

/// The input of a sweep's node: its pool, every site, and its own selections' seatings.
pub fn sweep_input(plan: &Plan, sweep: &SweepPlan) -> SweepInput {
    let seatings = &plan.dataset.seatings;
    SweepInput {
        id: sweep.id.clone(),
        method: sweep.method,
        pool: sweep.pool.iter().filter_map(|id| plan.dataset.site(id).cloned()).collect(),
        sites: plan.dataset.sites.clone(),
        training: seatings.iter().filter(|s| sweep.training.selects(s) && sweep.pool.iter().any(|id| *id == s.site)).cloned().collect(),
        scored: seatings.iter().filter(|s| sweep.evaluation.selects(s)).cloned().collect(),
        sizes: sweep.sizes.clone(),
        max_subsets: sweep.max_subsets,
        seed: plan.seed,
        fle_sq_mm2: match sweep.training.robot {
            None => crate::registration::tre::pooled_fle_of_seatings(seatings),
            Some(robot) => crate::registration::tre::pooled_fle_of_seatings(&robot_seatings(plan, robot)),
        }
        .map(|f| f.fle_sq_mm2),
        row_details: true,
        resamples: plan.bootstrap_resamples,
        confidence: plan.confidence,
    }
}

/// One robot's seatings.
fn robot_seatings(plan: &Plan, robot: u16) -> Vec<Seating> {
    plan.dataset.seatings.iter().filter(|s| s.robot == robot).cloned().collect()
}

pub const TABLE3_MODEL: &str = "table3-model";
pub const LIKE_FOR_LIKE_ID: &str = "like-for-like";
pub const SECTION5_MODEL: &str = "section5-model";
pub const CONCLUSIONS_ID: &str = "conclusions";
pub const ADVICE_ID: &str = "advice";
pub const EQ8_READINGS_ID: &str = "eq8-readings";

/// The input of `variant`'s registration node.
pub fn register_input(plan: &Plan, variant: &VariantPlan) -> RegisterInput {
    let sites = variant.sites.iter().filter_map(|id| plan.dataset.site(id).cloned()).collect();
    let seeded = matches!(variant.method, MethodPlan::Annealing { .. } | MethodPlan::Clustering(_));
    RegisterInput {
        variant: variant.id.clone(),
        method: variant.method.clone(),
        sites,
        training: plan.training_seatings(variant).cloned().collect(),
        seed: seeded.then_some(plan.seed),
    }
}

fn evaluate_input(plan: &Plan, variant: &VariantPlan) -> EvaluateInput {
    EvaluateInput { variant: variant.id.clone(), sites: plan.dataset.sites.clone(), scored: plan.scored_seatings_of(variant).cloned().collect() }
}

fn labels(plan: &Plan) -> Vec<VariantLabel> {
    plan.variants.iter().map(|v| VariantLabel { id: v.id.clone(), label: v.label.clone() }).collect()
}

pub fn build(plan: &Plan) -> Result<Dag<NodeInput>, StudyError> {
    let published = plan.published.as_deref().map(tables::read_published).transpose()?;
    Ok(Dag::new(nodes(plan, Scope::Study, published.as_ref())?)?)
}

/// Which of the study's nodes `nodes` builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// All of them: what `regpipe run` computes.
    Study,
    /// The registrations, evaluations, Tables I-III, Section V, the sweeps, the links and
    /// the verdicts: what an ensemble member records. The report and its further evidence
    /// (paper check, agreement, bootstrap, paired tests, held-out refits, TRE, advice) are
    /// left out, and the verdicts' dependencies name only what is built.
    Tables,
}

/// Each variant's registration and evaluation nodes, the first nodes of the study.
pub fn fit_nodes(plan: &Plan) -> Vec<Node<NodeInput>> {
    let mut nodes = Vec::new();
    for v in &plan.variants {
        let deps = v.method.base().map(register_id).into_iter().collect();
        nodes.push(Node { id: register_id(&v.id), input: NodeInput::Register(register_input(plan, v)), deps });
        nodes.push(Node { id: evaluate_id(&v.id), input: NodeInput::Evaluate(evaluate_input(plan, v)), deps: vec![register_id(&v.id)] });
    }
    nodes
}

/// The study's nodes in `scope`, in declaration order, before they are keyed;
/// `published` is the paper's numbers the plan names (`plan.published`), read by the caller
/// (an ensemble reads them once for all its members).
pub fn nodes(plan: &Plan, scope: Scope, published: Option<&Published>) -> Result<Vec<Node<NodeInput>>, StudyError> {
    let mut nodes = fit_nodes(plan);
    let all_evaluations: Vec<String> = plan.variants.iter().map(|v| evaluate_id(&v.id)).collect();
    nodes.push(Node {
        id: "table1".into(),
        input: NodeInput::Table1(Table1Input { confidence: plan.confidence, variants: labels(plan) }),
        deps: all_evaluations.clone(),
    });
    nodes.push(Node {
        id: "table2".into(),
        input: NodeInput::Table2(Table2Input { confidence: plan.confidence, variants: labels(plan), order: plan.table2_order.clone() }),
        deps: all_evaluations.clone(),
    });
    let mut report_deps: Vec<String> = plan.variants.iter().flat_map(|v| [register_id(&v.id), evaluate_id(&v.id)]).collect();
    report_deps.extend(["table1".to_string(), "table2".to_string()]);
    let paper_r = published.map(|p| p.section5.r_max_error);
    let paper_r_pair = published.map(|p| [p.section5.r_max_error, p.section5.r_mean_error]);
    let reconstructed =
        plan.dataset.provenance.as_ref().is_some_and(|p| p.source == Source::Reconstructed || p.peg_trials_source == Some(Source::Reconstructed));
    let mut validation_deps = Vec::new();
    if plan.dataset.peg_trials.is_some() {
        let with_model = plan.dataset.peg_trials.iter().flatten().all(|(t, _)| t.model_success.is_some());
        let tables = [(Outcomes::Dataset, "table3", "section5"), (Outcomes::Model, TABLE3_MODEL, SECTION5_MODEL)];
        for (outcomes, table3, section5) in tables.into_iter().take(if with_model { 2 } else { 1 }) {
            let inputs = if reconstructed && outcomes == Outcomes::Dataset { RECONSTRUCTED_FIELDS.map(String::from).to_vec() } else { Vec::new() };
            nodes.push(Node {
                id: table3.into(),
                input: NodeInput::Table3(Table3Input {
                    confidence: plan.confidence,
                    variants: labels(plan),
                    outcomes,
                    pegs: peg_counts(plan, outcomes),
                    inputs,
                }),
                // The model's table takes the dataset table's row order.
                deps: if outcomes == Outcomes::Model { [all_evaluations.as_slice(), &["table3".to_string()]].concat() } else { all_evaluations.clone() },
            });
            nodes.push(Node {
                id: section5.into(),
                input: NodeInput::Section5(Section5Input { confidence: plan.confidence, paper_r }),
                deps: vec![table3.into()],
            });
            validation_deps.extend([table3.to_string(), section5.to_string()]);
        }
        report_deps.extend(validation_deps.iter().cloned());
    }
    for sweep in &plan.sweeps {
        // A member keeps the sweep's summary, not its rows.
        let input = SweepInput { row_details: scope == Scope::Study, ..sweep_input(plan, sweep) };
        nodes.push(Node { id: sweep_id(&sweep.id), input: NodeInput::Sweep(Box::new(input)), deps: Vec::new() });
        report_deps.push(sweep_id(&sweep.id));
    }
    let section5_source = if reconstructed && plan.dataset.peg_trials.is_some() { Section5Source::Section5Model } else { Section5Source::Section5 };
    let mut conclusions_deps = [all_evaluations.as_slice(), &["table2".to_string()]].concat();
    // Conclusion 2 says when a clustering fit's kernels fall back to all training pairs.
    conclusions_deps.extend(plan.variants.iter().filter(|v| v.method.method() == crate::registration::Method::Clustering).map(|v| register_id(&v.id)));
    let section5_node = match section5_source {
        Section5Source::Section5 => "section5",
        Section5Source::Section5Model => SECTION5_MODEL,
    };
    conclusions_deps.extend(validation_deps.iter().filter(|id| *id == section5_node).cloned());
    if scope == Scope::Study {
        evidence_nodes(plan, published, reconstructed, validation_deps, &mut nodes, &mut report_deps);
        // Reads every fit: a mirrored site file flips them all.
        let deps = plan.variants.iter().map(|v| register_id(&v.id)).collect();
        nodes.push(Node { id: ORIENTATION_ID.into(), input: NodeInput::Orientation(orientation_input(plan)), deps });
        report_deps.push(ORIENTATION_ID.into());
        conclusions_deps.push(LIKE_FOR_LIKE_ID.into());
        nodes.push(Node {
            id: ADVICE_ID.into(),
            // The ensemble's error budget is part of the advice's input, so of its key.
            input: NodeInput::Advice(AdviceInput {
                budget: super::report_ensemble::ensemble_info(plan)?.and_then(|e| e.summary).and_then(|s| s.budget),
                ..advice_input(plan)
            }),
            deps: [
                all_evaluations.clone(),
                plan.variants.iter().map(|v| loso_id(&v.id)).collect(),
                vec![LIKE_FOR_LIKE_ID.into(), TRE_ID.into(), ORIENTATION_ID.into()],
            ]
            .concat(),
        });
        report_deps.push(ADVICE_ID.into());
        link_nodes(plan, &mut nodes, &mut report_deps);
    } else {
        // A member keeps each link's figures, not the links' comparisons.
        each_link(plan, &mut nodes);
    }
    nodes.push(Node {
        id: CONCLUSIONS_ID.into(),
        input: NodeInput::Conclusions(conclusions_input(plan, section5_source, paper_r_pair)),
        deps: conclusions_deps,
    });
    if scope == Scope::Tables {
        return Ok(nodes);
    }
    report_deps.push(CONCLUSIONS_ID.into());
    let ensemble = super::report_ensemble::ensemble_info(plan)?;
    if let Some(input) = super::report_ensemble::eq8_input(plan, published, ensemble.as_ref())? {
        nodes.push(Node { id: EQ8_READINGS_ID.into(), input: NodeInput::Eq8Readings(Box::new(input)), deps: Vec::new() });
        report_deps.push(EQ8_READINGS_ID.into());
    }
    let report = ReportInput {
        id: plan.id.clone(),
        title: plan.title.clone(),
        description: plan.description.clone(),
        seed: plan.seed,
        confidence: plan.confidence,
        experiment_file: display_path(&plan.file),
        provenance: plan.dataset.provenance.clone(),
        sites: plan.dataset.sites.clone(),
        seating_count: plan.dataset.seatings.len(),
        training_seating_count: plan.dataset.seatings.iter().filter(|s| plan.registration.selects(s)).count(),
        scored_seating_count: plan.scored_seatings().count(),
        trial_count: plan.dataset.peg_trials.as_ref().map_or(0, Vec::len),
        excluded: plan.excluded.clone(),
        variants: plan.variants.clone(),
        published: published.cloned(),
        ensemble,
    };
    nodes.push(Node { id: "report".into(), input: NodeInput::Report(Box::new(report)), deps: report_deps });
    Ok(nodes)
}

/// The report's further evidence: the paper check and agreement (with a published file),
/// the bootstrap, the paired tests, the leave-one-site-out refits and the TRE node.
fn evidence_nodes(
    plan: &Plan,
    published: Option<&Published>,
    reconstructed: bool,
    validation_deps: Vec<String>,
    nodes: &mut Vec<Node<NodeInput>>,
    report_deps: &mut Vec<String>,
) {
    let all_evaluations: Vec<String> = plan.variants.iter().map(|v| evaluate_id(&v.id)).collect();
    if let Some(published) = published {
        nodes.push(Node {
            id: "paper-check".into(),
            input: NodeInput::PaperCheck(Box::new(PaperCheckInput { published: published.clone() })),
            deps: Vec::new(),
        });
        let mut deps = vec!["table1".to_string(), "table2".to_string()];
        deps.extend(validation_deps);
        nodes.push(Node {
            id: "agreement".into(),
            input: NodeInput::Agreement(Box::new(AgreementInput { published: published.clone(), reconstructed })),
            deps,
        });
        report_deps.extend(["paper-check".to_string(), "agreement".to_string()]);
    }
    nodes.push(Node {
        id: "uncertainty".into(),
        input: NodeInput::Uncertainty(UncertaintyInput {
            confidence: plan.confidence,
            resamples: plan.bootstrap_resamples,
            seed: plan.seed,
            variants: labels(plan),
        }),
        deps: all_evaluations.clone(),
    });
    nodes.push(Node {
        id: "paired".into(),
        input: NodeInput::Paired(Table2Input { confidence: plan.confidence, variants: labels(plan), order: plan.table2_order.clone() }),
        deps: all_evaluations.clone(),
    });
    let mut heldout_deps = all_evaluations.clone();
    for v in &plan.variants {
        let base = v.method.base().and_then(|b| plan.variants.iter().find(|p| p.id == b)).map(|b| register_input(plan, b));
        let evaluate = evaluate_input(plan, v);
        nodes.push(Node {
            id: loso_id(&v.id),
            input: NodeInput::Loso(Box::new(LosoInput { register: register_input(plan, v), base, evaluate })),
            deps: Vec::new(),
        });
        heldout_deps.push(loso_id(&v.id));
    }
    let heldout = HeldoutInput { variants: labels(plan), training_sites: plan.variants.iter().map(|v| v.sites.clone()).collect() };
    nodes.push(Node { id: "heldout".into(), input: NodeInput::Heldout(heldout.clone()), deps: heldout_deps.clone() });
    report_deps.extend(["uncertainty".to_string(), "paired".to_string(), "heldout".to_string()]);
    nodes.push(Node {
        id: LIKE_FOR_LIKE_ID.into(),
        input: NodeInput::LikeForLike(LikeForLikeInput {
            heldout,
            confidence: plan.confidence,
            resamples: plan.bootstrap_resamples,
            seed: plan.seed,
            min_effect_mm: plan.min_effect_mm,
        }),
        deps: heldout_deps,
    });
    report_deps.push(LIKE_FOR_LIKE_ID.into());
    nodes.push(Node { id: TRE_ID.into(), input: NodeInput::Tre(tre_input(plan)), deps: tre_deps(plan) });
    report_deps.push(TRE_ID.into());
}

/// The input of the `conclusions` node: the verdicts' settings and the variants as the
/// rules find them.
pub fn conclusions_input(plan: &Plan, section5_source: Section5Source, paper_r: Option<[f64; 2]>) -> ConclusionsInput {
    ConclusionsInput {
        confidence: plan.confidence,
        resamples: plan.bootstrap_resamples,
        seed: plan.seed,
        min_effect_mm: plan.min_effect_mm,
        variants: plan
            .variants
            .iter()
            .map(|v| ConclusionVariant {
                id: v.id.clone(),
                label: v.label.clone(),
                method: v.method.method(),
                base: v.method.base().map(str::to_string),
                training_sites: v.sites.clone(),
                training_n: v.sites.iter().filter_map(|id| plan.dataset.site(id)).map(|s| [s.position.x, s.position.y, s.position.z]).collect(),
            })
            .collect(),
        section5_source,
        paper_r,
    }
}

/// The input of the `advice` node.
pub fn advice_input(plan: &Plan) -> AdviceInput {
    let mut scored_sites: Vec<&str> = plan.scored_seatings().map(|s| s.site.as_str()).collect();
    scored_sites.sort_unstable();
    scored_sites.dedup();
    AdviceInput {
        confidence: plan.confidence,
        measured: plan.dataset.provenance.as_ref().is_some_and(|p| p.source == Source::Measured),
        experiment_file: display_path(&plan.file),
        scored_sites: scored_sites.len(),
        scored_n: scored_sites.iter().filter_map(|id| plan.dataset.site(id)).map(|s| [s.position.x, s.position.y, s.position.z]).collect(),
        outliers: plan.outliers(),
        outlier_mad: plan.outlier_mad,
        variants: plan
            .variants
            .iter()
            .map(|v| AdviceVariant {
                id: v.id.clone(),
                label: v.label.clone(),
                method: v.method.method(),
                base: v.method.base().map(str::to_string),
                training_sites: v.sites.clone(),
                robot: v.robot.clone(),
            })
            .collect(),
        budget: None,
    }
}

/// The node that judges whether a fit has the breadboard upside down.
pub const ORIENTATION_ID: &str = "orientation";

/// The input of the `orientation` node; `check` and `export` judge from the same values.
pub fn orientation_input(plan: &Plan) -> OrientationInput {
    OrientationInput { board_up: plan.board_up, variants: plan.variants.iter().map(|v| orientation_variant(plan, v)).collect() }
}

/// What the orientation check reads of `variant`: its training sites in N and the TCP
/// orientations its training seatings log.
pub fn orientation_variant(plan: &Plan, variant: &VariantPlan) -> OrientationVariant {
    OrientationVariant {
        variant: variant.id.clone(),
        training_n: variant.sites.iter().filter_map(|id| plan.dataset.site(id)).map(|s| [s.position.x, s.position.y, s.position.z]).collect(),
        stylus_euler: plan.training_seatings(variant).filter_map(|s| s.orientation).map(|o| [o.x, o.y, o.z]).collect(),
    }
}

/// The Table III fields that reconstructed peg outcomes take from the paper.
pub const RECONSTRUCTED_FIELDS: [&str; 5] = ["successes", "ps", "ps_display", "conover_p", "significant"];
/// The predicted-versus-observed node.
pub const TRE_ID: &str = "tre";

/// The input of the `tre` node: every site, every seating, each variant's training.
pub fn tre_input(plan: &Plan) -> TreInput {
    TreInput {
        sites: plan.dataset.sites.clone(),
        seatings: plan.dataset.seatings.clone(),
        variants: plan
            .variants
            .iter()
            .map(|v| TreVariantInput {
                id: v.id.clone(),
                label: v.label.clone(),
                method: v.method.method(),
                single_transform: v.method.single_transform(),
                training_sites: v.sites.clone(),
                training: plan.training_seatings(v).cloned().collect(),
            })
            .collect(),
    }
}

/// The `tre` node reads the errors of the variants with one transform.
fn tre_deps(plan: &Plan) -> Vec<String> {
    plan.variants.iter().filter(|v| v.method.single_transform()).map(|v| evaluate_id(&v.id)).collect()
}

/// Success counts per variant, for the variants that have peg trials (experiment order).
pub fn peg_counts(plan: &Plan, outcomes: Outcomes) -> Vec<PegCounts> {
    let Some(trials) = &plan.dataset.peg_trials else { return Vec::new() };
    plan.variants
        .iter()
        .filter_map(|v| {
            let of_variant: Vec<_> = trials.iter().filter(|(t, _)| t.variant == v.id).collect();
            (!of_variant.is_empty()).then(|| PegCounts {
                variant: v.id.clone(),
                trials: of_variant.len(),
                successes: of_variant
                    .iter()
                    .filter(|(t, _)| match outcomes {
                        Outcomes::Dataset => t.success,
                        Outcomes::Model => t.model_success == Some(true),
                    })
                    .count(),
            })
        })
        .collect()
}
