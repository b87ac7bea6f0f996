//! A hand-made, plausible report model shaped like the paper's study: 16 sites, seven
//! variants, all three tables and the paper's numbers beside them. Built only for the
//! report's tests (`write_example_report` writes it out to look at without running the
//! pipeline).

use super::model::*;
use crate::random::Stream;
use crate::registration::fixture::TASE2018_LAYOUT;
use crate::registration::{Method, ScoredSeating};
use crate::stats::{KsMethod, TTestKind};
use crate::tables::advice::{Advice, AdviceEvidence, AdviceInput, AdviceVariant, advice};
use crate::tables::conclusions::{ConclusionVariant, Conclusions, ConclusionsInput, Evidence, Section5Source, judge};
use crate::tables::heldout::VariantScores;
use crate::tables::{Published, Section5, Table1Row, Table2Row, Table3Row};

/// (id, label, method, base, training sites, error at the origin, error growth per metre, noise sd)
type VariantSketch = (&'static str, &'static str, Method, Option<&'static str>, &'static [&'static str], f64, f64, f64);

const VARIANTS: [VariantSketch; 7] = [
    ("small-3pt", "Small 3-point", Method::ThreePoint, None, &["S01", "S02", "S05"], 0.35, 1.25, 0.20),
    ("large-3pt", "Large 3-point", Method::ThreePoint, None, &["S01", "S04", "S13"], 0.35, 0.62, 0.22),
    ("large-5pt", "Large 5-point", Method::Combinatorial, None, &["S01", "S04", "S13", "S16", "S10"], 0.36, 0.05, 0.17),
    ("sa-small-3pt", "SA Small 3-point", Method::Annealing, Some("small-3pt"), &["S01", "S02", "S05"], 0.30, 0.55, 0.22),
    ("sa-large-3pt", "SA Large 3-point", Method::Annealing, Some("large-3pt"), &["S01", "S04", "S13"], 0.25, 0.32, 0.16),
    ("sa-large-5pt", "SA Large 5-point", Method::Annealing, Some("large-5pt"), &["S01", "S04", "S13", "S16", "S10"], 0.45, -0.04, 0.14),
    ("clustering", "Clustering", Method::Clustering, None, &["S01", "S04", "S13", "S16"], 0.30, 0.22, 0.17),
];

const REPS: u32 = 5;

impl ReportModel {
    /// A complete model with plausible numbers (the tables carry values near the paper's,
    /// not statistics recomputed from the example errors).
    pub fn example() -> ReportModel {
        let sites: Vec<SiteInfo> = TASE2018_LAYOUT.iter().map(|&(id, x, y)| SiteInfo { id: id.to_string(), position_n: [x, y, 0.0] }).collect();
        let published = example_published();
        let model = ReportModel {
            experiment: ExperimentInfo {
                id: "example".to_string(),
                title: "Registration strategies on a simulated UR5 testbed".to_string(),
                seed: 2018,
                confidence: 0.95,
                experiment_file: "experiments/example.toml".to_string(),
                regpipe_version: "0.1.0".to_string(),
            },
            dataset: DatasetInfo {
                source: "simulated".to_string(),
                description: "Seatings simulated by the testbed simulator on the paper's 16-site layout.".to_string(),
                notes: vec!["Peg-in-hole outcomes are reconstructed: success counts equal those the paper's PS implies.".to_string()],
                generator: Some(GeneratorInfo {
                    command: "regpipe simulate testbeds/tase2018.toml --out raw-data/tase2018".to_string(),
                    input: "testbeds/tase2018.toml".to_string(),
                    seed: 2018,
                }),
                peg_trials_source: Some("reconstructed".to_string()),
                site_count: sites.len(),
                seating_count: sites.len() * 2 * REPS as usize,
                training_seating_count: sites.len() * REPS as usize,
                scored_seating_count: sites.len() * REPS as usize,
                trial_count: 1120,
                excluded: Vec::new(),
                setup: Some("UR5 (nominal DH), conical stylus in a 3-D printed collimator, 25 mm hole pitch.".to_string()),
            },
            errors: example_errors(&sites),
            variants: VARIANTS.iter().map(example_variant).collect(),
            sites,
            table1: example_table1(),
            table2: example_table2(),
            table3: Some(example_table3()),
            section5: Some(Section5 {
                r_max_error: Some(-0.79),
                p_max_error: Some(0.034),
                r_mean_error: Some(-0.72),
                p_mean_error: Some(0.068),
                n: 7,
                reason: None,
                power_at_paper_r: Some(0.72),
                // Max and mean error of the example's Table III correlate closely.
                dependent_correlations: crate::stats::meng_rosenthal_rubin(0.79, 0.72, 0.9, 7)
                    .ok()
                    .flatten()
                    .map(|d| crate::tables::section5::DependentCorrelationsTest { test: "meng-rosenthal-rubin".into(), r_max_mean: 0.9, z: d.z, p: d.p }),
            }),
            published: Some(published.clone()),
            paper_check: Some(crate::tables::paper_check(&published).unwrap()),
            table3_inputs: Vec::new(),
            table3_model: None,
            section5_model: None,
            agreement: None,
            uncertainty: None,
            paired: None,
            heldout: None,
            like_for_like: None,
            tre: None,
            residual_fields: Vec::new(),
            sweeps: Vec::new(),
            flipped: Vec::new(),
            ensemble: None,
            conclusions: Conclusions {
                confidence: 0.95,
                min_effect_mm: EXAMPLE_MIN_EFFECT_MM,
                resamples: EXAMPLE_RESAMPLES,
                seed: 2018,
                rows: Vec::new(),
                table2_adjacent: Vec::new(),
            },
            advice: None,
            eq8_readings: None,
            links: None,
        };
        model.judged()
    }

    /// This model with its verdicts judged afresh from its own numbers, as the
    /// `conclusions` node would judge them.
    pub fn judged(self) -> ReportModel {
        let conclusions = judge_model(&self, &conclusions_input(&self));
        let advice = Some(advise_model(&self));
        ReportModel { conclusions, advice, ..self }
    }
}

/// The example's verdict settings (`[uncertainty] resamples`, `[statistics] min_effect_mm`).
pub const EXAMPLE_RESAMPLES: usize = 500;
pub const EXAMPLE_MIN_EFFECT_MM: f64 = 0.05;

/// The `conclusions` node's input for a model's variants and sites.
pub fn conclusions_input(model: &ReportModel) -> ConclusionsInput {
    ConclusionsInput {
        confidence: model.experiment.confidence,
        resamples: model.conclusions.resamples,
        seed: model.experiment.seed,
        min_effect_mm: model.conclusions.min_effect_mm,
        variants: model
            .variants
            .iter()
            .map(|v| ConclusionVariant {
                id: v.id.clone(),
                label: v.label.clone(),
                method: v.method,
                base: v.base.clone(),
                training_sites: v.training_sites.clone(),
                training_n: v.training_sites.iter().filter_map(|id| model.sites.iter().find(|s| &s.id == id)).map(|s| s.position_n).collect(),
            })
            .collect(),
        section5_source: if model.table3_inputs.is_empty() { Section5Source::Section5 } else { Section5Source::Section5Model },
        paper_r: model.published.as_ref().map(|p| [p.section5.r_max_error, p.section5.r_mean_error]),
    }
}

/// The advice on a model's own numbers, as the `advice` node gives it.
pub fn advise_model(model: &ReportModel) -> Advice {
    let mut scored_sites: Vec<&str> = model.errors.iter().map(|e| e.site.as_str()).collect();
    scored_sites.sort_unstable();
    scored_sites.dedup();
    let input = AdviceInput {
        confidence: model.experiment.confidence,
        measured: model.dataset.source == "measured",
        experiment_file: model.experiment.experiment_file.clone(),
        scored_sites: scored_sites.len(),
        scored_n: scored_sites.iter().filter_map(|id| model.sites.iter().find(|s| s.id == *id)).map(|s| s.position_n).collect(),
        outliers: Vec::new(),
        outlier_mad: crate::experiment::DEFAULT_OUTLIER_MAD,
        variants: model
            .variants
            .iter()
            .map(|v| AdviceVariant {
                id: v.id.clone(),
                label: v.label.clone(),
                method: v.method,
                base: v.base.clone(),
                training_sites: v.training_sites.clone(),
                robot: None,
            })
            .collect(),
        budget: None,
    };
    let flipped: Vec<String> = model.flipped.iter().flat_map(|g| g.variants.iter().cloned()).collect();
    // The example has no refits: its held-out touches are those where a variant did not train.
    let scores: Vec<VariantScores> = model
        .variants
        .iter()
        .map(|v| VariantScores {
            id: &v.id,
            label: &v.label,
            training_sites: &v.training_sites,
            scored: model.errors.iter().filter(|e| e.variant == v.id).map(|e| (e.site.as_str(), e.rep, e.e_mm)).collect(),
            loso: Err("the example has no refits"),
        })
        .collect();
    advice(&input, AdviceEvidence { like_for_like: model.like_for_like.as_ref(), tre: model.tre.as_ref(), flipped: &flipped, scores: &scores })
}

/// The verdicts on a model's own numbers, as the `conclusions` node judges them.
pub fn judge_model(model: &ReportModel, input: &ConclusionsInput) -> Conclusions {
    let errors = [model.errors.as_slice()];
    let section5 = match input.section5_source {
        Section5Source::Section5 => model.section5.as_ref(),
        Section5Source::Section5Model => model.section5_model.as_ref(),
    };
    judge(input, Evidence { errors: &errors, table2: &model.table2, like_for_like: model.like_for_like.as_ref(), section5, all_pairs: &[] })
}

impl ReportModel {
    /// The example with like-for-like comparisons computed from its errors: three-point
    /// fits and their annealings cannot refit; the others' refits score their training
    /// sites 20 % worse.
    pub fn example_with_like_for_like() -> ReportModel {
        ReportModel::example().with_like_for_like()
    }

    /// This model with its like-for-like table computed from its errors and training
    /// sites, as `example_with_like_for_like` does.
    pub fn with_like_for_like(self) -> ReportModel {
        let mut model = self;
        let scores: Vec<crate::tables::heldout::VariantScores> = model
            .variants
            .iter()
            .map(|v| {
                let scored: Vec<(&str, u32, f64)> = model.errors.iter().filter(|e| e.variant == v.id).map(|e| (e.site.as_str(), e.rep, e.e_mm)).collect();
                let refits = scored.iter().filter(|s| v.training_sites.iter().any(|t| t == s.0)).map(|&(site, rep, e)| (site, rep, 1.2 * e)).collect();
                let three_point = matches!(v.method, Method::ThreePoint) || v.training_sites.len() == 3;
                crate::tables::heldout::VariantScores {
                    id: &v.id,
                    label: &v.label,
                    training_sites: &v.training_sites,
                    scored,
                    loso: if three_point { Err("a three-point fit needs all three of its sites") } else { Ok(refits) },
                }
            })
            .collect();
        let table =
            crate::tables::like_for_like::like_for_like(&scores, EXAMPLE_RESAMPLES, model.experiment.seed, model.experiment.confidence, EXAMPLE_MIN_EFFECT_MM)
                .ok();
        model.like_for_like = table;
        model.judged()
    }
}

fn example_variant(sketch: &VariantSketch) -> VariantInfo {
    let &(id, label, method, base, training, ..) = sketch;
    let angle: f64 = 0.004 * (id.len() as f64);
    let (s, c) = angle.sin_cos();
    let translation = [790.0 + angle, -120.0 - angle, 5.0];
    let matrix = [[c, -s, 0.0, translation[0]], [s, c, 0.0, translation[1]], [0.0, 0.0, 1.0, translation[2]], [0.0, 0.0, 0.0, 1.0]];
    let clustering = method == Method::Clustering;
    let clusters = if clustering {
        vec![
            ClusterKernel { center_n: [0.0, 262.5, 0.0], members: vec!["S01".into(), "S13".into()], matrix },
            ClusterKernel { center_n: [750.0, 262.5, 0.0], members: vec!["S04".into(), "S16".into()], matrix },
        ]
    } else {
        Vec::new()
    };
    let notes = match method {
        Method::Combinatorial => {
            vec!["10 triples, 0 skipped as collinear (min altitude 10 mm)".to_string(), "orthogonality defect of the element-wise mean: 2.1e-7".to_string()]
        }
        Method::Annealing => {
            vec!["cost E: initial 0.412 mm², final 0.097 mm²".to_string(), "distance from the least-squares fit: 0.018 mm, 0.04 mrad".to_string()]
        }
        _ => Vec::new(),
    };
    VariantInfo {
        id: id.to_string(),
        label: label.to_string(),
        method,
        base: base.map(str::to_string),
        training_sites: training.iter().map(|s| s.to_string()).collect(),
        clusters,
        matrix: (!clustering).then_some(matrix),
        translation_mm: (!clustering).then_some(translation),
        rpy_rad: (!clustering).then_some([0.0, 0.0, angle]),
        from_least_squares_mm: (method == Method::Annealing).then_some(0.018),
        notes,
    }
}

fn example_errors(sites: &[SiteInfo]) -> Vec<ScoredSeating> {
    VARIANTS
        .iter()
        .flat_map(|&(id, _, _, _, _, offset, growth_per_m, sd)| {
            let mut noise = Stream::for_node(2018, id);
            sites
                .iter()
                .flat_map(|site| (1..=REPS).map(move |rep| (site, rep)))
                .map(move |(site, rep)| {
                    let [x, y, z] = site.position_n;
                    let distance = (x * x + y * y + z * z).sqrt();
                    let e = (offset + growth_per_m * distance / 1000.0 + noise.gaussian(0.0, sd)).abs();
                    ScoredSeating {
                        variant: id.into(),
                        site: site.id.as_str().into(),
                        rep,
                        phase: "verification".into(),
                        e_mm: e,
                        distance_mm: distance,
                        mapped_mm: [x + e, y, z],
                        truth_mm: site.position_n,
                    }
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

fn example_table1() -> Vec<Table1Row> {
    let values = [(0.861, 1e-12), (0.672, 1e-9), (0.122, 0.281), (0.561, 1e-7), (0.498, 2e-6), (-0.094, 0.407), (0.331, 0.0027)];
    VARIANTS
        .iter()
        .zip(values)
        .map(|(v, (r, p))| Table1Row { variant: v.0.to_string(), label: v.1.to_string(), n: 80, r: Some(r), p: Some(p), significant: p < 0.05, reason: None })
        .collect()
}

fn example_table2() -> Vec<Table2Row> {
    // (id, label, mean, variance, ks D, ks p, levene W, levene p, t, t p)
    let rows = [
        ("small-3pt", "Small 3-point", 1.012, 0.197, None, None, None, None, None, None),
        ("large-3pt", "Large 3-point", 0.703, 0.109, Some(0.375), Some(2.1e-5), Some(9.8), Some(0.0021), Some(5.01), Some(1.6e-6)),
        ("sa-small-3pt", "SA Small 3-point", 0.601, 0.091, Some(0.175), Some(0.172), Some(0.61), Some(0.437), Some(2.03), Some(0.044)),
        ("sa-large-3pt", "SA Large 3-point", 0.431, 0.049, Some(0.35), Some(1.0e-4), Some(7.4), Some(0.0072), Some(4.12), Some(6.4e-5)),
        ("clustering", "Clustering", 0.414, 0.036, Some(0.088), Some(0.921), Some(1.3), Some(0.256), Some(0.51), Some(0.611)),
        ("large-5pt", "Large 5-point", 0.386, 0.030, Some(0.188), Some(0.117), Some(0.42), Some(0.518), Some(0.93), Some(0.354)),
        ("sa-large-5pt", "SA Large 5-point", 0.419, 0.020, Some(0.35), Some(9.1e-5), Some(4.9), Some(0.028), Some(-1.35), Some(0.18)),
    ];
    rows.iter()
        .map(|&(id, label, mean, variance, ks_d, ks_p, w, w_p, t, t_p)| {
            let variance_significant = w_p.map(|p| p < 0.05);
            Table2Row {
                variant: id.to_string(),
                label: label.to_string(),
                n: 80,
                mean_mm: mean,
                variance_mm2: Some(variance),
                ks_statistic: ks_d,
                ks_p,
                ks_significant: ks_p.map(|p| p < 0.05),
                ks_method: ks_p.map(|_| KsMethod::Exact),
                levene_statistic: w,
                levene_p: w_p,
                variance_significant,
                t_test: t.map(|_| if variance_significant == Some(true) { TTestKind::Welch } else { TTestKind::Student }),
                t_statistic: t,
                t_p,
                t_df: t.map(|_| 158.0),
                mean_significant: t_p.map(|p| p < 0.05),
                reason: None,
            }
        })
        .collect()
}

fn example_table3() -> Vec<Table3Row> {
    let rows = [
        ("large-3pt", "Large 3-point", 79, 0.703, 1.52, 0.42726, "0.428", None, false),
        ("small-3pt", "Small 3-point", 105, 1.012, 1.94, 0.58931, "0.590", Some(3.1e-4), true),
        ("sa-large-3pt", "SA Large 3-point", 139, 0.431, 0.97, 0.81636, "0.817", Some(1.2e-6), true),
        ("sa-small-3pt", "SA Small 3-point", 149, 0.601, 1.25, 0.88854, "0.889", Some(0.021), true),
        ("large-5pt", "Large 5-point", 150, 0.386, 0.86, 0.89609, "0.897", Some(0.999), false),
        ("clustering", "Clustering", 160, 0.414, 0.82, 0.98145, "0.982", Some(0.0016), true),
        ("sa-large-5pt", "SA Large 5-point", 160, 0.419, 0.77, 0.98145, "0.982", Some(1.0), false),
    ];
    rows.iter()
        .map(|&(id, label, successes, mean, max, ps, display, conover_p, significant)| Table3Row {
            variant: id.to_string(),
            label: label.to_string(),
            trials: 160,
            successes,
            success_fraction: successes as f64 / 160.0,
            mean_mm: mean,
            max_mm: max,
            ps,
            ps_display: display.to_string(),
            conover_statistic: conover_p.map(|_| 0.1),
            conover_p,
            significant: conover_p.map(|_| significant),
        })
        .collect()
}

/// The paper's numbers, as the experiments give them.
fn example_published() -> Published {
    crate::tables::parse_published(include_str!("../../paper/published.toml"), "paper/published.toml").unwrap()
}
