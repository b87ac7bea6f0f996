//! Markdown: the header as a paragraph and a table (for pull requests and
//! `GITHUB_STEP_SUMMARY`).

use std::fmt::Write;

use super::{Comparison, DiffKind, show};

/// Cells are input text: a `|` or a newline would break the table.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

pub fn render(c: &Comparison) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "**regpipe diff**: old {}; new {}\n", cell(&c.old.describe()), cell(&c.new.describe()));
    if c.differences.is_empty() {
        out.push_str("no differences\n");
        return out;
    }
    out.push_str("| table | row | field | change | old | new | Δ | uncertainty |\n|---|---|---|---|---|---|---|---|\n");
    for d in &c.differences {
        let kind = match d.kind {
            DiffKind::Changed => "changed",
            DiffKind::Added => "added",
            DiffKind::Removed => "removed",
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {kind} | {} | {} | {} | {} |",
            cell(&d.table),
            cell(d.row.as_deref().unwrap_or("")),
            cell(d.field.as_deref().unwrap_or("")),
            cell(&if d.old.is_some() { show(d.old.as_ref()) } else { String::new() }),
            cell(&if d.new.is_some() { show(d.new.as_ref()) } else { String::new() }),
            d.delta().map(|x| format!("{x:+}")).unwrap_or_default(),
            d.uncertainty.as_ref().map(|u| u.describe()).unwrap_or_default(),
        );
    }
    out
}
