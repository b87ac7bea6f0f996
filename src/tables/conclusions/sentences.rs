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

/// "Clustering k = 2 (both kernels fall back to all training pairs)": a label with what
/// its clustering did.
fn labelled(label: &str, r: &ContrastRow) -> String {
    match r.all_pairs.iter().find(|a| a.label == label) {
        Some(a) => format!("{label} ({})", a.text()),
        None => label.to_string(),
    }
}

/// The paired t sensitivity result: "paired t p (Holm) = 0.082, t interval [-0.578, 0.047]
/// at Holm's level 0.950".
fn paired_t(r: &ContrastRow, alpha: f64) -> String {
    let mut text = format!("paired t (sensitivity) p (Holm) {}", p_equals_at(r.adjusted_t_p, alpha));
    if r.t_interval.is_some() {
        text += &format!(", t interval {} at Holm's level {}", interval_text(r.t_interval), r.t_interval_confidence.map_or("n/a".into(), |c| fixed(c, 3)));
    }
    text
}

/// Why an exact test could not decide, and what the t-test says: "with 5 sites no
/// distribution-free test can reach α = 0.050; paired t: p = 0.021".
fn floor_reason(r: &ContrastRow, alpha: f64) -> String {
    // Where the t-test is significant, which way: a − b may be the opposite of the claim.
    let side = match (r.adjusted_t_p.is_some_and(|q| q < alpha), r.pair.mean_diff_mm) {
        (true, Some(d)) if d < 0.0 => ", lower",
        (true, Some(d)) if d > 0.0 => ", higher",
        _ => "",
    };
    format!(
        "with {} sites no distribution-free test can reach α = {}; paired t: p {}{side}",
        r.pair.n_sites,
        fixed(alpha, 3),
        p_equals_at(r.adjusted_t_p, alpha)
    )
}

/// One contrast in words.
pub(super) fn contrast(r: &ContrastRow, sample: &str, family: usize, min_effect_mm: f64, alpha: f64) -> Vec<String> {
    let p = &r.pair;
    let (a, b) = (labelled(&p.a_label, r), labelled(&p.b_label, r));
    if r.reading == Reading::NotAssessable {
        return vec![format!("{a} vs {b}: not assessable, {}", p.reason.as_deref().unwrap_or("too few common sites"))];
    }
    let mut lines = vec![format!(
        "{a} vs {b}, on the {} sites {sample}: {} vs {} mm, difference {} mm; Wilcoxon p (Holm over {}) {}; {}; within ±{} mm, \
         equivalence p (Holm) {}: {}{}",
        p.n_sites,
        mm(p.a_mean_mm),
        mm(p.b_mean_mm),
        mm(p.mean_diff_mm),
        if family == 1 { "this conclusion's contrast".to_string() } else { format!("this conclusion's {family} contrasts") },
        p_equals_at(r.adjusted_p, alpha),
        paired_t(r, alpha),
        fixed(min_effect_mm, 3),
        p_equals_at(r.adjusted_equivalence_p, alpha),
        r.reading.text(),
        match (r.reading, r.smallest_attainable_p) {
            (Reading::Underpowered, Some(q)) => format!(" ({}; the smallest signed-rank p these sites allow is {})", floor_reason(r, alpha), fixed(q, 3)),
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

/// A contrast's reading in a few words, for the family's verdict.
fn short(r: &ContrastRow, alpha: f64) -> String {
    match r.reading {
        Reading::Lower => "significantly lower".into(),
        Reading::Higher => "significantly higher".into(),
        Reading::Equivalent => "shown smaller than the smallest difference that matters".into(),
        Reading::Undecided => "no difference shown".into(),
        Reading::Underpowered => floor_reason(r, alpha),
        Reading::NotAssessable => "not assessable".into(),
    }
}

/// "SA Large 3-point against Large 3-point": a contrast as a family's verdict names it
/// (with the comparator where the same variant appears twice).
fn name(r: &ContrastRow, rows: &[ContrastRow]) -> String {
    let a = &r.pair.a_label;
    if rows.iter().filter(|o| o.pair.a == r.pair.a).count() > 1 { format!("{a} against {}", r.pair.b_label) } else { a.clone() }
}

/// A contrast with its reading (and what its clustering did) in brackets.
fn named_reading(r: &ContrastRow, rows: &[ContrastRow], reading: Option<String>) -> String {
    let notes: Vec<String> = reading.into_iter().chain(r.all_pairs.iter().map(|a| a.text())).collect();
    if notes.is_empty() { name(r, rows) } else { format!("{} ({})", name(r, rows), notes.join("; ")) }
}

/// The verdict in words. One contrast: the verdict, and for an exact test that could not
/// decide, why and the t result. Several: "supported for X, not for Y (its reading), ...";
/// a gain beside a significant loss: inconclusive, naming both.
pub(super) fn verdict_text(verdict: Verdict, rows: &[ContrastRow], alpha: f64) -> String {
    if let [one] = rows {
        return match (verdict, one.reading) {
            (Verdict::Inconclusive, Reading::Underpowered) => format!("inconclusive ({})", floor_reason(one, alpha)),
            _ => verdict.text().into(),
        };
    }
    if rows.is_empty() || verdict == Verdict::NotAssessable {
        return verdict.text().into();
    }
    let with = |keep: &dyn Fn(Reading) -> bool| -> Vec<&ContrastRow> { rows.iter().filter(|r| keep(r.reading)).collect() };
    let lower = with(&|r| r == Reading::Lower);
    let higher = with(&|r| r == Reading::Higher);
    let rest: Vec<String> = rows.iter().filter(|r| r.reading != Reading::Lower).map(|r| named_reading(r, rows, Some(short(r, alpha)))).collect();
    let names = |rs: &[&ContrastRow]| rs.iter().map(|r| named_reading(r, rows, None)).collect::<Vec<_>>().join(", ");
    match verdict {
        Verdict::Supported => format!("supported for {}, not for {}", names(&lower), rest.join(", ")).trim_end_matches(", not for ").to_string(),
        Verdict::Inconclusive if !lower.is_empty() && !higher.is_empty() => {
            format!("inconclusive: lower for {}, but significantly higher for {}", names(&lower), names(&higher))
        }
        _ => format!("{}: {}", verdict.text(), rows.iter().map(|r| named_reading(r, rows, Some(short(r, alpha)))).collect::<Vec<_>>().join(", ")),
    }
}

/// How a family of several contrasts came to its verdict.
pub(super) fn family(verdict: Verdict, rows: &[ContrastRow]) -> String {
    let higher = rows.iter().any(|r| r.reading == Reading::Higher);
    format!(
        "a contrast significantly lower: {}; a contrast significantly higher: {}; every contrast significantly higher or shown smaller \
         than the smallest difference that matters: {}",
        if rows.iter().any(|r| r.reading == Reading::Lower) { "yes" } else { "no" },
        if higher { "yes" } else { "no" },
        if verdict == Verdict::Contradicted { "yes" } else { "no" }
    )
}
