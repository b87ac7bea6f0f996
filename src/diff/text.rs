//! Plain text: the header, the count line, then one line per change in the comparison's
//! order (inputs, poses, verdicts and advice, outside the uncertainty, the rest).

use std::fmt::Write;

use super::{Change, Comparison, DiffKind, Difference, InputChange, PoseChange, amount, show};

pub fn render(c: &Comparison) -> String {
    let mut out = c.header();
    out.push('\n');
    let _ = writeln!(out, "{}", c.count_line());
    for change in c.changes() {
        let _ = writeln!(out, "{}", line(change));
    }
    out
}

/// `location: what`, one change.
pub fn line(change: Change) -> String {
    let (location, what) = parts(change);
    format!("{location}: {what}").trim_end().to_string()
}

/// What a change is called, and what happened to it: the text line's two halves, and a CI
/// annotation's title and message.
pub fn parts(change: Change) -> (String, String) {
    match change {
        Change::Input(i) => (format!("input {}", i.path), input(i)),
        Change::Pose(p) => (format!("pose {}", p.location()), pose(p)),
        Change::Value(d) => (d.location(), value(d)),
    }
}

/// The first 12 hex digits of a hash, as the header shows them.
pub fn short_hash(h: &str) -> String {
    h.chars().take(12).collect()
}

fn input(i: &InputChange) -> String {
    match (&i.old_sha256, &i.new_sha256) {
        (Some(o), Some(n)) => format!("sha256 {} -> {}", short_hash(o), short_hash(n)),
        (Some(_), None) => "removed".into(),
        (None, _) => "added".into(),
    }
}

fn pose(p: &PoseChange) -> String {
    match (p.kind, p.translation_mm, p.rotation_mrad) {
        (DiffKind::Added, ..) => "added".into(),
        (DiffKind::Removed, ..) => "removed".into(),
        (_, t, r) => format!("translation {} mm, rotation {} mrad", t.map(amount).unwrap_or_default(), r.map(amount).unwrap_or_default()),
    }
}

fn value(d: &Difference) -> String {
    match d.kind {
        DiffKind::Added => format!("added {}", if d.field.is_some() { show(d.new.as_ref()) } else { String::new() }),
        DiffKind::Removed => format!("removed {}", if d.field.is_some() { show(d.old.as_ref()) } else { String::new() }),
        DiffKind::Changed => {
            let mut notes = Vec::new();
            if let Some(delta) = d.delta() {
                notes.push(format!("Δ {delta:+}"));
            }
            if let Some(u) = &d.uncertainty {
                notes.push(u.describe());
            }
            let notes = if notes.is_empty() { String::new() } else { format!(" ({})", notes.join(", ")) };
            format!("{} -> {}{notes}", show(d.old.as_ref()), show(d.new.as_ref()))
        }
    }
}
