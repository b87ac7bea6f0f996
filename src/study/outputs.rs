//! The files of `reports/<id>/` (`docs/outputs.md`), made in memory from the nodes' results.

use rayon::prelude::*;
use serde::Serialize;

use super::artifact::Artifact;
use super::error::StudyError;
use crate::pipeline::staging::Files;
use crate::registration::ScoredSeating;
use crate::tables::csv::{float_cell, header, row, text_cell};

fn json<T: Serialize>(value: &T) -> Result<Vec<u8>, StudyError> {
    let mut bytes = serde_json::to_vec_pretty(value)
        .map_err(|e| StudyError::Pipeline(crate::pipeline::PipelineError::Serialise { node: "output".into(), message: e.to_string() }))?;
    bytes.push(b'\n');
    Ok(bytes)
}

fn errors_csv<'a>(rows: impl Iterator<Item = &'a ScoredSeating>) -> String {
    let mut out = header(&[
        "variant",
        "site",
        "rep",
        "e_mm",
        "distance_mm",
        "phase",
        "mapped_x_mm",
        "mapped_y_mm",
        "mapped_z_mm",
        "truth_x_mm",
        "truth_y_mm",
        "truth_z_mm",
    ]);
    for r in rows {
        let mut cells = vec![text_cell(&r.variant), text_cell(&r.site), r.rep.to_string(), float_cell(r.e_mm), float_cell(r.distance_mm), text_cell(&r.phase)];
        cells.extend(r.mapped_mm.iter().chain(&r.truth_mm).map(|v| float_cell(*v)));
        out.push_str(&row(&cells));
    }
    out
}

#[derive(Serialize)]
struct Registrations<'a> {
    variants: Vec<&'a crate::registration::Fitted>,
}

/// Every output file of the study; `results` come in node order, which is experiment
/// order for the variants. Each result's files are made on the run's threads (the sweeps'
/// CSV and Parquet take most of the time).
pub fn files(results: &[&Artifact]) -> Result<Files, StudyError> {
    let parts = results.par_iter().map(|artifact| files_of(artifact)).collect::<Result<Vec<Files>, StudyError>>()?;
    gather(parts, results)
}

/// The study's files from each result's own (`files_of`, in the order of `results`) and
/// the files gathered from all: put in node order, so the files and their order do not
/// depend on the thread count or on when each part was made.
pub fn gather(parts: Vec<Files>, results: &[&Artifact]) -> Result<Files, StudyError> {
    let mut files = Files::default();
    for part in parts {
        files.append(part);
    }
    let fitted = results.iter().filter_map(|a| match a {
        Artifact::Registration(f) => Some(f.as_ref()),
        _ => None,
    });
    files.put("registrations.json", &json(&Registrations { variants: fitted.collect() })?);
    let errors = results.iter().filter_map(|a| match a {
        Artifact::Errors(rows) => Some(rows.iter()),
        _ => None,
    });
    files.put("errors.csv", errors_csv(errors.flatten()).as_bytes());
    Ok(files)
}

