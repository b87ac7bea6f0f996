//! `[report] ensemble`: the ensemble's `summary.json`, read and parsed while the study is
//! wired, so that what the report quotes of it is part of the report node's input value
//! and so of its cache key (the report node itself reads no file). A folder without a
//! readable summary is not an error: the report says so and names the command that
//! writes it. A malformed summary is bad input.

use std::path::Path;

use super::error::StudyError;
use super::paths::display_path;
use crate::experiment::Plan;
use crate::experiment::plan::EnsembleFolder;
use crate::registration::parameters::CostSites;
use crate::report::model::EnsembleInfo;
use crate::tables::Published;
use crate::tables::ensemble_summary::{parse_ensemble_summary, parse_member_means};
use crate::tables::eq8_readings::{Eq8ReadingsInput, ReadingMembers, to_place};

/// The ensemble the plan names, with its summary when there is one.
pub fn ensemble_info(plan: &Plan) -> Result<Option<EnsembleInfo>, StudyError> {
    let Some(folder) = &plan.ensemble else { return Ok(None) };
    // As the experiment file is named: relative to where regpipe runs, never an absolute path.
    let shown = if folder.dir.is_relative() { folder.dir.display().to_string() } else { folder.reference.clone() };
    let file = folder.dir.join("summary.json");
    // Missing or unreadable: the report says the ensemble has not been run.
    let Ok(text) = std::fs::read_to_string(&file) else {
        let command = format!("regpipe ensemble {} --out {}", ensemble_file(plan).unwrap_or_else(|| "<ensemble file>".to_string()), shown);
        return Ok(Some(EnsembleInfo { folder: shown, summary: None, command: Some(command) }));
    };
    let summary = parse_ensemble_summary(&text, &file.display().to_string())?;
    Ok(Some(EnsembleInfo { folder: shown, summary: Some(summary), command: None }))
}

/// The ensemble file beside the experiment file that runs it (`[ensemble] experiment`),
/// the first in name order, as the report names files.
fn ensemble_file(plan: &Plan) -> Option<String> {
    let dir = plan.file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let experiment = std::fs::canonicalize(&plan.file).ok()?;
    let mut files: Vec<_> =
        std::fs::read_dir(dir).ok()?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    files.sort();
    let runs_this = |path: &Path| {
        let Some(table) = std::fs::read_to_string(path).ok().and_then(|text| text.parse::<toml::Table>().ok()) else { return false };
        let named = table.get("ensemble").and_then(|e| e.get("experiment")).and_then(|e| e.as_str());
        named.is_some_and(|named| std::fs::canonicalize(dir.join(named)).is_ok_and(|p| p == experiment))
    };
    let found = files.into_iter().find(|p| runs_this(p))?;
    let name = found.file_name()?.to_owned();
    Some(display_path(&plan.file.with_file_name(name)))
}

/// The input of the `eq8-readings` node: both ensembles' members (`[report] ensemble` and
/// `ensemble_cost_training`) with what to place; `None` without both folders' members or
/// without the paper's numbers.
pub fn eq8_input(plan: &Plan, published: Option<&Published>, info: Option<&EnsembleInfo>) -> Result<Option<Eq8ReadingsInput>, StudyError> {
    let (Some(own), Some(other), Some(published)) = (&plan.ensemble, &plan.ensemble_cost_training, published) else { return Ok(None) };
    let own_reading = plan
        .variants
        .iter()
        .find_map(|v| match &v.method {
            crate::experiment::MethodPlan::Annealing { parameters, .. } => Some(match parameters.cost_sites {
                CostSites::Base => "base".to_string(),
                CostSites::Training => "training".to_string(),
                CostSites::Sites(_) => "sites".to_string(),
            }),
            _ => None,
        })
        .unwrap_or_else(|| "base".into());
    let read = |cost_sites: String, folder: &EnsembleFolder| -> Result<Option<ReadingMembers>, StudyError> {
        let file = folder.dir.join("members.csv");
        let Ok(bytes) = std::fs::read(&file) else { return Ok(None) };
        let variants = parse_member_means(&bytes, &file)?;
        let shown = if folder.dir.is_relative() { folder.dir.display().to_string() } else { folder.reference.clone() };
        Ok(Some(ReadingMembers { cost_sites, folder: shown, variants }))
    };
    // Two files of 7 000 rows each, read side by side: this runs before any node starts.
    let (first, second) = rayon::join(|| read(own_reading, own), || read("training".to_string(), other));
    // As read one after the other: a missing first file is "no readings", whatever the second.
    let Some(first) = first? else { return Ok(None) };
    let Some(second) = second? else { return Ok(None) };
    let readings = vec![first, second];
    let stars = info.and_then(|i| i.summary.as_ref()).map(|s| s.paper_effects.as_slice()).unwrap_or_default();
    let (contrasts, means) = to_place(&plan.variants, published, stars);
    Ok(Some(Eq8ReadingsInput { readings, contrasts, means }))
}
