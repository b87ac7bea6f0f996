//! `regpipe export`: one variant's registration, computed through the same pipeline as
//! `regpipe run` (same nodes, same keys, same cache), but only the nodes that
//! variant's registration depends on.

use std::path::Path;

use super::artifact::Artifact;
use super::error::StudyError;
use super::workspace::{cache_dir, worker_pool};
use super::{compute, graph};
use crate::experiment::{ExperimentError, MethodPlan, Plan, PlanOptions, VariantPlan, load_plan_with};
use crate::pipeline::cache::Cache;
use crate::pipeline::dag::{Dag, Node};
use crate::pipeline::executor::execute;
use crate::pipeline::lock::{RunLock, Wait};
use crate::registration::export::{ExportFormat, FrameNames, render, render_link};
use crate::registration::orientation::{groups, judge, transforms};
use crate::registration::scale::ScaleMismatch;
use crate::registration::{Fitted, FittedKind, RegistrationError};

/// What `export` prints: one variant's registration, or one robot-to-robot link.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ExportTarget {
    Variant(String),
    Link(String),
}

#[derive(Debug, Clone)]
pub struct ExportOptions {
    pub target: ExportTarget,
    pub format: ExportFormat,
    /// Overrides the experiment file's `[cell] frames`.
    pub frames: Option<FrameNames>,
    pub jobs: Option<usize>,
    /// Export a variant judged upside down (with a warning) instead of refusing it.
    pub accept_flipped: bool,
    /// Export although a training set fails the unit check (with a warning).
    pub accept_scale: bool,
}

/// What `export` printed: the transform's text, and warnings for stderr.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    pub text: String,
    pub warnings: Vec<String>,
}

/// `--frames breadboard,base`: two frame names separated by a comma.
pub fn parse_frames(text: &str) -> Result<FrameNames, RegistrationError> {
    match text.split(',').map(str::trim).collect::<Vec<_>>()[..] {
        [breadboard, robot_base] if !breadboard.is_empty() && !robot_base.is_empty() => {
            Ok(FrameNames { breadboard: breadboard.to_string(), robot_base: robot_base.to_string() })
        }
        _ => Err(RegistrationError::InvalidParameter {
            name: "--frames",
            value: format!("{text:?}"),
            expected: "two frame names separated by a comma, breadboard first (e.g. breadboard,base)",
        }),
    }
}

/// The variant of `plan` named `id`, if it is one transform; else why not.
pub fn exportable<'a>(plan: &'a Plan, id: &str) -> Result<&'a VariantPlan, RegistrationError> {
    let Some(variant) = plan.variants.iter().find(|v| v.id == id) else {
        return Err(RegistrationError::UnknownVariant {
            file: plan.file.display().to_string(),
            variant: id.to_string(),
            known: format!(
                "{}{}",
                plan.variants.iter().map(|v| v.id.as_str()).collect::<Vec<_>>().join(", "),
                crate::suggest::did_you_mean(id, plan.variants.iter().map(|v| v.id.as_str()))
            ),
        });
    };
    let report = format!("reports/{}/registrations.json", plan.id);
    let reason = match &variant.method {
        MethodPlan::Clustering(p) => format!(
            "it maps each target with the transform of the kernel nearest to that target ({} kernels), so no single pose describes it; \
             {report} (written by `regpipe run`) lists every kernel's center_n, matrix, quaternion_wxyz and ur_pose",
            p.k
        ),
        MethodPlan::ResidualField { base } => format!(
            "it adds a smooth correction field in N to the transform of `{base}`, so no single pose describes it; {report} (written by \
             `regpipe run`) carries the base pose and the field (training points, weights, kernel, length scale and its formula); \
             `--variant {base}` exports the base alone"
        ),
        _ => return Ok(variant),
    };
    Err(RegistrationError::NotOneTransform { variant: variant.id.clone(), method: variant.method.name(), reason })
}

/// The nodes `target` depends on (itself included), in graph order.
fn ancestors(dag: &Dag<graph::NodeInput>, target: usize) -> Vec<Node<graph::NodeInput>> {
    let mut keep = vec![false; dag.nodes.len()];
    let mut stack = vec![target];
    while let Some(i) = stack.pop() {
        if !keep[i] {
            keep[i] = true;
            stack.extend(&dag.deps[i]);
        }
    }
    dag.nodes.iter().zip(keep).filter(|(_, k)| *k).map(|(n, _)| n.clone()).collect()
}

/// Node `id` of `nodes`, from the cache or computed (and cached) with what it depends on.
fn computed(plan: &Plan, nodes: Vec<Node<graph::NodeInput>>, id: &str, jobs: Option<usize>) -> Result<Artifact, StudyError> {
    let cache = Cache::new(cache_dir(plan));
    let _lock = RunLock::acquire(&cache.dir().join("run.lock"), Wait::Up(None), |holder| {
        eprintln!("waiting for another regpipe run of {} ({holder}) to finish...", plan.id);
    })?;
    let dag = Dag::new(nodes)?;
    let missing = || StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "export".into(), dependency: id.to_string() });
    let target = dag.nodes.iter().position(|n| n.id == id).ok_or_else(missing)?;
    // The sub-graph keeps every upstream node, so each node's key is the one `run` uses.
    let sub = Dag::new(ancestors(&dag, target))?;
    let pool = worker_pool(jobs)?;
    let results = pool.install(|| execute(&sub, &cache, false, compute::compute, &|_, _, _| {}))?;
    let position = sub.nodes.iter().position(|n| n.id == id).ok_or_else(missing)?;
    results.into_iter().nth(position).map(|o| o.value).ok_or_else(missing)
}

