//! `regpipe simulate`: seatings from the testbed model, then peg trials from each
//! variant's registration error at each site, fitted exactly as `regpipe run` fits them.
//!
//! Everything before the folder is written happens in memory, so a study of many
//! simulated testbeds calls the same functions:
//! - [`simulate_member`] (or [`simulate_dataset`] for a testbed as it is) gives the dataset
//!   `regpipe simulate` would write, as the data layer would read it back, with both peg
//!   outcomes; [`SimulatedDataset::with_model_outcomes`] then puts the capture model's
//!   outcome in `success`, and [`crate::simulate::to_dataset`] makes it a [`Dataset`] for
//!   [`PlanOptions::dataset`].
//! - The peg trials' registration errors come from [`seatings_plan`] and
//!   [`fit_site_errors`] (the Register and Evaluate nodes of the experiment the testbed's
//!   `[peg]` names), or, from already scored seatings, [`site_errors_of`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::artifact::Artifact;
use super::compute;
use super::error::StudyError;
use super::graph::{self, NodeInput};
use crate::data::Dataset;
use crate::data::model::Site;
use crate::experiment::{Plan, PlanOptions, load_plan_with};
use crate::registration::ScoredSeating;
use crate::simulate::{SimulatedDataset, SiteError, Testbed, as_written, peg_trials, set_parameter, simulate_seatings, to_dataset, write_dataset};

pub fn simulate(testbed_path: &Path, out: &Path) -> Result<String, StudyError> {
    let testbed = Testbed::load(testbed_path)?;
    for warning in &testbed.warnings {
        eprintln!("warning: {warning}");
    }
    let dataset = simulate_dataset(&testbed)?;
    write_dataset(out, &testbed, &dataset)?;
    Ok(format!(
        "{}: {} sites, {} seatings{} -> {}\n",
        testbed.id,
        dataset.sites.len(),
        dataset.seatings.len(),
        dataset.peg_trials.as_ref().map_or(String::new(), |t| format!(", {} peg trials", t.len())),
        out.display()
    ))
}

/// The dataset `regpipe simulate` writes for `testbed`, in memory and exactly as the data
/// layer reads it back: the seatings, and when the testbed has a `[peg]` table the trials
/// of every variant of its experiment, fitted on those seatings.
pub fn simulate_dataset(testbed: &Testbed) -> Result<SimulatedDataset, StudyError> {
    let mut dataset = as_written(&simulate_seatings(testbed)?);
    if let Some(peg) = &testbed.peg {
        let plan = seatings_plan(&peg.experiment, testbed, &dataset)?;
        let errors = fit_site_errors(&plan)?;
        dataset.peg_trials = Some(peg_trials(testbed, &errors)?);
    }
    Ok(dataset)
}

/// One member of a study over simulated testbeds: `testbed` with its seed replaced by
/// `seed` and each `(name, value)` of `parameters` set (names as
/// [`crate::simulate::parameter_names`] lists them), simulated as [`simulate_dataset`] does.
pub fn simulate_member(testbed: &Testbed, seed: u64, parameters: &[(&str, f64)]) -> Result<SimulatedDataset, StudyError> {
    let mut member = testbed.clone();
    member.seed = seed;
    for (name, value) in parameters {
        set_parameter(&mut member, name, *value)?;
    }
    simulate_dataset(&member)
}

/// `experiment` resolved against the sites and seatings of `dataset` (its peg trials and
/// published numbers left out), as `regpipe simulate` fits the variants.
pub fn seatings_plan(experiment: &Path, testbed: &Testbed, dataset: &SimulatedDataset) -> Result<Plan, StudyError> {
    let seatings = SimulatedDataset { peg_trials: None, ..dataset.clone() };
    // Messages about the dataset name the testbed it is simulated from.
    let dir = PathBuf::from(format!("{} (simulated)", testbed.path.display()));
    let dataset: Dataset = to_dataset(&dir, testbed, &seatings)?;
    let options = PlanOptions { seatings_only: true, dataset: Some(dataset), ..PlanOptions::default() };
    Ok(load_plan_with(experiment, options)?)
}

/// Each variant's registration error at each site of `plan`: its Register and Evaluate
/// nodes computed as `regpipe run` computes them, then [`site_errors_of`].
pub fn fit_site_errors(plan: &Plan) -> Result<Vec<SiteError>, StudyError> {
    let dag = graph::build(plan)?;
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
        errors.extend(site_errors_of(rows, &plan.dataset.sites));
    }
    Ok(errors)
}

/// The mean error vector (mapped − true, in N) at each of `sites` over one variant's
/// scored seatings, for the sites it scored, in `sites` order.
pub fn site_errors_of(rows: &[ScoredSeating], sites: &[Site]) -> Vec<SiteError> {
    // One pass over the rows, each site's sum in row order: (first row, sum, count).
    let index: HashMap<&str, usize> = sites.iter().enumerate().map(|(i, s)| (s.id.as_str(), i)).collect();
    let mut at_site: Vec<Option<(&ScoredSeating, Vector3<f64>, usize)>> = vec![None; sites.len()];
    for row in rows {
        let Some(&i) = index.get(row.site.as_str()) else { continue };
        let (_, sum, count) = at_site[i].get_or_insert((row, Vector3::zeros(), 0));
        *sum = *sum + Vector3::from(row.mapped_mm) - Vector3::from(row.truth_mm);
        *count += 1;
    }
    sites
        .iter()
        .zip(at_site)
        .filter_map(|(site, found)| {
            found.map(|(first, sum, count)| SiteError { variant: first.variant.clone(), site: site.id.as_str().into(), error_n: sum / count as f64 })
        })
        .collect()
}
