//! `regpipe simulate`: seatings from the testbed model, then peg trials from each
//! variant's registration error at each site, fitted exactly as `regpipe run` fits them.

use std::path::Path;

use nalgebra::Vector3;

use super::artifact::Artifact;
use super::compute;
use super::graph::{self, NodeInput};
use crate::error::Error;
use crate::experiment::{PlanOptions, load_plan_with};
use crate::simulate::{SiteError, Testbed, peg_trials, simulate_seatings, write_dataset};

pub fn simulate(testbed_path: &Path, out: &Path) -> Result<String, Error> {
    let testbed = Testbed::load(testbed_path)?;
    let seatings = simulate_seatings(&testbed)?;
    let trials = match &testbed.peg {
        None => None,
        Some(peg) => {
            // The experiment's variants are fitted on the new seatings, staged beside `out`.
            let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "dataset".into());
            let staging = out.with_file_name(format!(".{name}.seatings-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&staging);
            write_dataset(&staging, &testbed, &seatings, None)?;
            let errors = site_errors(&peg.experiment, &staging);
            let _ = std::fs::remove_dir_all(&staging);
            Some(peg_trials(&testbed, &errors?)?)
        }
    };
    write_dataset(out, &testbed, &seatings, trials.as_deref())?;
    Ok(format!(
        "{}: {} sites, {} seatings{} -> {}\n",
        testbed.id,
        seatings.sites.len(),
        seatings.seatings.len(),
        trials.as_ref().map_or(String::new(), |t| format!(", {} peg trials", t.len())),
        out.display()
    ))
}

/// Each variant's mean error vector (mapped − true, in N) at each site over the scored
/// seatings of `experiment`, resolved against the dataset in `dataset_dir`.
fn site_errors(experiment: &Path, dataset_dir: &Path) -> Result<Vec<SiteError>, Error> {
    let plan = load_plan_with(experiment, &PlanOptions { dataset_dir: Some(dataset_dir.to_path_buf()), seatings_only: true, dataset: None })?;
    let dag = graph::build(&plan)?;
    let mut results: Vec<Option<Artifact>> = vec![None; dag.nodes.len()];
    for level in &dag.levels {
        for &i in level {
            if !matches!(dag.nodes[i].input, NodeInput::Register(_) | NodeInput::Evaluate(_)) {
                continue;
            }
            let inputs: Vec<&Artifact> = dag.deps[i].iter().filter_map(|&j| results[j].as_ref()).collect();
            results[i] = Some(compute::compute(&dag.nodes[i], &inputs)?);
        }
    }
    let mut errors = Vec::new();
    for rows in results.iter().flatten().filter_map(|a| match a {
        Artifact::Errors(rows) => Some(rows),
        _ => None,
    }) {
        for site in &plan.dataset.sites {
            let at_site: Vec<_> = rows.iter().filter(|r| r.site == site.id).collect();
            if at_site.is_empty() {
                continue;
            }
            let sum = at_site.iter().fold(Vector3::zeros(), |acc, r| acc + Vector3::from(r.mapped_mm) - Vector3::from(r.truth_mm));
            errors.push(SiteError { variant: at_site[0].variant.clone(), site: site.id.clone(), error_n: sum / at_site.len() as f64 });
        }
    }
    Ok(errors)
}
