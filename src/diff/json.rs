//! JSON for scripts: `{"old", "new", "counts", "inputs", "poses", "differences"}`, every
//! change, in the comparison's order.

use serde_json::{Value, json};

use super::{Comparison, DiffKind};

fn kind(k: DiffKind) -> &'static str {
    match k {
        DiffKind::Changed => "changed",
        DiffKind::Added => "added",
        DiffKind::Removed => "removed",
    }
}

pub fn render(c: &Comparison) -> String {
    let inputs: Vec<Value> =
        c.inputs.iter().map(|i| json!({"path": i.path, "kind": kind(i.kind()), "old_sha256": i.old_sha256, "new_sha256": i.new_sha256})).collect();
    let poses: Vec<Value> = c
        .poses
        .iter()
        .map(|p| {
            json!({
                "variant": p.variant,
                "part": p.part,
                "kind": kind(p.kind),
                "translation_mm": p.translation_mm,
                "rotation_mrad": p.rotation_mrad,
            })
        })
        .collect();
    let differences: Vec<Value> = c
        .differences
        .iter()
        .map(|d| {
            json!({
                "table": d.table,
                "row": d.row,
                "field": d.field,
                "kind": kind(d.kind),
                "group": d.group(),
                "old": d.old,
                "new": d.new,
                "within_uncertainty": d.uncertainty.as_ref().map(|u| u.within()),
            })
        })
        .collect();
    let doc = json!({"old": c.old, "new": c.new, "counts": c.counts(), "inputs": inputs, "poses": poses, "differences": differences});
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}