/// The files one node's result is written as (none for the registrations and errors,
/// which are gathered into one file each).
pub fn files_of(artifact: &Artifact) -> Result<Files, StudyError> {
    let mut files = Files::default();
    match artifact {
        Artifact::Registration(_) | Artifact::Errors(_) => {}
        Artifact::Table1(t) => {
            files.put("tables/table1.json", &json(t)?);
            files.put("tables/table1.csv", t.to_csv().as_bytes());
        }
        Artifact::Table2(t) => {
            files.put("tables/table2.json", &json(t)?);
            files.put("tables/table2.csv", t.to_csv().as_bytes());
        }
        Artifact::Table3(t) => {
            files.put("tables/table3.json", &json(t)?);
            files.put("tables/table3.csv", t.to_csv().as_bytes());
        }
        Artifact::Section5(t) => {
            files.put("tables/section5.json", &json(t)?);
            files.put("tables/section5.csv", t.to_csv().as_bytes());
        }
        Artifact::PaperCheck(c) => files.put("tables/paper_check.json", &json(c)?),
        Artifact::Table3Model(t) => {
            files.put("tables/table3_model.json", &json(t)?);
            files.put("tables/table3_model.csv", t.to_csv().as_bytes());
        }
        Artifact::Section5Model(t) => {
            files.put("tables/section5_model.json", &json(t)?);
            files.put("tables/section5_model.csv", t.to_csv().as_bytes());
        }
        Artifact::Agreement(a) => files.put("tables/agreement.json", &json(a)?),
        Artifact::Uncertainty(u) => {
            files.put("tables/uncertainty.json", &json(u)?);
            files.put("tables/uncertainty.csv", u.to_csv().as_bytes());
        }
        Artifact::Paired(p) => {
            files.put("tables/paired.json", &json(p)?);
            files.put("tables/paired.csv", p.to_csv().as_bytes());
        }
        Artifact::Heldout(h) => {
            files.put("tables/heldout.json", &json(h)?);
            files.put("tables/heldout.csv", h.to_csv().as_bytes());
        }
        Artifact::LikeForLike(l) => {
            files.put("tables/like_for_like.json", &json(l)?);
            files.put("tables/like_for_like.csv", l.to_csv().as_bytes());
        }
        // The refits' scores are summarised by the held-out table; a flipped fit is
        // shown by the report's box and on stderr.
        Artifact::Loso(_) | Artifact::Orientation(_) | Artifact::Link(_) => {}
        Artifact::Links(l) => {
            files.put("tables/links.json", &json(l)?);
            files.put("tables/links.csv", l.to_csv().as_bytes());
        }
        Artifact::Tre(t) => {
            files.put("tables/tre.json", &json(t)?);
            files.put("tables/tre.csv", t.to_csv().as_bytes());
            files.put("tables/rigid_check.csv", t.rigid_check_csv().as_bytes());
        }
        Artifact::Sweep(sweep) => {
            let id = &sweep.summary.id;
            files.put(&format!("tables/sweep-{id}.json"), &json(&sweep.summary)?);
            let (csv, parquet) = crate::tables::sweep::frame::sweep_files(&sweep.rows)
                .map_err(|e| StudyError::Pipeline(crate::pipeline::PipelineError::Serialise { node: super::graph::sweep_id(id), message: e.to_string() }))?;
            files.put(&format!("tables/sweep-{id}.csv"), &csv);
            files.put(&format!("tables/sweep-{id}.parquet"), &parquet);
        }
        Artifact::Conclusions(c) => files.put("tables/conclusions.json", &json(c)?),
        Artifact::Advice(a) => files.put("tables/advice.json", &json(a)?),
        Artifact::Eq8Readings(r) => files.put("tables/eq8_readings.json", &json(r)?),
        Artifact::Report(report) => {
            files.put("index.html", report.index_html.as_bytes());
            for figure in &report.figures {
                files.put(&format!("figures/{}", figure.file_name), figure.svg.as_bytes());
            }
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::dag::Order;
    use crate::study::graph::{self, NodeInput};

    /// The study's nodes but the report (and the sweeps, which no reading reads), computed
    /// in order.
    fn readings_without_the_report(experiment: &str) -> Files {
        // Relative, as `regpipe run` is given it (a unit test runs in the crate's folder).
        let plan = crate::experiment::load_plan(std::path::Path::new(experiment)).unwrap();
        let nodes: Vec<_> = graph::build(&plan).unwrap().nodes.into_iter().filter(|n| !matches!(n.input, NodeInput::Report(_) | NodeInput::Sweep(_))).collect();
        let order = Order::of(&nodes).unwrap();
        let mut results: Vec<Option<Artifact>> = vec![None; nodes.len()];
        for &i in order.levels.iter().flatten() {
            let inputs: Vec<&Artifact> = order.deps[i].iter().filter_map(|&j| results[j].as_ref()).collect();
            results[i] = Some(super::super::compute::compute(&nodes[i], &inputs).unwrap());
        }
        files(&results.iter().flatten().collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn the_readings_are_written_without_rendering_the_report() {
        let files = readings_without_the_report("experiments/crpi-ur5.toml");
        assert!(files.get("index.html").is_none(), "no report was rendered");
        // The very bytes the committed report holds, which `regpipe run` wrote with the page.
        for table in ["tables/conclusions.json", "tables/advice.json"] {
            let committed = std::fs::read(std::path::Path::new("reports/crpi-ur5").join(table)).unwrap();
            assert!(files.get(table) == Some(committed.as_slice()), "{table} differs from the committed report's");
        }
    }
}
