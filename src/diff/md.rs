//! Markdown (for pull requests and `GITHUB_STEP_SUMMARY`): the header and the count line as
//! paragraphs, then the changed inputs, a table of the moved poses and one table per group
//! of number changes. A GitHub comment takes at most 65 536 characters, so the list stops
//! before `MAX_CHARS` and says how many changes it left out.

use std::fmt::Write;

use super::{Comparison, DiffKind, Difference, Group, InputChange, PoseChange, amount, show};
use crate::diff::text::short_hash;

/// The most characters (counted as bytes, which are never fewer) a rendering has.
pub const MAX_CHARS: usize = 60_000;

/// Room kept for the closing note on the changes left out.
const NOTE_ROOM: usize = 200;

/// Cells are input text: a `|` or a newline would break the table.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn kind(k: DiffKind) -> &'static str {
    match k {
        DiffKind::Changed => "changed",
        DiffKind::Added => "added",
        DiffKind::Removed => "removed",
    }
}

/// The output so far and how many changes did not fit.
struct Page {
    out: String,
    left_out: usize,
}

impl Page {
    /// Adds a section's heading (with the table header under it) and its lines while they
    /// fit, the heading with the first line; once one line does not fit the rest are only
    /// counted, so what is shown is always the list's beginning.
    fn section(&mut self, heading: &str, lines: Vec<String>) {
        for (i, line) in lines.iter().enumerate() {
            let prefix = if i == 0 { heading } else { "" };
            // `<`: the line's newline takes one more.
            if self.left_out == 0 && self.out.len() + prefix.len() + line.len() < MAX_CHARS - NOTE_ROOM {
                self.out.push_str(prefix);
                self.out.push_str(line);
                self.out.push('\n');
            } else {
                self.left_out += 1;
            }
        }
    }
}

pub fn render(c: &Comparison) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "**regpipe diff**: old {}; new {}\n", cell(&c.old.describe()), cell(&c.new.describe()));
    let _ = writeln!(out, "{}", c.count_line());
    if c.is_empty() {
        return out;
    }
    let mut page = Page { out, left_out: 0 };
    page.section("\n**Changed input files**\n\n", c.inputs.iter().map(input).collect());
    page.section("\n**Poses**\n\n| variant | change | translation (mm) | rotation (mrad) |\n|---|---|---|---|\n", c.poses.iter().map(pose).collect());
    for group in [Group::VerdictOrAdvice, Group::OutsideUncertainty, Group::Other] {
        let rows: Vec<String> = c.differences.iter().filter(|d| d.group() == group).map(value).collect();
        let heading =
            format!("\n**{}**\n\n| table | row | field | change | old | new | Δ | uncertainty |\n|---|---|---|---|---|---|---|---|\n", group.heading());
        page.section(&heading, rows);
    }
    let mut out = page.out;
    if page.left_out > 0 {
        let _ = writeln!(
            out,
            "\n_{} of {} changes left out to keep this under {MAX_CHARS} characters; `regpipe diff --format json` has the full list._",
            page.left_out,
            c.len()
        );
    }
    out
}

fn input(i: &InputChange) -> String {
    let what = match (&i.old_sha256, &i.new_sha256) {
        (Some(o), Some(n)) => format!("sha256 `{}` -> `{}`", short_hash(o), short_hash(n)),
        _ => kind(i.kind()).to_string(),
    };
    format!("- `{}`: {what}", i.path.replace('`', "'"))
}

fn pose(p: &PoseChange) -> String {
    format!(
        "| {} | {} | {} | {} |",
        cell(&p.location()),
        kind(p.kind),
        p.translation_mm.map(amount).unwrap_or_default(),
        p.rotation_mrad.map(amount).unwrap_or_default()
    )
}

fn value(d: &Difference) -> String {
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} |",
        cell(&d.table),
        cell(d.row.as_deref().unwrap_or("")),
        cell(d.field.as_deref().unwrap_or("")),
        kind(d.kind),
        cell(&if d.old.is_some() { show(d.old.as_ref()) } else { String::new() }),
        cell(&if d.new.is_some() { show(d.new.as_ref()) } else { String::new() }),
        d.delta().map(|x| format!("{x:+}")).unwrap_or_default(),
        d.uncertainty.as_ref().map(|u| u.describe()).unwrap_or_default(),
    )
}
