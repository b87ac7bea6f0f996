//! HTML: one self-contained page in the report's style (its stylesheet inlined), each
//! table with differences as old and new side by side, the changed cells marked.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::{Comparison, DiffKind, Difference, show};
// Every text here comes from the folders' JSON: escaped wherever it is rendered, as every
// page regpipe writes escapes its own.
use crate::html::{REPORT_CSS, escape as esc};

fn value(d: &Difference, new: bool) -> String {
    let v = if new { d.new.as_ref() } else { d.old.as_ref() };
    match (d.field.is_some(), v) {
        (_, Some(v)) => esc(&show(Some(v))),
        (false, None) if new == (d.kind == DiffKind::Added) => {
            format!("({} {})", if d.row.is_some() { "row" } else { "table" }, if new { "added" } else { "removed" })
        }
        _ => "—".into(),
    }
}

pub fn render(c: &Comparison) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>regpipe diff</title>\n<style>\n{REPORT_CSS}\ntd.changed {{ background: #fde2a8; font-weight: bold; }}\n</style>\n</head>\n<body>\n<h1>regpipe diff</h1>\n<p class=\"meta\">old: {}</p>\n<p class=\"meta\">new: {}</p>\n",
        esc(&c.old.describe()),
        esc(&c.new.describe())
    );
    if c.differences.is_empty() {
        out.push_str("<p>no differences</p>\n</body>\n</html>\n");
        return out;
    }
    let mut by_table: BTreeMap<&str, Vec<&Difference>> = BTreeMap::new();
    for d in &c.differences {
        by_table.entry(d.table.as_str()).or_default().push(d);
    }
    for (table, diffs) in by_table {
        let _ = write!(
            out,
            "<h2>{}</h2>\n<table class=\"data\">\n<thead><tr><th>row</th><th>field</th><th class=\"num\">old</th><th class=\"num\">new</th><th class=\"num\">Δ</th><th>uncertainty</th></tr></thead>\n<tbody>\n",
            esc(table)
        );
        for d in diffs {
            let old_class = if d.kind == DiffKind::Added { "num" } else { "num changed" };
            let new_class = if d.kind == DiffKind::Removed { "num" } else { "num changed" };
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td class=\"{old_class}\">{}</td><td class=\"{new_class}\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                esc(d.row.as_deref().unwrap_or("")),
                esc(d.field.as_deref().unwrap_or("")),
                value(d, false),
                value(d, true),
                d.delta().map(|x| format!("{x:+}")).unwrap_or_default(),
                d.uncertainty.as_ref().map(|u| esc(&u.describe())).unwrap_or_default(),
            );
        }
        out.push_str("</tbody>\n</table>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}
