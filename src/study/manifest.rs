//! `manifest.json`: what a report was made from. A function of the inputs alone: no clock
//! times, no absolute paths, nothing about which nodes ran or came from the cache (that is
//! in `.regpipe-cache/<id>/last-run.json`), so the same inputs give the same bytes on any
//! machine, cold or cached, forced or not, whatever the thread count.

use std::path::PathBuf;

use rayon::prelude::*;
use serde::Serialize;

use crate::experiment::Plan;
use crate::pipeline::dag::Dag;
use crate::pipeline::hash::VERSION;

#[derive(Serialize)]
pub struct Manifest {
    pub regpipe: String,
    pub experiment: ExperimentEntry,
    pub inputs: Vec<InputEntry>,
    /// `[data] exclude`: the seatings the study left out of the dataset.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub excluded: Vec<crate::experiment::plan::ExcludedSeating>,
    pub nodes: Vec<NodeEntry>,
}

#[derive(Serialize)]
pub struct ExperimentEntry {
    pub id: String,
    pub file: String,
    pub sha256: String,
    pub seed: u64,
    pub confidence: f64,
    pub registration: String,
    pub evaluation: String,
    pub table2_order: Vec<String>,
    /// Site-bootstrap resamples of the uncertainty table (seeded from `seed`).
    pub bootstrap_resamples: usize,
    /// The equivalence margin of the verdicts (`[statistics] min_effect_mm`).
    pub min_effect_mm: f64,
}

#[derive(Serialize)]
pub struct InputEntry {
    /// Relative to the experiment file's folder, as the experiment names it.
    pub path: String,
    pub sha256: String,
}

#[derive(Serialize)]
pub struct NodeEntry {
    pub id: String,
    pub key: String,
    pub deps: Vec<String>,
}

/// A file outside the dataset that the study reads (`Plan::side_inputs`), as the run
/// found it: its SHA-256, `None` when it cannot be read.
pub struct SideInput {
    pub path: PathBuf,
    /// Its name in `manifest.json`.
    pub reference: String,
    pub sha256: Option<String>,
}

/// Each side input read and hashed once, side by side: `manifest.json` names them and the
/// run's stamp records them.
pub fn side_inputs(plan: &Plan) -> Vec<SideInput> {
    let read = |(path, reference): (PathBuf, String)| {
        let sha256 = std::fs::read(&path).ok().map(|bytes| crate::data::sha256_hex(&bytes));
        SideInput { path, reference, sha256 }
    };
    plan.side_inputs().into_par_iter().map(read).collect()
}

pub fn manifest<K>(plan: &Plan, dag: &Dag<K>, side_inputs: &[SideInput]) -> Manifest {
    let mut inputs: Vec<InputEntry> = plan
        .dataset
        .files
        .iter()
        .map(|f| InputEntry {
            path: format!("{}/{}", plan.dataset_ref.trim_end_matches('/'), f.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()),
            sha256: f.sha256.clone(),
        })
        .collect();
    // A side input that cannot be read is left out: the study reads it as absent too.
    inputs.extend(side_inputs.iter().filter_map(|s| Some(InputEntry { path: s.reference.clone(), sha256: s.sha256.clone()? })));
    let selection = |s: &crate::experiment::Selection| format!("phase {}, reps {}", s.phase, s.reps.describe());
    Manifest {
        regpipe: VERSION.to_string(),
        experiment: ExperimentEntry {
            id: plan.id.clone(),
            file: plan.file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            sha256: plan.file_sha256.clone(),
            seed: plan.seed,
            confidence: plan.confidence,
            registration: selection(&plan.registration),
            evaluation: selection(&plan.evaluation),
            table2_order: plan.table2_order.clone(),
            bootstrap_resamples: plan.bootstrap_resamples,
            min_effect_mm: plan.min_effect_mm,
        },
        inputs,
        excluded: plan.excluded.clone(),
        nodes: dag.nodes.iter().zip(&dag.keys).map(|(n, key)| NodeEntry { id: n.id.clone(), key: key.clone(), deps: n.deps.clone() }).collect(),
    }
}
