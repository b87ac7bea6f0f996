//! The work of each study node: a pure function of the node's typed input and its
//! dependencies' results (never of the plan).

use super::artifact::Artifact;
use super::error::StudyError;
use super::fit::{register, score};
use super::graph::{AgreementInput, EvaluateInput, HeldoutInput, NodeInput, Outcomes, VariantLabel};
use crate::pipeline::dag::Node;
use crate::tables::advice::{AdviceEvidence, AdviceInput};
use crate::tables::agreement::ValidationTables;
use crate::tables::conclusions::{ConclusionsInput, Evidence, Section5Source};
use crate::tables::heldout::{self, VariantScores};
use crate::tables::{self, VariantErrors};
use crate::tables::{like_for_like, paired, uncertainty};

pub fn compute(node: &Node<NodeInput>, inputs: &[&Artifact]) -> Result<Artifact, StudyError> {
    match &node.input {
        NodeInput::Register(input) => register(input, inputs.first().copied()),
        NodeInput::Evaluate(input) => evaluate_variant(input, inputs),
        NodeInput::Table1(t) => Ok(Artifact::Table1(tables::table1(&variant_errors(&t.variants, inputs), t.confidence)?)),
        NodeInput::Table2(t) => Ok(Artifact::Table2(tables::table2(&variant_errors(&t.variants, inputs), &t.order, t.confidence)?)),
        NodeInput::Table3(t) => {
            let errors: Vec<VariantErrors> = variant_errors(&t.variants, inputs).into_iter().filter(|v| t.pegs.iter().any(|p| p.variant == v.id)).collect();
            // The capture model's table keeps the dataset table's rows, so its stars test the same contrasts.
            let order: Option<Vec<String>> = inputs.iter().find_map(|a| match a {
                Artifact::Table3(dataset) => Some(dataset.rows.iter().map(|r| r.variant.clone()).collect()),
                _ => None,
            });
            let table = tables::Table3 { inputs: t.inputs.clone(), ..tables::table3_in_order(&errors, &t.pegs, t.confidence, order.as_deref())? };
            Ok(match t.outcomes {
                Outcomes::Dataset => Artifact::Table3(table),
                Outcomes::Model => Artifact::Table3Model(table),
            })
        }
        NodeInput::Section5(s) => match inputs {
            [Artifact::Table3(t3)] => Ok(Artifact::Section5(tables::section5(t3)?.with_power(s.paper_r, s.confidence)?)),
            [Artifact::Table3Model(t3)] => Ok(Artifact::Section5Model(tables::section5(t3)?.with_power(s.paper_r, s.confidence)?)),
            _ => Err(wrong_inputs(node)),
        },
        NodeInput::Agreement(a) => agreement(a, inputs).ok_or_else(|| wrong_inputs(node)),
        NodeInput::Uncertainty(u) => {
            Ok(Artifact::Uncertainty(uncertainty::uncertainty(&variant_errors(&u.variants, inputs), u.resamples, u.seed, u.confidence)?))
        }
        NodeInput::Paired(t) => Ok(Artifact::Paired(paired::paired(&variant_errors(&t.variants, inputs), &t.order, t.confidence)?)),
        NodeInput::Loso(input) => super::loso::loso(input),
        NodeInput::Heldout(h) => heldout(h, inputs).ok_or_else(|| wrong_inputs(node)),
        NodeInput::LikeForLike(l) => {
            let scores = variant_scores(&l.heldout, inputs).ok_or_else(|| wrong_inputs(node))?;
            Ok(Artifact::LikeForLike(like_for_like::like_for_like(&scores, l.resamples, l.seed, l.confidence, l.min_effect_mm)?))
        }
        NodeInput::PaperCheck(input) => Ok(Artifact::PaperCheck(tables::paper_check(&input.published)?)),
        NodeInput::Report(input) => super::report::render(input, inputs),
        NodeInput::Sweep(input) => Ok(Artifact::Sweep(Box::new(tables::sweep::sweep(input)?))),
        NodeInput::Orientation(input) => {
            let fitted: Vec<&crate::registration::Fitted> = inputs
                .iter()
                .filter_map(|a| match a {
                    Artifact::Registration(f) => Some(f.as_ref()),
                    _ => None,
                })
                .collect();
            Ok(Artifact::Orientation(crate::registration::orientation::flipped_fits(input, &fitted)))
        }
        NodeInput::Conclusions(input) => Ok(Artifact::Conclusions(conclusions(input, inputs))),
        NodeInput::Advice(input) => Ok(Artifact::Advice(Box::new(advice(input, inputs)))),
        NodeInput::Eq8Readings(input) => Ok(Artifact::Eq8Readings(crate::tables::eq8_readings::eq8_readings(input))),
        NodeInput::Link(input) => super::links::link(input, inputs),
        NodeInput::Links(input) => {
            let links = inputs
                .iter()
                .filter_map(|a| match a {
                    Artifact::Link(l) => Some(l.as_ref().clone()),
                    _ => None,
                })
                .collect();
            Ok(Artifact::Links(Box::new(crate::tables::links::link_table(links, input.confidence)?)))
        }
        NodeInput::Tre(input) => Ok(Artifact::Tre(crate::tables::tre::tre_table(input, &scored_seatings(inputs))?)),
    }
}

