//! The evidence of a contrast in words; every number a field of its row (or of its
//! conclusion).

use super::{ContrastRow, Reading, Verdict};
use crate::format::{fixed, p_equals_at};

fn mm(x: Option<f64>) -> String {
    x.map_or("n/a".to_string(), |v| fixed(v, 3))
}

fn interval_text(ci: Option<[f64; 2]>) -> String {
    ci.map_or("n/a".to_string(), |[lo, hi]| format!("[{}, {}]", fixed(lo, 3), fixed(hi, 3)))
}

/// One contrast in words.
pub(super) fn contrast(r: &ContrastRow, sample: &str, family: usize, min_effect_mm: f64, alpha: f64) -> Vec<String> {
    let p = &r.pair;
    if r.reading == Reading::NotAssessable {
        return vec![format!("{} vs {}: not assessable, {}", p.a_label, p.b_label, p.reason.as_deref().unwrap_or("too few common sites"))];
    }
    let mut lines = vec![format!(
        "{} vs {}, on the {} sites {sample}: {} vs {} mm, difference {} mm {}; Wilcoxon p (Holm over {}) {}; within ±{} mm, \
         equivalence p (Holm) {}: {}{}",
        p.a_label,
        p.b_label,
        p.n_sites,
        mm(p.a_mean_mm),
        mm(p.b_mean_mm),
        mm(p.mean_diff_mm),
        interval_text(p.diff_ci),
        if family == 1 { "this conclusion's contrast".to_string() } else { format!("this conclusion's {family} contrasts") },
        p_equals_at(r.adjusted_p, alpha),
        fixed(min_effect_mm, 3),
        p_equals_at(r.adjusted_equivalence_p, alpha),
        r.reading.text(),
        match (r.reading, r.smallest_attainable_p) {
            (Reading::Underpowered, Some(p)) => format!(" (the smallest p these sites allow is {})", fixed(p, 3)),
            _ => String::new(),
        }
    )];
    match r.refit.as_slice() {
        [] => {}
        [one] => lines.push(format!("at its own training sites, {one} is scored by its refit without that site")),
        both => lines.push(format!("at their own training sites, {} are scored by their refits without that site", both.join(" and "))),
    }
    lines
}

/// How a family of several contrasts came to its verdict.
pub(super) fn family(verdict: Verdict) -> String {
    format!(
        "a contrast significantly lower: {}; every contrast significantly higher or shown smaller than the smallest difference that matters: {}",
        if verdict == Verdict::Supported { "yes" } else { "no" },
        if verdict == Verdict::Contradicted { "yes" } else { "no" }
    )
}
