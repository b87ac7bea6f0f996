//! The registration study of an experiment plan, as pipeline nodes and their work.

pub mod artifact;
pub mod compute;
pub mod export;
pub mod fit;
pub mod graph;
pub mod loso;
pub mod manifest;
pub mod outputs;
pub mod report;
pub mod report_ensemble;
pub mod run;
pub mod simulate;

use std::path::PathBuf;

use crate::experiment::Plan;

pub use run::{RunOptions, RunSummary, run};

/// The cache of an experiment: `.regpipe-cache/<id>/` beside the experiment file.
pub fn cache_dir(plan: &Plan) -> PathBuf {
    plan.file.parent().unwrap_or(std::path::Path::new(".")).join(".regpipe-cache").join(&plan.id)
}
