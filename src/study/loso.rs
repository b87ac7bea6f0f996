//! Leave-one-site-out refits: for each training site s of a variant, the variant is fitted
//! again without s (same method, options and random stream) and the seatings scored at s
//! are scored with that refit. An annealing variant's base is refitted without s too.

use serde::{Deserialize, Serialize};

use super::artifact::Artifact;
use super::compute::{register, score};
use super::graph::{EvaluateInput, RegisterInput};
use crate::error::Error;
use crate::experiment::MethodPlan;

/// What a variant's leave-one-site-out node computes from.
#[derive(Debug, Clone, Serialize)]
pub struct LosoInput {
    pub register: RegisterInput,
    /// The base's registration input, for an annealing variant.
    pub base: Option<RegisterInput>,
    pub evaluate: EvaluateInput,
}

/// The refit scores at every training site, or why the method cannot refit without one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LosoScores {
    pub variant: String,
    pub scores: Result<Vec<crate::registration::ScoredSeating>, String>,
}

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
        MethodPlan::Combinatorial(_) | MethodPlan::LeastSquares if n < 4 => {
            Some(format!("{n} training sites: without one, fewer than three remain"))
        }
        MethodPlan::Clustering(p) if n <= p.k => Some(format!("{n} training sites in {} clusters: without one, a cluster would be empty", p.k)),
        _ => None,
    }
}

pub fn loso(input: &LosoInput) -> Result<Artifact, Error> {
    let variant = input.register.variant.clone();
    let reason = cannot_refit(input.base.as_ref().unwrap_or(&input.register)).or_else(|| cannot_refit(&input.register).filter(|_| input.base.is_none()));
    if let Some(reason) = reason {
        return Ok(Artifact::Loso(LosoScores { variant, scores: Err(reason) }));
    }
    let mut scores = Vec::new();
    for site in input.register.site_ids() {
        let base = match &input.base {
            Some(base) => match register(&base.without(&site), None) {
                Ok(fitted) => Some(fitted),
                Err(e) => return Ok(refit_failed(variant, &site, &e)),
            },
            None => None,
        };
        let refit = match register(&input.register.without(&site), base.as_ref()) {
            Ok(fitted) => fitted,
            Err(e) => return Ok(refit_failed(variant, &site, &e)),
        };
        let at_site = EvaluateInput { scored: input.evaluate.scored.iter().filter(|s| s.site == site).cloned().collect(), ..input.evaluate.clone() };
        let Artifact::Errors(rows) = score(&at_site, &refit)? else { return unreachable_shape() };
        scores.extend(rows);
    }
    Ok(Artifact::Loso(LosoScores { variant, scores: Ok(scores) }))
}

/// A refit that the method refuses (e.g. the remaining sites are collinear) is a reason,
/// not a failure of the run.
fn refit_failed(variant: String, site: &str, error: &Error) -> Artifact {
    Artifact::Loso(LosoScores { variant, scores: Err(format!("without {site}: {error}")) })
}

fn unreachable_shape<T>() -> Result<T, Error> {
    Err(Error::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "loso".into(), dependency: "scored errors".into() }))
}
