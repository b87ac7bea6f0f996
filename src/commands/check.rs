//! `regpipe check <experiment.toml>`: validate the experiment and its dataset, print a
//! short summary of the resolved plan.

use std::fmt::Write;
use std::path::Path;

use crate::error::Error;
use crate::experiment::{MethodPlan, Plan, load_plan};
use crate::registration::orientation::{FlippedFit, groups, judge};
use crate::registration::{LeastSquares, Registration, TrainingSeating};
use crate::study::graph::orientation_variant;

/// Resolves the plan (its warnings, outlier seatings and any upside-down fit on standard
/// error) and returns
/// its summary.
pub fn run(experiment: &Path) -> Result<String, Error> {
    let plan = load_plan(experiment)?;
    for warning in &plan.dataset.warnings {
        eprintln!("warning: {warning}");
    }
    for outlier in plan.outliers() {
        eprintln!("warning: {}: {}", plan.dataset.dir.display(), outlier.describe(plan.outlier_mad));
    }
    for group in groups(&flipped_least_squares(&plan)) {
        eprintln!("warning: in the least-squares fit of each variant's training seatings, {}", group.sentence());
    }
    Ok(summary(&plan))
}

/// `check` fits nothing else: a least-squares fit of each variant's training seatings is
/// cheap and, for a mirrored site file, flipped like every method's. A variant whose
/// seatings cannot be fitted is left to `run`, which says why.
pub fn flipped_least_squares(plan: &Plan) -> Vec<FlippedFit> {
    plan.variants
        .iter()
        .filter_map(|v| {
            let training: Vec<_> = plan.training_seatings(v).cloned().collect();
            let seatings = TrainingSeating::collect(&v.sites, &plan.dataset.sites, &training).ok()?;
            let matrix = LeastSquares::fit(&seatings).ok()?.matrix()?;
            judge(&orientation_variant(plan, v), &[matrix], plan.board_up)
        })
        .collect()
}

/// The plan in a few lines: dataset, selections, variants with method and training sites.
pub fn summary(plan: &Plan) -> String {
    let mut out = String::new();
    let d = &plan.dataset;
    let _ = writeln!(out, "experiment {} \"{}\" (seed {}, confidence {})", plan.id, plan.title, plan.seed, plan.confidence);
    let _ = writeln!(
        out,
        "dataset {} ({}): {} sites, {} seatings, {}",
        d.dir.display(),
        d.provenance.as_ref().map_or("provenance not declared: no dataset.toml", |p| p.source.as_str()),
        d.sites.len(),
        d.seatings.len(),
        match &d.peg_trials {
            Some(t) => format!("{} peg trials", t.len()),
            None => "no peg trials".into(),
        }
    );
    for (name, selection) in [("registration", &plan.registration), ("evaluation", &plan.evaluation)] {
        let count = d.seatings.iter().filter(|s| selection.selects(s)).count();
        let _ = writeln!(out, "{name}: phase {}, reps {} ({count} seatings)", selection.phase, selection.reps.describe());
    }
    let _ = writeln!(out, "variants ({}):", plan.variants.len());
    let width = plan.variants.iter().map(|v| v.id.len()).max().unwrap_or(0);
    for v in &plan.variants {
        let method = match &v.method {
            MethodPlan::ThreePoint | MethodPlan::LeastSquares => v.method.name().to_string(),
            MethodPlan::Combinatorial(p) => format!("combinatorial ({:?} mean, min altitude {} mm)", p.rotation_mean, p.min_altitude_mm).to_lowercase(),
            MethodPlan::Annealing { base, parameters } => {
                format!("annealing (base {base}, {} iterations, cost over {})", parameters.iterations, parameters.cost_sites.describe())
            }
            MethodPlan::Clustering(p) => format!("clustering (k = {}, {} restarts)", p.k, p.restarts),
            MethodPlan::ResidualField { base } => format!("residual-field (base {base})"),
        };
        let training = plan.training_seatings(v).count();
        let _ = writeln!(out, "  {:<width$}  {method}; sites {} ({training} training seatings)", v.id, v.sites.join(","));
    }
    let _ = writeln!(out, "table II order: {}", plan.table2_order.join(", "));
    let _ = writeln!(out, "scored seatings: {}", plan.scored_seatings().count());
    out
}
