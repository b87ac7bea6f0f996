//! Fitting a variant and scoring its seatings: what the registration, evaluation and
//! leave-one-site-out nodes share.

use nalgebra::Matrix4;

use super::artifact::Artifact;
use super::error::StudyError;
use super::graph::{EvaluateInput, RegisterInput};
use crate::experiment::MethodPlan;
use crate::random::Stream;
use crate::registration::corrected::Corrected;
use crate::registration::restored::Restored;
use crate::registration::{
    Annealing, Clustering, Combinatorial, DEFAULT_MIN_ALTITUDE_MM, Fitted, LeastSquares, Registration, RegistrationError, ThreePoint, TrainingSeating,
    evaluate, mean_per_site,
};

/// Fits one variant. `base` is the fitted base of an annealing variant.
pub fn register(input: &RegisterInput, base: Option<&Artifact>) -> Result<Artifact, StudyError> {
    let base = match (base, input.method.base()) {
        (Some(Artifact::Registration(base_fit)), Some(_)) => Some(single_matrix(base_fit)?),
        _ => None,
    };
    let fitted = fit(input, base.as_ref())?.describe();
    Ok(Artifact::Registration(Box::new(fitted.with_id(&input.variant))))
}

/// `input`'s method fitted to its training seatings; an annealing or residual-field
/// variant refines the matrix of its base, `base`.
pub(super) fn fit(input: &RegisterInput, base: Option<&Matrix4<f64>>) -> Result<Box<dyn Registration>, StudyError> {
    let site_ids = input.site_ids();
    let seatings = TrainingSeating::collect(&site_ids, &input.sites, &input.training)?;
    let stream = || Stream::for_node(input.seed.unwrap_or_default(), &input.variant);
    let base_matrix = |base_id: &str| {
        base.ok_or_else(|| {
            StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput {
                node: super::graph::register_id(&input.variant),
                dependency: super::graph::register_id(base_id),
            })
        })
    };
    Ok(match &input.method {
        MethodPlan::ThreePoint => Box::new(ThreePoint::fit(&mean_per_site(&site_ids, &seatings)?, DEFAULT_MIN_ALTITUDE_MM)?),
        MethodPlan::Combinatorial(parameters) => Box::new(Combinatorial::fit(&mean_per_site(&site_ids, &seatings)?, parameters)?),
        MethodPlan::Clustering(parameters) => Box::new(Clustering::fit(&mean_per_site(&site_ids, &seatings)?, parameters, &mut stream())?),
        MethodPlan::LeastSquares => Box::new(LeastSquares::fit(&seatings)?),
        MethodPlan::Annealing { base: base_id, parameters } => Box::new(Annealing::fit(base_matrix(base_id)?, &seatings, parameters, &mut stream())?),
        MethodPlan::ResidualField { base: base_id } => Box::new(Corrected::fit(base_id, base_matrix(base_id)?, &mean_per_site(&site_ids, &seatings)?)?),
    })
}

/// The one matrix of a single-transform fit (the experiment refuses a base or a link end
/// that has several, so the error is for a damaged cache entry).
pub(super) fn single_matrix(fitted: &Fitted) -> Result<Matrix4<f64>, StudyError> {
    fitted.pose().map(|p| p.to_matrix()).ok_or_else(|| {
        StudyError::Registration(RegistrationError::InvalidParameter { name: "base", value: fitted.id.clone(), expected: "a variant with a single transform" })
    })
}

/// Scores `input`'s seatings with a fitted registration.
pub fn score(input: &EvaluateInput, fitted: &Artifact) -> Result<Artifact, StudyError> {
    let Artifact::Registration(fitted) = fitted else {
        return Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput {
            node: super::graph::evaluate_id(&input.variant),
            dependency: super::graph::register_id(&input.variant),
        }));
    };
    let registration = Restored::new(fitted)?;
    Ok(Artifact::Errors(evaluate(&input.variant, &registration, &input.sites, &input.scored)?))
}
