//! The report node: the report model filled in from the plan and the other nodes'
//! results, then rendered.

use super::artifact::Artifact;
use crate::error::Error;
use super::graph::ReportInput;
use crate::registration::Fitted;
use crate::report::model as m;
use crate::tables::{self, CheckValue};

pub fn render(plan: &ReportInput, inputs: &[&Artifact]) -> Result<Artifact, Error> {
    let model = model(plan, inputs)?;
    Ok(Artifact::Report(crate::report::render(&model)?))
}

pub fn model(plan: &ReportInput, inputs: &[&Artifact]) -> Result<m::ReportModel, Error> {
    let mut fitted: Vec<&Fitted> = Vec::new();
    let mut errors = Vec::new();
    let (mut table1, mut table2, mut table3, mut section5, mut check) = (None, None, None, None, None);
    for a in inputs {
        match a {
            Artifact::Registration(f) => fitted.push(f),
            Artifact::Errors(rows) => errors.push(rows),
            Artifact::Table1(t) => table1 = Some(t),
            Artifact::Table2(t) => table2 = Some(t),
            Artifact::Table3(t) => table3 = Some(t),
            Artifact::Section5(t) => section5 = Some(t),
            Artifact::PaperCheck(c) => check = Some(c),
            Artifact::Report(_) => {}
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
        trial_count: plan.trial_count,
        setup: plan.description.clone(),
    };
    let variants = plan
        .variants
        .iter()
        .zip(&fitted)
        .map(|(v, f)| m::VariantInfo {
            id: v.id.clone(),
            label: v.label.clone(),
            method: v.method.name().to_string(),
            base: v.method.base().map(str::to_string),
            training_sites: v.sites.clone(),
            clusters: f
                .kernels
                .iter()
                .flatten()
                .map(|k| m::ClusterKernel { center_n: k.center_n, members: k.members.clone(), matrix: k.pose.matrix })
                .collect(),
            matrix: f.pose.as_ref().map(|p| p.matrix),
            translation_mm: f.pose.as_ref().map(|p| p.translation_mm),
            rpy_rad: f.pose.as_ref().map(|p| p.rpy_rad),
            notes: notes(f),
        })
        .collect();
    let errors = errors
        .iter()
        .zip(&plan.variants)
        .map(|(rows, v)| m::VariantErrors {
            variant: v.id.clone(),
            rows: rows
                .iter()
                .map(|r| m::ErrorRow { site: r.site.clone(), rep: r.rep, e_mm: r.e_mm, distance_mm: r.distance_mm, mapped_n: Some(r.mapped_mm) })
                .collect(),
        })
        .collect();
    let table1 = table1
        .map(|t| {
            t.rows
                .iter()
                .map(|r| m::Table1Row { variant: r.variant.clone(), label: r.label.clone(), n: r.n, r: r.r, p: r.p, significant: r.significant, reason: r.reason.clone() })
                .collect()
        })
        .unwrap_or_default();
    let table2 = table2
        .map(|t| {
            t.rows
                .iter()
                .map(|r| m::Table2Row {
                    variant: r.variant.clone(),
                    label: r.label.clone(),
                    n: r.n,
                    mean_mm: r.mean_mm,
                    variance_mm2: r.variance_mm2,
                    ks_statistic: r.ks_statistic,
                    ks_p: r.ks_p,
                    ks_significant: r.ks_significant.unwrap_or(false),
                    levene_statistic: r.levene_statistic,
                    levene_p: r.levene_p,
                    variance_significant: r.variance_significant.unwrap_or(false),
                    t_test: r.t_test.map(|k| serde_plain(&k)),
                    t_statistic: r.t_statistic,
                    t_p: r.t_p,
                    mean_significant: r.mean_significant.unwrap_or(false),
                    reason: r.reason.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    let table3 = table3.map(|t| {
        t.rows
            .iter()
            .map(|r| m::Table3Row {
                variant: r.variant.clone(),
                label: r.label.clone(),
                trials: r.trials,
                successes: r.successes,
                mean_mm: r.mean_mm,
                max_mm: r.max_mm,
                ps: r.ps,
                ps_display: r.ps_display.clone(),
                conover_p: r.conover_p,
                significant: r.significant.unwrap_or(false),
            })
            .collect()
    });
    let section5 = section5.map(|s| m::Section5 {
        r_max_error: s.r_max_error,
        p_max_error: s.p_max_error,
        r_mean_error: s.r_mean_error,
        p_mean_error: s.p_mean_error,
        reason: s.reason.clone(),
    });
    let published = plan.published.as_ref().map(|p| published(p, check));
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
        errors,
        table1,
        table2,
        table3,
        section5,
        published,
    })
}

/// A serde unit variant as its serialised name ("student", "welch").
fn serde_plain<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// What each method fitted beyond its matrix, in words for the report.
fn notes(f: &Fitted) -> Vec<String> {
    let mut notes = Vec::new();
    if let Some(c) = &f.combinatorial {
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
    if let Some(a) = &f.annealing {
        notes.push(format!(
            "cost {:.6} -> {:.6} mm² over {} seatings in {} iterations ({} moves accepted); least-squares optimum {:.6} mm²",
            a.initial_cost_mm2, a.final_cost_mm2, a.seatings, a.iterations, a.accepted_moves, a.least_squares_cost_mm2
        ));
        notes.push(format!(
            "distance from the least-squares fit: {:.4} mm at the seatings' centroid, {:.3e} rad",
            a.from_least_squares_translation_mm, a.from_least_squares_rotation_rad
        ));
    }
    if let Some(ls) = &f.least_squares {
        notes.push(format!("least-squares cost {:.6} mm² over {} seatings", ls.cost_mm2, ls.seatings));
    }
    for k in f.kernels.iter().flatten() {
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
    notes
}

fn text(v: &CheckValue) -> String {
    match v {
        CheckValue::Number(x) => format!("{x:.3}"),
        CheckValue::Flag(b) => if *b { "*".into() } else { "-".into() },
        CheckValue::Text(t) => t.clone(),
        CheckValue::Missing(_) => "n/a".into(),
    }
}

fn published(p: &tables::Published, check: Option<&tables::PaperCheck>) -> m::Published {
    let t1 = &p.table1;
    let t2 = &p.table2;
    let t3 = &p.table3;
    m::Published {
        confidence: p.confidence,
        table1: (0..t1.order.len())
            .map(|i| m::PublishedTable1Row { label: t1.order[i].clone(), r: t1.r[i], p: t1.p[i], significant: t1.significant[i] })
            .collect(),
        table2: (0..t2.order.len())
            .map(|i| m::PublishedTable2Row {
                label: t2.order[i].clone(),
                ks_p: t2.ks_p[i],
                ks_significant: t2.ks_significant[i],
                mean_mm: t2.mean_mm[i],
                mean_significant: t2.mean_significant[i],
                variance_mm2: t2.variance_mm2[i],
                variance_significant: t2.variance_significant[i],
            })
            .collect(),
        table3: (0..t3.order.len())
            .map(|i| m::PublishedTable3Row { label: t3.order[i].clone(), mean_mm: t3.mean_mm[i], max_mm: t3.max_mm[i], ps: t3.ps[i], significant: t3.ps_significant[i] })
            .collect(),
        section5: Some(m::PublishedSection5 {
            r_max_error: p.section5.r_max_error,
            p_max_error: p.section5.p_max_error,
            r_mean_error: p.section5.r_mean_error,
            p_mean_error: p.section5.p_mean_error,
        }),
        checks: check
            .map(|c| c.checks.iter().map(|k| m::PaperCheck { name: k.name.clone(), published: text(&k.published), computed: text(&k.computed), ok: k.ok }).collect())
            .unwrap_or_default(),
    }
}