/// The scored seatings of every `Errors` input, in dependency order (experiment order).
fn scored_seatings<'a>(inputs: &[&'a Artifact]) -> Vec<&'a [crate::registration::ScoredSeating]> {
    inputs
        .iter()
        .filter_map(|a| match a {
            Artifact::Errors(rows) => Some(rows.as_slice()),
            _ => None,
        })
        .collect()
}

fn wrong_inputs(node: &Node<NodeInput>) -> StudyError {
    StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: node.id.clone(), dependency: node.deps.join(", ") })
}

fn evaluate_variant(input: &EvaluateInput, inputs: &[&Artifact]) -> Result<Artifact, StudyError> {
    match inputs {
        [fitted] => score(input, fitted),
        _ => Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput {
            node: super::graph::evaluate_id(&input.variant),
            dependency: super::graph::register_id(&input.variant),
        })),
    }
}

/// The verdicts, from whichever of their dependencies the scope built.
fn conclusions(input: &ConclusionsInput, inputs: &[&Artifact]) -> crate::tables::conclusions::Conclusions {
    let errors = scored_seatings(inputs);
    let evidence = Evidence {
        errors: &errors,
        table2: inputs.iter().find_map(|a| if let Artifact::Table2(t) = a { Some(t.rows.as_slice()) } else { None }).unwrap_or_default(),
        like_for_like: inputs.iter().find_map(|a| if let Artifact::LikeForLike(l) = a { Some(l) } else { None }),
        section5: inputs.iter().find_map(|a| match (a, input.section5_source) {
            (Artifact::Section5(s), Section5Source::Section5) | (Artifact::Section5Model(s), Section5Source::Section5Model) => Some(s),
            _ => None,
        }),
        all_pairs: &all_pairs_kernels(inputs),
    };
    crate::tables::conclusions::judge(input, evidence)
}

/// Each clustering fit's kernels that ran their pairs over all training sites: (variant,
/// falling back, kernels).
fn all_pairs_kernels(inputs: &[&Artifact]) -> Vec<(String, usize, usize)> {
    inputs
        .iter()
        .filter_map(|a| match a {
            Artifact::Registration(f) => match &f.kind {
                crate::registration::FittedKind::Clustering { kernels, .. } => {
                    Some((f.id.clone(), kernels.iter().filter(|k| k.pairs_from_all_sites).count(), kernels.len()))
                }
                _ => None,
            },
            _ => None,
        })
        .collect()
}

