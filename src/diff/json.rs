//! JSON: `{"old", "new", "differences": [...]}` for scripts.

use serde_json::{Value, json};

use super::{Comparison, DiffKind};

pub fn render(c: &Comparison) -> String {
    let differences: Vec<Value> = c
        .differences
        .iter()
        .map(|d| {
            json!({
                "table": d.table,
                "row": d.row,
                "field": d.field,
                "kind": match d.kind { DiffKind::Changed => "changed", DiffKind::Added => "added", DiffKind::Removed => "removed" },
                "old": d.old,
                "new": d.new,
                "within_uncertainty": d.uncertainty.as_ref().map(|u| u.within()),
            })
        })
        .collect();
    let doc = json!({"old": c.old, "new": c.new, "differences": differences});
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}
