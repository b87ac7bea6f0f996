//! HTML: one self-contained page in the report's style (its stylesheet inlined): the count
//! line, the changed inputs, the moved poses, then the verdict and advice changes and those
//! outside the run's own uncertainty, then every other table with differences, old and new
//! side by side, the changed cells marked.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::{Comparison, DiffKind, Difference, Group, amount, show};
use crate::diff::text::short_hash;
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
    let _ = writeln!(out, "<p><strong>{}</strong></p>", esc(&c.count_line()));
    if c.is_empty() {
        out.push_str("</body>\n</html>\n");
        return out;
    }
    if !c.inputs.is_empty() {
        out.push_str("<h2>Changed input files</h2>\n<ul>\n");
        for i in &c.inputs {
            let what = match (&i.old_sha256, &i.new_sha256) {
                (Some(o), Some(n)) => format!("sha256 {} → {}", esc(&short_hash(o)), esc(&short_hash(n))),
                (Some(_), None) => "removed".into(),
                (None, _) => "added".into(),
            };
            let _ = writeln!(out, "<li><code>{}</code>: {what}</li>", esc(&i.path));
        }
        out.push_str("</ul>\n");
    }
    if !c.poses.is_empty() {
        out.push_str("<h2>Poses</h2>\n<table class=\"data\">\n<thead><tr><th>variant</th><th>change</th><th class=\"num\">translation (mm)</th><th class=\"num\">rotation (mrad)</th></tr></thead>\n<tbody>\n");
        for p in &c.poses {
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td class=\"num changed\">{}</td><td class=\"num changed\">{}</td></tr>",
                esc(&p.location()),
                kind(p.kind),
                p.translation_mm.map(amount).unwrap_or_default(),
                p.rotation_mrad.map(amount).unwrap_or_default()
            );
        }
        out.push_str("</tbody>\n</table>\n");
    }
    for group in [Group::VerdictOrAdvice, Group::OutsideUncertainty] {
        let diffs: Vec<&Difference> = c.differences.iter().filter(|d| d.group() == group).collect();
        if !diffs.is_empty() {
            table(&mut out, group.heading(), &diffs, true);
        }
    }
    let mut by_table: BTreeMap<&str, Vec<&Difference>> = BTreeMap::new();
    for d in c.differences.iter().filter(|d| d.group() == Group::Other) {
        by_table.entry(d.table.as_str()).or_default().push(d);
    }
    for (name, diffs) in by_table {
        table(&mut out, name, &diffs, false);
    }
    out.push_str("</body>\n</html>\n");
    out
}

fn kind(k: DiffKind) -> &'static str {
    match k {
        DiffKind::Changed => "changed",
        DiffKind::Added => "added",
        DiffKind::Removed => "removed",
    }
}

/// One section of differences; a group's section names each row's table too.
fn table(out: &mut String, heading: &str, diffs: &[&Difference], with_table: bool) {
    let table_th = if with_table { "<th>table</th>" } else { "" };
    let _ = write!(
        out,
        "<h2>{}</h2>\n<table class=\"data\">\n<thead><tr>{table_th}<th>row</th><th>field</th><th class=\"num\">old</th><th class=\"num\">new</th><th class=\"num\">Δ</th><th>uncertainty</th></tr></thead>\n<tbody>\n",
        esc(heading)
    );
    for d in diffs {
        let old_class = if d.kind == DiffKind::Added { "num" } else { "num changed" };
        let new_class = if d.kind == DiffKind::Removed { "num" } else { "num changed" };
        let table_td = if with_table { format!("<td>{}</td>", esc(&d.table)) } else { String::new() };
        let _ = writeln!(
            out,
            "<tr>{table_td}<td>{}</td><td>{}</td><td class=\"{old_class}\">{}</td><td class=\"{new_class}\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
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
