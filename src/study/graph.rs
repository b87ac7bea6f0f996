//! The study as pipeline nodes: one registration and one evaluation per variant (an
//! annealing variant's registration depends on its base's), each table, the paper
//! check and the report. Each node declares exactly the data it reads, so editing one
//! seating recomputes only what depends on it.

use crate::data::model::Seating;
use crate::experiment::{MethodPlan, Plan};
use crate::pipeline::PipelineError;
use crate::pipeline::dag::{Dag, Node};
use crate::pipeline::hash::KeyHasher;

#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    Register(usize),
    Evaluate(usize),
    Table1,
    Table2,
    Table3,
    Section5,
    PaperCheck,
    Report,
}

pub fn register_id(variant: &str) -> String {
    format!("register/{variant}")
}

pub fn evaluate_id(variant: &str) -> String {
    format!("evaluate/{variant}")
}

fn hash_seating(h: &mut KeyHasher, s: &Seating) {
    h.text("phase", &s.phase).text("site", &s.site).field("rep", &s.rep.to_le_bytes());
    for v in s.position.iter() {
        h.number("p", *v);
    }
}

/// Digest of the training data of a variant: its sites' N positions and the training
/// seatings at those sites.
fn training_digest(plan: &Plan, variant: usize) -> String {
    let v = &plan.variants[variant];
    let mut h = KeyHasher::new();
    for id in &v.sites {
        if let Some(site) = plan.dataset.site(id) {
            h.text("site", id);
            for c in site.position.iter() {
                h.number("n", *c);
            }
        }
    }
    for s in plan.training_seatings(v) {
        hash_seating(&mut h, s);
    }
    h.finish()
}

/// Digest of what every evaluation reads: all sites and the scored seatings.
fn evaluation_digest(plan: &Plan) -> String {
    let mut h = KeyHasher::new();
    for site in &plan.dataset.sites {
        h.text("site", &site.id);
        for c in site.position.iter() {
            h.number("n", *c);
        }
    }
    for s in plan.scored_seatings() {
        hash_seating(&mut h, s);
    }
    h.finish()
}

fn peg_digest(plan: &Plan) -> String {
    let mut h = KeyHasher::new();
    if let Some(trials) = plan.peg_trials() {
        for t in trials {
            h.text("variant", &t.variant).text("site", &t.site).number("rot", t.rotation_deg).field("rep", &t.rep.to_le_bytes());
            h.field("success", &[t.success as u8]);
        }
    }
    h.finish()
}

fn file_digest(path: Option<&std::path::Path>) -> String {
    match path.and_then(|p| std::fs::read(p).ok()) {
        Some(bytes) => crate::data::sha256_hex(&bytes),
        None => String::new(),
    }
}

fn method_params(plan: &Plan, variant: usize) -> String {
    let v = &plan.variants[variant];
    let mut text = format!("method={};sites={}", v.method.name(), v.sites.join(","));
    match &v.method {
        MethodPlan::ThreePoint | MethodPlan::LeastSquares => {}
        MethodPlan::Combinatorial { min_altitude_mm, rotation_mean } => {
            text += &format!(";min_altitude_mm={:?};rotation_mean={rotation_mean:?}", min_altitude_mm.to_bits());
        }
        MethodPlan::Annealing { base, iterations, cooling_c, step_mm, step_rad } => {
            text += &format!(
                ";base={base};iterations={iterations};cooling_c={};step_mm={};step_rad={};seed={};stream={}",
                cooling_c.to_bits(),
                step_mm.to_bits(),
                step_rad.to_bits(),
                plan.seed,
                v.id
            );
        }
        MethodPlan::Clustering { clusters, restarts } => {
            text += &format!(";clusters={clusters};restarts={restarts};seed={};stream={}", plan.seed, v.id);
        }
    }
    text
}

fn labels(plan: &Plan) -> String {
    plan.variants.iter().map(|v| format!("{}={}", v.id, v.label)).collect::<Vec<_>>().join("\u{1f}")
}

pub fn build(plan: &Plan) -> Result<Dag<NodeKind>, PipelineError> {
    let mut nodes = Vec::new();
    let evaluation = evaluation_digest(plan);
    let selection = |s: &crate::experiment::Selection| format!("{}:{}", s.phase, s.reps.describe());
    for (i, v) in plan.variants.iter().enumerate() {
        let deps = match &v.method {
            MethodPlan::Annealing { base, .. } => vec![register_id(base)],
            _ => Vec::new(),
        };
        nodes.push(Node {
            id: register_id(&v.id),
            kind: NodeKind::Register(i),
            deps,
            params: format!("{};registration={}", method_params(plan, i), selection(&plan.registration)),
            inputs: training_digest(plan, i),
        });
        nodes.push(Node {
            id: evaluate_id(&v.id),
            kind: NodeKind::Evaluate(i),
            deps: vec![register_id(&v.id)],
            params: format!("evaluation={}", selection(&plan.evaluation)),
            inputs: evaluation.clone(),
        });
    }
    let all_evaluations: Vec<String> = plan.variants.iter().map(|v| evaluate_id(&v.id)).collect();
    let confidence = format!("confidence={}", plan.confidence.to_bits());
    nodes.push(Node {
        id: "table1".into(),
        kind: NodeKind::Table1,
        deps: all_evaluations.clone(),
        params: format!("{confidence};labels={}", labels(plan)),
        inputs: String::new(),
    });
    nodes.push(Node {
        id: "table2".into(),
        kind: NodeKind::Table2,
        deps: all_evaluations.clone(),
        params: format!("{confidence};labels={};order={}", labels(plan), plan.table2_order.join(",")),
        inputs: String::new(),
    });
    let mut report_deps: Vec<String> = plan.variants.iter().flat_map(|v| [register_id(&v.id), evaluate_id(&v.id)]).collect();
    report_deps.extend(["table1".to_string(), "table2".to_string()]);
    if plan.dataset.peg_trials.is_some() {
        nodes.push(Node {
            id: "table3".into(),
            kind: NodeKind::Table3,
            deps: all_evaluations,
            params: format!("{confidence};labels={}", labels(plan)),
            inputs: peg_digest(plan),
        });
        nodes.push(Node { id: "section5".into(), kind: NodeKind::Section5, deps: vec!["table3".into()], params: confidence.clone(), inputs: String::new() });
        report_deps.extend(["table3".to_string(), "section5".to_string()]);
    }
    if plan.published.is_some() {
        nodes.push(Node {
            id: "paper-check".into(),
            kind: NodeKind::PaperCheck,
            deps: Vec::new(),
            params: String::new(),
            inputs: file_digest(plan.published.as_deref()),
        });
        report_deps.push("paper-check".into());
    }
    let provenance = file_digest(Some(&plan.dataset.dir.join("dataset.toml")));
    nodes.push(Node {
        id: "report".into(),
        kind: NodeKind::Report,
        deps: report_deps,
        params: format!("id={};title={};seed={};file={}", plan.id, plan.title, plan.seed, plan.file.display()),
        inputs: format!("{provenance}:{}", file_digest(plan.published.as_deref())),
    });
    Dag::new(nodes)
}
