//! The verdicts as the report's table shows them: `tables/conclusions.json` (the
//! `conclusions` node's result, `crate::tables::conclusions`) rendered, each analysis in
//! one line.

use serde::Serialize;

use crate::format::{fixed, p_equals_at};
use crate::tables::conclusions::{Analysis, Conclusions, PAIRED_T, Verdict, WILCOXON};
use crate::tables::section5::DEPENDENT_CORRELATIONS_TEST;

#[derive(Debug, Serialize)]
pub struct ConclusionView {
    pub number: usize,
    pub claim: String,
    pub rule: String,
    /// CSS class and words.
    pub verdict: Verdict,
    pub verdict_text: &'static str,
    /// The node's verdict words past the verdict itself (contrast by contrast, or why an
    /// exact test could not decide), wrapped under it.
    pub verdict_detail: Option<String>,
    /// The primary analysis's effect, interval, sites, test and adjusted p.
    pub summary: Option<String>,
    pub evidence: Vec<String>,
    pub held_out: Verdict,
    pub held_out_text: &'static str,
    pub held_out_detail: Option<String>,
    pub held_out_evidence: Vec<String>,
}

/// How the report names a test.
fn test_name(test: &str) -> &str {
    match test {
        WILCOXON => "Wilcoxon signed-rank",
        PAIRED_T => "paired t",
        DEPENDENT_CORRELATIONS_TEST => "Meng, Rosenthal & Rubin",
        other => other,
    }
}

/// The effect, sample size, test and adjusted p of an analysis, then the sensitivity
/// test's adjusted p beside its own interval, in one line: "difference -0.265 mm, 11
/// sites, Wilcoxon signed-rank, adjusted p = 0.175; paired t, adjusted p = 0.082, interval
/// [-0.578, 0.047] (level 0.950)". Each interval stands beside the p of its own test.
pub(super) fn summary(a: &Analysis, alpha: f64) -> Option<String> {
    let effect = a.effect?;
    let mut parts = vec![match a.effect_unit.as_deref() {
        Some("mm") => format!("difference {} mm", fixed(effect, 3)),
        _ => format!("|r| difference {}", fixed(effect, 3)),
    }];
    if let Some(n) = a.n_sites {
        parts.push(format!("{n} sites"));
    }
    if let Some(n) = a.correlations.as_ref().map(|c| c.n_variants) {
        parts.push(format!("{n} variants"));
    }
    if let Some(test) = &a.test {
        parts.push(test_name(test).to_string());
    }
    parts.push(format!("adjusted p {}", p_equals_at(a.adjusted_p, alpha)));
    let mut line = parts.join(", ");
    if let (Some(test), Some(_)) = (&a.sensitivity_test, a.adjusted_t_p) {
        line += &format!("; {}, adjusted p {}", test_name(test), p_equals_at(a.adjusted_t_p, alpha));
        if let Some([lo, hi]) = a.interval {
            line += &format!(", interval [{}, {}]", fixed(lo, 3), fixed(hi, 3));
            if let Some(level) = a.interval_confidence {
                line += &format!(" (level {})", fixed(level, 3));
            }
        }
    }
    Some(line)
}

/// The node's verdict words past the verdict itself: "with 5 sites no distribution-free
/// test can reach α = 0.050; paired t: p = 0.021", "for SA Large 3-point, not for ...".
pub(super) fn verdict_detail(v: Verdict, a: &Analysis) -> Option<String> {
    let rest = a.verdict_text.strip_prefix(v.text())?.trim_start_matches([':', ' ']);
    let rest = rest.strip_prefix('(').and_then(|r| r.strip_suffix(')')).unwrap_or(rest);
    (!rest.is_empty()).then(|| rest.to_string())
}

pub fn view(table: &Conclusions) -> Vec<ConclusionView> {
    let alpha = 1.0 - table.confidence;
    table
        .rows
        .iter()
        .map(|c| ConclusionView {
            number: c.number,
            claim: c.claim.clone(),
            rule: c.rule.clone(),
            verdict: c.verdict,
            verdict_text: c.verdict.text(),
            verdict_detail: verdict_detail(c.verdict, &c.primary),
            summary: summary(&c.primary, alpha),
            evidence: c.primary.evidence.clone(),
            held_out: c.held_out_verdict,
            held_out_text: c.held_out_verdict.text(),
            held_out_detail: verdict_detail(c.held_out_verdict, &c.held_out),
            held_out_evidence: c.held_out.evidence.clone(),
        })
        .collect()
}