/// The fitted registration of `variant`, from the cache or computed (and cached).
pub fn fitted_variant(plan: &Plan, variant: &str, jobs: Option<usize>) -> Result<Fitted, StudyError> {
    // The fits alone: the same nodes and keys as `run`'s, without the report's inputs
    // (an ensemble's summary.json) that a pose does not depend on.
    match computed(plan, graph::fit_nodes(plan), &graph::register_id(variant), jobs)? {
        Artifact::Registration(fitted) => Ok(*fitted),
        _ => Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "export".into(), dependency: graph::register_id(variant) })),
    }
}

/// `regpipe export EXP --link ID`: the link's transform, the second robot's base frame
/// from the first's; frames from `--frames FROM,TO` or `[cell.frames] robots`.
fn export_link(plan: &Plan, id: &str, options: &ExportOptions) -> Result<Exported, StudyError> {
    let Some(link) = plan.links.iter().find(|l| l.id == id) else {
        let known: Vec<&str> = plan.links.iter().map(|l| l.id.as_str()).collect();
        return Err(RegistrationError::InvalidParameter {
            name: "--link",
            value: format!("`{id}` ({})", plan.file.display()),
            expected: if known.is_empty() { "a [[link]] id; the experiment file has none" } else { "a [[link]] id of the experiment file" },
        }
        .into());
    };
    let mut nodes = graph::fit_nodes(plan);
    let input = graph::link_input(plan, link)
        .ok_or_else(|| StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "export".into(), dependency: graph::link_id(id) }))?;
    let (from_robot, to_robot) = (input.from.robot.clone(), input.to.robot.clone());
    nodes.push(Node {
        id: graph::link_id(id),
        input: graph::NodeInput::Link(Box::new(input)),
        deps: vec![graph::register_id(&link.from), graph::register_id(&link.to)],
    });
    let Artifact::Link(computed_link) = computed(plan, nodes, &graph::link_id(id), options.jobs)? else {
        return Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "export".into(), dependency: graph::link_id(id) }));
    };
    let (from, to) = match &options.frames {
        Some(f) => (f.breadboard.clone(), f.robot_base.clone()),
        None => (plan.robot_frame(&from_robot), plan.robot_frame(&to_robot)),
    };
    let warnings = if computed_link.both_flipped {
        vec![format!("link `{id}`: both registrations are upside down by the same site file; their composition, exported here, is a proper rigid map")]
    } else {
        Vec::new()
    };
    Ok(Exported { text: render_link(id, &computed_link.h(), options.format, &from, &to)?, warnings })
}

/// `regpipe export <experiment.toml> --variant ID --format F [--frames N,R]`.
pub fn export(experiment: &Path, options: &ExportOptions) -> Result<Exported, StudyError> {
    let plan = match load_plan_with(experiment, PlanOptions { accept_scale: options.accept_scale, ..PlanOptions::default() }) {
        Err(ExperimentError::Scale(mismatch)) => {
            let hint = "To export anyway (the pose is then fitted to the numbers as they are), pass --accept-scale.";
            return Err(ExperimentError::from(ScaleMismatch { hint: Some(hint.into()), ..*mismatch }).into());
        }
        other => other?,
    };
    let variant_id = match &options.target {
        ExportTarget::Variant(v) => v,
        ExportTarget::Link(link) => return export_link(&plan, link, options),
    };
    let variant = exportable(&plan, variant_id)?;
    let frames = options.frames.clone().unwrap_or_else(|| plan.frames.clone());
    let fitted = fitted_variant(&plan, &variant.id, options.jobs)?;
    let pose = fitted.pose().ok_or_else(|| RegistrationError::NotOneTransform {
        variant: variant.id.clone(),
        method: fitted.method().as_str(),
        reason: "its fit has no single matrix".into(),
    })?;
    let matrix = pose.to_matrix();
    // One warning, the rest counted: every training set is off the same way.
    let mut warnings: Vec<String> = plan
        .scale_mismatches
        .first()
        .map(|m| format!("exported with --accept-scale although {}", ScaleMismatch { others: plan.scale_mismatches.len() - 1, ..m.clone() }))
        .into_iter()
        .collect();
    let judged = judge(&graph::orientation_variant(&plan, variant), &transforms(&fitted), plan.board_up);
    if let Some(group) = groups(judged.as_slice()).first() {
        if !options.accept_flipped {
            return Err(RegistrationError::Flipped { variant: variant.id.clone(), finding: group.sentence() }.into());
        }
        warnings.push(format!("exported with --accept-flipped although {}", group.sentence()));
    }
    if let FittedKind::Combinatorial { combinatorial: c, .. } = &fitted.kind {
        let defect = crate::geometry::orthogonality_defect(&crate::geometry::rotation_part(&matrix));
        if defect > crate::geometry::EXACT_ROTATION_DEFECT {
            warnings.push(format!(
                "variant `{}` is an element-wise mean ({} triples): its 3x3 block is not a rotation (orthogonality defect {defect:.3e}); \
                 the exported pose is its nearest rotation, which maps points slightly differently from the matrix the report scores",
                variant.id, c.triples_used
            ));
        }
    }
    Ok(Exported { text: render(&variant.id, &matrix, options.format, &frames)?, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_two_names() {
        assert_eq!(parse_frames("table, ur5_base_link").unwrap(), FrameNames { breadboard: "table".into(), robot_base: "ur5_base_link".into() });
        for bad in ["table", "a,b,c", ",base", "board,"] {
            assert!(matches!(parse_frames(bad), Err(RegistrationError::InvalidParameter { .. })), "{bad}");
        }
    }
}
