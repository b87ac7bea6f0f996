//! The work of each study node: pure functions of the plan and the node's inputs.

use nalgebra::Matrix4;

use super::artifact::Artifact;
use super::graph::NodeKind;
use crate::data::model::Seating;
use crate::error::Error;
use crate::experiment::{MethodPlan, Plan, RotationMean as PlanRotationMean, VariantPlan};
use crate::pipeline::dag::Node;
use crate::random::Stream;
use crate::registration::restored::Restored;
use crate::registration::{
    Annealing, AnnealingParameters, Clustering, ClusteringParameters, Combinatorial, CombinatorialParameters, DEFAULT_MIN_ALTITUDE_MM,
    Fitted, LeastSquares, Registration, RegistrationError, RotationMean, ThreePoint, TrainingSeating, evaluate, mean_per_site,
};
use crate::tables::{self, PegCounts, VariantErrors};

pub fn compute(plan: &Plan, node: &Node<NodeKind>, inputs: &[&Artifact]) -> Result<Artifact, Error> {
    match &node.kind {
        NodeKind::Register(i) => register(plan, &plan.variants[*i], inputs.first().copied()),
        NodeKind::Evaluate(i) => evaluate_variant(plan, &plan.variants[*i], inputs),
        NodeKind::Table1 => Ok(Artifact::Table1(tables::table1(&variant_errors(plan, inputs), plan.confidence)?)),
        NodeKind::Table2 => Ok(Artifact::Table2(tables::table2(&variant_errors(plan, inputs), &plan.table2_order, plan.confidence)?)),
        NodeKind::Table3 => table3(plan, inputs),
        NodeKind::Section5 => match inputs {
            [Artifact::Table3(t3)] => Ok(Artifact::Section5(tables::section5(t3)?)),
            _ => Err(wrong_inputs(node)),
        },
        NodeKind::PaperCheck => {
            let path = plan.published.as_deref().ok_or_else(|| wrong_inputs(node))?;
            Ok(Artifact::PaperCheck(tables::paper_check(&tables::read_published(path)?)?))
        }
        NodeKind::Report => super::report::render(plan, inputs),
    }
}

fn wrong_inputs(node: &Node<NodeKind>) -> Error {
    Error::Pipeline(crate::pipeline::PipelineError::MissingInput { node: node.id.clone(), dependency: node.deps.join(", ") })
}

fn training(plan: &Plan, variant: &VariantPlan) -> Result<Vec<TrainingSeating>, RegistrationError> {
    let seatings: Vec<Seating> = plan.training_seatings(variant).cloned().collect();
    TrainingSeating::collect(&variant.sites, &plan.dataset.sites, &seatings)
}

/// Fits one variant. `base` is the fitted base of an annealing variant.
pub fn register(plan: &Plan, variant: &VariantPlan, base: Option<&Artifact>) -> Result<Artifact, Error> {
    let seatings = training(plan, variant)?;
    let stream = || Stream::for_node(plan.seed, &variant.id);
    let fitted = match &variant.method {
        MethodPlan::ThreePoint => ThreePoint::fit(&mean_per_site(&variant.sites, &seatings)?, DEFAULT_MIN_ALTITUDE_MM)?.describe(),
        MethodPlan::Combinatorial { min_altitude_mm, rotation_mean } => {
            let parameters = CombinatorialParameters {
                min_altitude_mm: *min_altitude_mm,
                rotation_mean: match rotation_mean {
                    PlanRotationMean::Elementwise => RotationMean::Elementwise,
                    PlanRotationMean::Chordal => RotationMean::Chordal,
                },
            };
            Combinatorial::fit(&mean_per_site(&variant.sites, &seatings)?, &parameters)?.describe()
        }
        MethodPlan::Clustering { clusters, restarts } => {
            let parameters = ClusteringParameters { restarts: *restarts as usize, ..ClusteringParameters::with_k(*clusters) };
            Clustering::fit(&mean_per_site(&variant.sites, &seatings)?, &parameters, &mut stream())?.describe()
        }
        MethodPlan::LeastSquares => LeastSquares::fit(&seatings)?.describe(),
        MethodPlan::Annealing { base: base_id, iterations, cooling_c, step_mm, step_rad } => {
            let Some(Artifact::Registration(base_fit)) = base else {
                return Err(Error::Pipeline(crate::pipeline::PipelineError::MissingInput {
                    node: super::graph::register_id(&variant.id),
                    dependency: super::graph::register_id(base_id),
                }));
            };
            let base_matrix = single_matrix(base_fit)?;
            let parameters = AnnealingParameters { iterations: *iterations as u64, cooling_c: *cooling_c, step_mm: *step_mm, step_rad: *step_rad };
            Annealing::fit(&base_matrix, &seatings, &parameters, &mut stream())?.describe()
        }
    };
    Ok(Artifact::Registration(Box::new(fitted.with_id(&variant.id))))
}

fn single_matrix(fitted: &Fitted) -> Result<Matrix4<f64>, Error> {
    Restored::new(fitted)?.matrix().ok_or_else(|| {
        Error::Registration(RegistrationError::InvalidParameter { name: "base", value: fitted.id.clone(), expected: "a variant with a single transform" })
    })
}

fn evaluate_variant(plan: &Plan, variant: &VariantPlan, inputs: &[&Artifact]) -> Result<Artifact, Error> {
    let [Artifact::Registration(fitted)] = inputs else {
        return Err(Error::Pipeline(crate::pipeline::PipelineError::MissingInput {
            node: super::graph::evaluate_id(&variant.id),
            dependency: super::graph::register_id(&variant.id),
        }));
    };
    let registration = Restored::new(fitted)?;
    let scored: Vec<Seating> = plan.scored_seatings().cloned().collect();
    let rows = evaluate(&variant.id, &registration, &plan.dataset.sites, &scored)?;
    Ok(Artifact::Errors(rows))
}

/// The per-variant errors of the `Errors` inputs, in experiment order.
fn variant_errors<'a>(plan: &'a Plan, inputs: &[&'a Artifact]) -> Vec<VariantErrors<'a>> {
    inputs
        .iter()
        .filter_map(|&a| match a {
            Artifact::Errors(rows) => Some(rows),
            _ => None,
        })
        .zip(&plan.variants)
        .map(|(rows, v)| VariantErrors::new(&v.id, &v.label, rows))
        .collect()
}

/// Success counts per variant, for the variants that have peg trials (experiment order).
pub fn peg_counts(plan: &Plan) -> Vec<PegCounts> {
    let Some(trials) = &plan.dataset.peg_trials else { return Vec::new() };
    plan.variants
        .iter()
        .filter_map(|v| {
            let of_variant: Vec<_> = trials.iter().filter(|(t, _)| t.variant == v.id).collect();
            (!of_variant.is_empty()).then(|| PegCounts {
                variant: v.id.clone(),
                trials: of_variant.len(),
                successes: of_variant.iter().filter(|(t, _)| t.success).count(),
            })
        })
        .collect()
}

fn table3(plan: &Plan, inputs: &[&Artifact]) -> Result<Artifact, Error> {
    let pegs = peg_counts(plan);
    let errors: Vec<VariantErrors> = variant_errors(plan, inputs).into_iter().filter(|v| pegs.iter().any(|p| p.variant == v.id)).collect();
    Ok(Artifact::Table3(tables::table3(&errors, &pegs, plan.confidence)?))
}