/// What to use and what the ratios say, from the like-for-like, TRE and orientation results.
fn advice(input: &AdviceInput, inputs: &[&Artifact]) -> crate::tables::advice::Advice {
    let flipped: Vec<String> = inputs
        .iter()
        .find_map(|a| if let Artifact::Orientation(found) = a { Some(found.iter().map(|f| f.variant.clone()).collect()) } else { None })
        .unwrap_or_default();
    let heldout = HeldoutInput {
        variants: input.variants.iter().map(|v| VariantLabel { id: v.id.clone(), label: v.label.clone() }).collect(),
        training_sites: input.variants.iter().map(|v| v.training_sites.clone()).collect(),
    };
    let scores = variant_scores(&heldout, inputs).unwrap_or_default();
    let evidence = AdviceEvidence {
        scores: &scores,
        like_for_like: inputs.iter().find_map(|a| if let Artifact::LikeForLike(l) = a { Some(l) } else { None }),
        tre: inputs.iter().find_map(|a| if let Artifact::Tre(t) = a { Some(t) } else { None }),
        flipped: &flipped,
    };
    crate::tables::advice::advice(input, evidence)
}

/// The run's tables against the paper; `None` when a table is missing.
fn agreement(input: &AgreementInput, inputs: &[&Artifact]) -> Option<Artifact> {
    let find = |f: fn(&Artifact) -> bool| inputs.iter().copied().find(|a| f(a));
    let Some(Artifact::Table1(t1)) = find(|a| matches!(a, Artifact::Table1(_))) else { return None };
    let Some(Artifact::Table2(t2)) = find(|a| matches!(a, Artifact::Table2(_))) else { return None };
    let model = match (find(|a| matches!(a, Artifact::Table3Model(_))), find(|a| matches!(a, Artifact::Section5Model(_)))) {
        (Some(Artifact::Table3Model(t)), Some(Artifact::Section5Model(s))) => Some((t, s)),
        _ => None,
    };
    let validation = match (find(|a| matches!(a, Artifact::Table3(_))), find(|a| matches!(a, Artifact::Section5(_)))) {
        (Some(Artifact::Table3(table3)), Some(Artifact::Section5(section5))) => {
            Some(ValidationTables { table3, section5, reconstructed: input.reconstructed, model })
        }
        _ => None,
    };
    Some(Artifact::Agreement(tables::agreement::agreement(&input.published, t1, t2, validation.as_ref())))
}

/// In-sample, held-out-site and leave-one-site-out scores per variant.
fn heldout(input: &HeldoutInput, inputs: &[&Artifact]) -> Option<Artifact> {
    Some(Artifact::Heldout(heldout::heldout(&variant_scores(input, inputs)?)))
}

/// Each variant's scores and refit scores, from the evaluations and the
/// leave-one-site-out nodes; `None` when one is missing.
fn variant_scores<'a>(input: &'a HeldoutInput, inputs: &[&'a Artifact]) -> Option<Vec<VariantScores<'a>>> {
    let errors: Vec<&Vec<crate::registration::ScoredSeating>> = inputs
        .iter()
        .filter_map(|&a| match a {
            Artifact::Errors(rows) => Some(rows),
            _ => None,
        })
        .collect();
    let loso: Vec<&super::artifact::LosoScores> = inputs
        .iter()
        .filter_map(|&a| match a {
            Artifact::Loso(l) => Some(l),
            _ => None,
        })
        .collect();
    if errors.len() != input.variants.len() || loso.len() != input.variants.len() {
        return None;
    }
    let scores: Vec<VariantScores> = input
        .variants
        .iter()
        .zip(&input.training_sites)
        .zip(errors.iter().zip(&loso))
        .map(|((v, training), (rows, l))| VariantScores {
            id: &v.id,
            label: &v.label,
            training_sites: training,
            scored: rows.iter().map(|r| (r.site.as_str(), r.rep, r.e_mm)).collect(),
            loso: match &l.scores {
                Ok(refits) => Ok(refits.iter().map(|r| (r.site.as_str(), r.rep, r.e_mm)).collect()),
                Err(reason) => Err(reason.as_str()),
            },
        })
        .collect();
    Some(scores)
}

/// The per-variant errors of the `Errors` inputs, in experiment order.
fn variant_errors<'a>(variants: &'a [VariantLabel], inputs: &[&'a Artifact]) -> Vec<VariantErrors<'a>> {
    inputs
        .iter()
        .filter_map(|&a| match a {
            Artifact::Errors(rows) => Some(rows),
            _ => None,
        })
        .zip(variants)
        .map(|(rows, v)| VariantErrors::new(&v.id, &v.label, rows))
        .collect()
}
