//! Plain text: the header, then one line per difference.

use std::fmt::Write;

use super::{Comparison, DiffKind, Difference, show};

pub fn render(c: &Comparison) -> String {
    let mut out = c.header();
    out.push('\n');
    if c.differences.is_empty() {
        out.push_str("no differences\n");
    }
    for d in &c.differences {
        let _ = writeln!(out, "{}", line(d));
    }
    out
}

pub fn line(d: &Difference) -> String {
    match d.kind {
        DiffKind::Added => format!("{}: added {}", d.location(), if d.field.is_some() { show(d.new.as_ref()) } else { String::new() }).trim_end().to_string(),
        DiffKind::Removed => {
            format!("{}: removed {}", d.location(), if d.field.is_some() { show(d.old.as_ref()) } else { String::new() }).trim_end().to_string()
        }
        DiffKind::Changed => {
            let mut notes = Vec::new();
            if let Some(delta) = d.delta() {
                notes.push(format!("Δ {delta:+}"));
            }
            if let Some(u) = &d.uncertainty {
                notes.push(u.describe());
            }
            let notes = if notes.is_empty() { String::new() } else { format!(" ({})", notes.join(", ")) };
            format!("{}: {} -> {}{notes}", d.location(), show(d.old.as_ref()), show(d.new.as_ref()))
        }
    }
}
