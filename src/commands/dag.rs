//! `regpipe dag <experiment.toml>`: the pipeline's nodes, their dependencies and which
//! would run, and why; as text or as Graphviz DOT.

use std::fmt::Write;
use std::path::Path;

use crate::error::Error;
use crate::experiment::load_plan;
use crate::pipeline::cache::Cache;
use crate::pipeline::staleness::{Freshness, freshness};
use crate::study::graph;
use crate::study::workspace::cache_dir;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DagFormat {
    Text,
    Dot,
}

pub fn run(experiment: &Path, format: DagFormat) -> Result<String, Error> {
    let plan = load_plan(experiment)?;
    let dag = graph::build(&plan)?;
    let cache = Cache::new(cache_dir(&plan));
    let states: Vec<Freshness> = (0..dag.nodes.len()).map(|i| freshness(&dag, &cache, i)).collect();
    let mut out = String::new();
    match format {
        DagFormat::Text => {
            let stale = states.iter().filter(|s| matches!(s, Freshness::Stale(_))).count();
            let _ = writeln!(out, "{}: {} nodes, {} stale (cache {})", plan.id, dag.nodes.len(), stale, cache.dir().display());
            let width = dag.nodes.iter().map(|n| n.id.len()).max().unwrap_or(0);
            for level in &dag.levels {
                for &i in level {
                    let node = &dag.nodes[i];
                    let state = match &states[i] {
                        Freshness::Fresh => "fresh".to_string(),
                        Freshness::Stale(why) => format!("STALE: {why}"),
                    };
                    let deps = if node.deps.is_empty() { "-".to_string() } else { node.deps.join(", ") };
                    let _ = writeln!(out, "{:<width$}  {state}\n{:<width$}    <- {deps}", node.id, "");
                }
            }
        }
        DagFormat::Dot => {
            let _ = writeln!(out, "digraph \"{}\" {{\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];", escape_dot(&plan.id));
            for (i, node) in dag.nodes.iter().enumerate() {
                let style = match &states[i] {
                    Freshness::Fresh => "style=solid".to_string(),
                    Freshness::Stale(why) => format!("style=dashed, tooltip=\"{}\"", escape_dot(why)),
                };
                let _ = writeln!(out, "  \"{}\" [{style}];", escape_dot(&node.id));
            }
            for node in &dag.nodes {
                for dep in &node.deps {
                    let _ = writeln!(out, "  \"{}\" -> \"{}\";", escape_dot(dep), escape_dot(&node.id));
                }
            }
            out.push_str("}\n");
        }
    }
    Ok(out)
}

fn escape_dot(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}
