//! Leave-one-site-out refits: for each training site s of a variant, the variant is fitted
//! again without s (same method, options and random stream) and the seatings scored at s
//! are scored with that refit. An annealing variant's base is refitted without s too.

use nalgebra::Matrix4;

use super::artifact::Artifact;
use super::artifact::LosoScores;
use super::error::StudyError;
use super::fit::{fit, score};
use super::graph::{EvaluateInput, LosoInput, RegisterInput};
use crate::experiment::MethodPlan;
use crate::registration::Registration;

impl RegisterInput {
    /// The same fit without training site `site`.
    fn without(&self, site: &str) -> RegisterInput {
        RegisterInput {
            sites: self.sites.iter().filter(|s| s.id != site).cloned().collect(),
            training: self.training.iter().filter(|s| s.site != site).cloned().collect(),
            ..self.clone()
        }
    }
}

/// Why `input`'s method cannot be refitted without one of its sites, if it cannot.
fn cannot_refit(input: &RegisterInput) -> Option<String> {
    let n = input.sites.len();
    match &input.method {
        MethodPlan::ThreePoint => Some("a three-point fit needs all three of its sites".into()),
        MethodPlan::Combinatorial(_) | MethodPlan::LeastSquares if n < 4 => Some(format!("{n} training sites: without one, fewer than three remain")),
        MethodPlan::Clustering(p) if n <= p.k => Some(format!("{n} training sites in {} clusters: without one, a cluster would be empty", p.k)),
        _ => None,
    }
}

pub fn loso(input: &LosoInput) -> Result<Artifact, StudyError> {
    let variant = input.register.variant.clone();
    let reason = cannot_refit(input.base.as_ref().unwrap_or(&input.register)).or_else(|| cannot_refit(&input.register).filter(|_| input.base.is_none()));
    if let Some(reason) = reason {
        return Ok(Artifact::Loso(LosoScores { variant, scores: Err(reason) }));
    }
    let mut scores = Vec::new();
    for site in input.register.site_ids() {
        let refit = match refit_without(&input.register, input.base.as_ref(), &site) {
            Ok(fitted) => fitted,
            Err(reason) => return Ok(Artifact::Loso(LosoScores { variant, scores: Err(reason) })),
        };
        let at_site = EvaluateInput { scored: input.evaluate.scored.iter().filter(|s| s.site == site).cloned().collect(), ..input.evaluate.clone() };
        let Artifact::Errors(rows) = score(&at_site, &refit)? else { return unreachable_shape() };
        scores.extend(rows);
    }
    Ok(Artifact::Loso(LosoScores { variant, scores: Ok(scores) }))
}

/// `register` (with its base, for an annealing variant) fitted again without `site`. A
/// method that cannot do without it, or refuses the sites that remain (collinear, say),
/// gives a reason, not a failure of the run.
pub fn refit_without(register_input: &RegisterInput, base: Option<&RegisterInput>, site: &str) -> Result<Artifact, String> {
    let refit = refit_registration_without(register_input, base, site)?;
    Ok(Artifact::Registration(Box::new(refit.describe().with_id(&register_input.variant))))
}

/// The matrix of `refit_without`'s refit, without describing the fit: what a link reads.
pub fn refit_matrix_without(register_input: &RegisterInput, base: Option<&RegisterInput>, site: &str) -> Result<Matrix4<f64>, String> {
    let refit = refit_registration_without(register_input, base, site)?;
    refit.matrix().ok_or_else(|| no_single_transform(site, &register_input.variant))
}

fn refit_registration_without(register_input: &RegisterInput, base: Option<&RegisterInput>, site: &str) -> Result<Box<dyn Registration>, String> {
    if let Some(reason) = cannot_refit(base.unwrap_or(register_input)).or_else(|| cannot_refit(register_input).filter(|_| base.is_none())) {
        return Err(reason);
    }
    let failed = |e: StudyError| format!("without {site}: {e}");
    let base = match base {
        Some(b) => Some(fit(&b.without(site), None).map_err(failed)?.matrix().ok_or_else(|| no_single_transform(site, &b.variant))?),
        None => None,
    };
    fit(&register_input.without(site), base.as_ref()).map_err(failed)
}

fn no_single_transform(site: &str, variant: &str) -> String {
    format!("without {site}: variant `{variant}` has no single transform")
}

fn unreachable_shape<T>() -> Result<T, StudyError> {
    Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "loso".into(), dependency: "scored errors".into() }))
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::data::model::{Seating, Site};
    use crate::geometry::{apply, rigid_from_parts, rotation_from_euler_zyx};
    use crate::registration::{AnnealingParameters, CombinatorialParameters};

    /// Five sites and their exact robot readings under a known rigid transform.
    fn exact_case(method: MethodPlan) -> LosoInput {
        let to_r = rigid_from_parts(&rotation_from_euler_zyx(0.02, -0.01, 0.7), &Vector3::new(700.0, -350.0, 4.0));
        let positions = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 400.0)];
        let sites: Vec<Site> = positions.iter().enumerate().map(|(i, &(x, y))| Site { id: format!("S{i}"), position: Vector3::new(x, y, 0.0) }).collect();
        let reading = |phase: &str, s: &Site, rep: u32| Seating {
            robot: 0,
            phase: phase.into(),
            site: s.id.as_str().into(),
            rep,
            position: apply(&to_r, &s.position),
            orientation: None,
        };
        let training: Vec<Seating> = sites.iter().map(|s| reading("registration", s, 1)).collect();
        let scored: Vec<Seating> = sites.iter().flat_map(|s| [reading("verification", s, 1), reading("verification", s, 2)]).collect();
        let register =
            |method: MethodPlan, id: &str| RegisterInput { variant: id.into(), method, sites: sites.clone(), training: training.clone(), seed: Some(1) };
        let (register, base) = match method {
            MethodPlan::Annealing { .. } => (register(method, "sa"), Some(register(MethodPlan::LeastSquares, "ls"))),
            other => (register(other, "v"), None),
        };
        LosoInput { evaluate: EvaluateInput { variant: register.variant.clone(), sites, scored }, register, base }
    }

    fn loso_errors(method: MethodPlan) -> Result<Vec<f64>, String> {
        match loso(&exact_case(method)) {
            Ok(Artifact::Loso(l)) => l.scores.map(|rows| rows.iter().map(|r| r.e_mm).collect()),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn an_exact_case_scores_zero_at_every_left_out_site() {
        let base = MethodPlan::LeastSquares;
        let annealing = MethodPlan::Annealing { base: "ls".into(), parameters: AnnealingParameters { iterations: 200, ..AnnealingParameters::default() } };
        for method in [MethodPlan::LeastSquares, MethodPlan::Combinatorial(CombinatorialParameters::default()), annealing, base] {
            let errors = loso_errors(method.clone()).unwrap();
            assert_eq!(errors.len(), 10, "{method:?}");
            assert!(errors.iter().all(|e| *e < 1e-9), "{method:?}: {errors:?}");
        }
    }

    #[test]
    fn methods_that_cannot_refit_say_why() {
        let mut input = exact_case(MethodPlan::ThreePoint);
        input.register.sites.truncate(3);
        let Ok(Artifact::Loso(l)) = loso(&input) else { panic!() };
        assert!(l.scores.unwrap_err().contains("three"));
    }
}
