//! The work of each study node: a pure function of the node's typed input and its
//! dependencies' results (never of the plan).

use nalgebra::Matrix4;

use super::artifact::Artifact;
use super::graph::{EvaluateInput, NodeInput, RegisterInput, VariantLabel};
use crate::error::Error;
use crate::experiment::MethodPlan;
use crate::pipeline::dag::Node;
use crate::random::Stream;
use crate::registration::corrected::Corrected;
use crate::registration::restored::Restored;
use crate::registration::{
    Annealing, Clustering, Combinatorial, DEFAULT_MIN_ALTITUDE_MM, Fitted, LeastSquares, Registration, RegistrationError, ThreePoint,
    TrainingSeating, evaluate, mean_per_site,
};
use crate::tables::{self, VariantErrors};

pub fn compute(node: &Node<NodeInput>, inputs: &[&Artifact]) -> Result<Artifact, Error> {
    match &node.input {
        NodeInput::Register(input) => register(input, inputs.first().copied()),
        NodeInput::Evaluate(input) => evaluate_variant(input, inputs),
        NodeInput::Table1(t) => Ok(Artifact::Table1(tables::table1(&variant_errors(&t.variants, inputs), t.confidence)?)),
        NodeInput::Table2(t) => Ok(Artifact::Table2(tables::table2(&variant_errors(&t.variants, inputs), &t.order, t.confidence)?)),
        NodeInput::Table3(t) => {
            let errors: Vec<VariantErrors> =
                variant_errors(&t.variants, inputs).into_iter().filter(|v| t.pegs.iter().any(|p| p.variant == v.id)).collect();
            Ok(Artifact::Table3(tables::table3(&errors, &t.pegs, t.confidence)?))
        }
        NodeInput::Section5(_) => match inputs {
            [Artifact::Table3(t3)] => Ok(Artifact::Section5(tables::section5(t3)?)),
            _ => Err(wrong_inputs(node)),
        },
        NodeInput::PaperCheck(input) => Ok(Artifact::PaperCheck(tables::paper_check(&input.published)?)),
        NodeInput::Report(input) => super::report::render(input, inputs),
        NodeInput::Tre(input) => {
            let errors: Vec<&[crate::registration::ScoredSeating]> = inputs
                .iter()
                .filter_map(|a| match a {
                    Artifact::Errors(rows) => Some(rows.as_slice()),
                    _ => None,
                })
                .collect();
            Ok(Artifact::Tre(crate::tables::tre::tre_table(input, &errors)?))
        }
    }
}

fn wrong_inputs(node: &Node<NodeInput>) -> Error {
    Error::Pipeline(crate::pipeline::PipelineError::MissingInput { node: node.id.clone(), dependency: node.deps.join(", ") })
}

/// Fits one variant. `base` is the fitted base of an annealing variant.
pub fn register(input: &RegisterInput, base: Option<&Artifact>) -> Result<Artifact, Error> {
    let site_ids = input.site_ids();
    let seatings = TrainingSeating::collect(&site_ids, &input.sites, &input.training)?;
    let stream = || Stream::for_node(input.seed.unwrap_or_default(), &input.variant);
    let fitted = match &input.method {
        MethodPlan::ThreePoint => ThreePoint::fit(&mean_per_site(&site_ids, &seatings)?, DEFAULT_MIN_ALTITUDE_MM)?.describe(),
        MethodPlan::Combinatorial(parameters) => Combinatorial::fit(&mean_per_site(&site_ids, &seatings)?, parameters)?.describe(),
        MethodPlan::Clustering(parameters) => Clustering::fit(&mean_per_site(&site_ids, &seatings)?, parameters, &mut stream())?.describe(),
        MethodPlan::LeastSquares => LeastSquares::fit(&seatings)?.describe(),
        MethodPlan::Annealing { base: base_id, parameters } => {
            let Some(Artifact::Registration(base_fit)) = base else {
                return Err(Error::Pipeline(crate::pipeline::PipelineError::MissingInput {
                    node: super::graph::register_id(&input.variant),
                    dependency: super::graph::register_id(base_id),
                }));
            };
            let base_matrix = single_matrix(base_fit)?;
            Annealing::fit(&base_matrix, &seatings, parameters, &mut stream())?.describe()
        }
        MethodPlan::ResidualField { base: base_id } => {
            let Some(Artifact::Registration(base_fit)) = base else {
                return Err(Error::Pipeline(crate::pipeline::PipelineError::MissingInput {
                    node: super::graph::register_id(&input.variant),
                    dependency: super::graph::register_id(base_id),
                }));
            };
            let base_matrix = single_matrix(base_fit)?;
            Corrected::fit(base_id, &base_matrix, &mean_per_site(&site_ids, &seatings)?)?.describe()
        }
    };
    Ok(Artifact::Registration(Box::new(fitted.with_id(&input.variant))))
}

fn single_matrix(fitted: &Fitted) -> Result<Matrix4<f64>, Error> {
    Restored::new(fitted)?.matrix().ok_or_else(|| {
        Error::Registration(RegistrationError::InvalidParameter { name: "base", value: fitted.id.clone(), expected: "a variant with a single transform" })
    })
}

fn evaluate_variant(input: &EvaluateInput, inputs: &[&Artifact]) -> Result<Artifact, Error> {
    let [Artifact::Registration(fitted)] = inputs else {
        return Err(Error::Pipeline(crate::pipeline::PipelineError::MissingInput {
            node: super::graph::evaluate_id(&input.variant),
            dependency: super::graph::register_id(&input.variant),
        }));
    };
    let registration = Restored::new(fitted)?;
    let rows = evaluate(&input.variant, &registration, &input.sites, &input.scored)?;
    Ok(Artifact::Errors(rows))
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
