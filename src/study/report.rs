//! The report node: the report model filled in from the plan and the other nodes'
//! results, then rendered.

use super::artifact::Artifact;
use super::error::StudyError;
use super::graph::ReportInput;
use crate::registration::{Fitted, FittedKind};
use crate::report::model as m;

pub fn render(plan: &ReportInput, inputs: &[&Artifact]) -> Result<Artifact, StudyError> {
    let model = model(plan, inputs)?;
    Ok(Artifact::Report(crate::report::render(&model)?))
}

fn model(plan: &ReportInput, inputs: &[&Artifact]) -> Result<m::ReportModel, StudyError> {
    let mut fitted: Vec<&Fitted> = Vec::new();
    let mut errors = Vec::new();
    let (mut table1, mut table2, mut table3, mut section5, mut check) = (None, None, None, None, None);
    let (mut table3_model, mut section5_model, mut agreement, mut uncertainty, mut paired, mut heldout) = (None, None, None, None, None, None);
    let mut tre = None;
    let mut sweeps = Vec::new();
    let mut like_for_like = None;
    let mut flipped = Vec::new();
    let (mut conclusions, mut advice, mut eq8_readings, mut links) = (None, None, None, None);
    for a in inputs {
        match a {
            Artifact::Registration(f) => fitted.push(f),
            Artifact::Errors(rows) => errors.push(rows),
            Artifact::Table1(t) => table1 = Some(t),
            Artifact::Table2(t) => table2 = Some(t),
            Artifact::Table3(t) => table3 = Some(t),
            Artifact::Section5(t) => section5 = Some(t),
            Artifact::PaperCheck(c) => check = Some(c),
            Artifact::Table3Model(t) => table3_model = Some(t),
            Artifact::Section5Model(t) => section5_model = Some(t),
            Artifact::Agreement(a) => agreement = Some(a),
            Artifact::Uncertainty(u) => uncertainty = Some(u),
            Artifact::Paired(p) => paired = Some(p),
            Artifact::Heldout(h) => heldout = Some(h),
            Artifact::LikeForLike(l) => like_for_like = Some(l),
            Artifact::Report(_) | Artifact::Loso(_) | Artifact::Link(_) => {}
            Artifact::Links(l) => links = Some(l.as_ref().clone()),
            Artifact::Tre(t) => tre = Some(t),
            Artifact::Sweep(s) => sweeps.push(m::SweepInfo::of(s)),
            Artifact::Orientation(found) => flipped = crate::registration::orientation::groups(found),
            Artifact::Conclusions(c) => conclusions = Some(c),
            Artifact::Advice(a) => advice = Some(a.as_ref()),
            Artifact::Eq8Readings(r) => eq8_readings = Some(r.clone()),
        }
    }
    let provenance = plan.provenance.as_ref();
    let dataset = m::DatasetInfo {
        source: provenance.map_or("not declared".into(), |p| p.source.as_str().to_string()),
        description: provenance.map_or_else(|| "The dataset folder has no dataset.toml.".to_string(), |p| p.description.clone()),
        notes: provenance.map(|p| p.notes.clone()).unwrap_or_default(),
        generator: provenance.and_then(|p| p.generator.as_ref()).map(|g| m::GeneratorInfo { command: g.command.clone(), input: g.input.clone(), seed: g.seed }),
        peg_trials_source: provenance.and_then(|p| p.peg_trials_source).map(|s| s.as_str().to_string()),
        site_count: plan.sites.len(),
        seating_count: plan.seating_count,
        training_seating_count: plan.training_seating_count,
        scored_seating_count: plan.scored_seating_count,
        trial_count: plan.trial_count,
        excluded: plan
            .excluded
            .iter()
            .map(|e| match e.line {
                Some(line) => format!("{} rep {} ({}), seatings.csv line {line}: left out by [data] exclude = \"{}\"", e.site, e.rep, e.phase, e.entry),
                None => format!("{} rep {} ({}): left out by [data] exclude = \"{}\"", e.site, e.rep, e.phase, e.entry),
            })
            .collect(),
        setup: plan.description.clone(),
    };
    let variants = plan
        .variants
        .iter()
        .zip(&fitted)
        .map(|(v, f)| m::VariantInfo {
            id: v.id.clone(),
            label: v.label.clone(),
            method: f.method(),
            base: v.method.base().map(str::to_string),
            training_sites: v.sites.clone(),
            clusters: match &f.kind {
                FittedKind::Clustering { kernels, .. } => {
                    kernels.iter().map(|k| m::ClusterKernel { center_n: k.center_n, members: k.members.clone(), matrix: k.pose.matrix }).collect()
                }
                _ => Vec::new(),
            },
            matrix: f.pose().map(|p| p.matrix),
            translation_mm: f.pose().map(|p| p.translation_mm),
            rpy_rad: f.pose().map(|p| p.rpy_rad),
            notes: notes(f),
            from_least_squares_mm: match &f.kind {
                FittedKind::Annealing { annealing, .. } => Some(annealing.from_least_squares_translation_mm),
                _ => None,
            },
        })
        .collect();
    let published = plan.published.clone();
    Ok(m::ReportModel {
        experiment: m::ExperimentInfo {
            id: plan.id.clone(),
            title: plan.title.clone(),
            seed: plan.seed,
            confidence: plan.confidence,
            experiment_file: plan.experiment_file.clone(),
            regpipe_version: crate::pipeline::hash::VERSION.to_string(),
        },
        dataset,
        sites: plan.sites.iter().map(|s| m::SiteInfo { id: s.id.clone(), position_n: [s.position.x, s.position.y, s.position.z] }).collect(),
        variants,
        errors: errors.into_iter().flatten().cloned().collect(),
        table1: table1.map(|t| t.rows.clone()).unwrap_or_default(),
        table2: table2.map(|t| t.rows.clone()).unwrap_or_default(),
        table3: table3.map(|t| t.rows.clone()),
        section5: section5.cloned(),
        published,
        paper_check: check.cloned(),
        table3_inputs: table3.map(|t| t.inputs.clone()).unwrap_or_default(),
        table3_model: table3_model.map(|t| t.rows.clone()),
        section5_model: section5_model.cloned(),
        agreement: agreement.cloned(),
        uncertainty: uncertainty.cloned(),
        paired: paired.cloned(),
        heldout: heldout.cloned(),
        like_for_like: like_for_like.cloned(),
        tre: tre.cloned(),
        sweeps,
        residual_fields: fitted
            .iter()
            .filter_map(|f| match &f.kind {
                FittedKind::ResidualField { residual_field } => Some(m::ResidualFieldInfo { variant: f.id.clone(), details: residual_field.clone() }),
                _ => None,
            })
            .collect(),
        flipped,
        ensemble: plan.ensemble.clone(),
        conclusions: conclusions.cloned().ok_or_else(|| {
            StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "report".into(), dependency: super::graph::CONCLUSIONS_ID.into() })
        })?,
        advice: advice.cloned(),
        eq8_readings,
        links,
    })
}

/// A serde unit variant as its serialised name ("student", "welch").
fn serde_plain<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// What each method fitted beyond its matrix, in words for the report.
fn notes(f: &Fitted) -> Vec<String> {
    let mut notes = Vec::new();
    match &f.kind {
        FittedKind::ThreePoint { .. } => {}
        FittedKind::Combinatorial { combinatorial: c, .. } => {
            notes.push(format!(
                "{} triples averaged ({} mean); orthogonality defect of the element-wise mean {:.3e}",
                c.triples_used,
                serde_plain(&c.rotation_mean),
                c.orthogonality_defect
            ));
            for s in &c.skipped_triples {
                notes.push(format!("skipped collinear triple {} (smallest altitude {:.3} mm)", s.sites.join(","), s.altitude_n_mm.min(s.altitude_r_mm)));
            }
        }
        FittedKind::Annealing { annealing: a, .. } => {
            notes.push(format!(
                "cost {:.6} -> {:.6} mm² over {} seatings{} in {} iterations ({} moves accepted); least-squares optimum {:.6} mm²",
                a.initial_cost_mm2,
                a.final_cost_mm2,
                a.seatings,
                // The default reading of eq. (8) is left unsaid, as before `cost_sites` existed.
                if a.parameters.cost_sites.is_base() { String::new() } else { format!(" (cost over {})", a.parameters.cost_sites.describe()) },
                a.iterations,
                a.accepted_moves,
                a.least_squares_cost_mm2
            ));
            notes.push(format!(
                "distance from the least-squares fit: {:.4} mm at the seatings' centroid, {:.3e} rad",
                a.from_least_squares_translation_mm, a.from_least_squares_rotation_rad
            ));
        }
        FittedKind::LeastSquares { least_squares: ls, .. } => {
            notes.push(format!("least-squares cost {:.6} mm² over {} seatings", ls.cost_mm2, ls.seatings));
        }
        FittedKind::ResidualField { residual_field: rf } => {
            notes.push(match rf.field.length_scale_mm {
                Some(length) => format!(
                    "base {}; squared-exponential field over {} training sites, length scale {:.1} mm, noise ratio {:e}; leave-one-out RMS {:.4} mm",
                    rf.base,
                    rf.field.sites.len(),
                    length,
                    rf.field.noise_ratio.unwrap_or(0.0),
                    rf.field.loo_rms_mm
                ),
                None => format!("base {}; leave-one-out chose no field (RMS {:.4} mm): the base map unchanged", rf.base, rf.field.loo_rms_mm),
            });
            notes.push(format!(
                "training-site RMS residual {:.4} mm before the field, {:.4} mm after (in sample)",
                rf.base_training_rms_mm, rf.corrected_training_rms_mm
            ));
        }
        FittedKind::Clustering { kernels, .. } => {
            for k in kernels {
                notes.push(format!(
                    "kernel at ({:.1}, {:.1}, {:.1}) mm: members {}; {} transforms averaged{}",
                    k.center_n[0],
                    k.center_n[1],
                    k.center_n[2],
                    k.members.join(","),
                    k.transforms_averaged,
                    if k.pairs_from_all_sites { " (pairs over all training sites)" } else { "" }
                ));
            }
        }
    }
    notes
}
