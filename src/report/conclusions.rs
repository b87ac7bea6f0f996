//! The verdicts as the report's table shows them: `tables/conclusions.json` (the
//! `conclusions` node's result, `crate::tables::conclusions`) rendered, each analysis in
//! one line.

use serde::Serialize;

use crate::format::{fixed, p_equals_at};
use crate::tables::conclusions::{Analysis, Conclusions, Verdict, WILCOXON};
use crate::tables::section5::DEPENDENT_CORRELATIONS_TEST;

#[derive(Debug, Serialize)]
pub struct ConclusionView {
    pub number: usize,
    pub claim: String,
    pub rule: String,
    /// CSS class and words.
    pub verdict: Verdict,
    pub verdict_text: &'static str,
    /// The primary analysis's effect, interval, sites, test and adjusted p.
    pub summary: Option<String>,
    pub evidence: Vec<String>,
    pub held_out: Verdict,
    pub held_out_text: &'static str,
    pub held_out_evidence: Vec<String>,
}

/// How the report names a test.
fn test_name(test: &str) -> &str {
    match test {
        WILCOXON => "Wilcoxon signed-rank",
        DEPENDENT_CORRELATIONS_TEST => "Meng, Rosenthal & Rubin",
        other => other,
    }
}

/// The effect, interval, sample size, test and adjusted p of an analysis, in one line:
/// "difference -0.276 mm [-0.353, -0.201], 11 sites, Wilcoxon signed-rank, adjusted p < 0.001".
pub(super) fn summary(a: &Analysis, alpha: f64) -> Option<String> {
    let effect = a.effect?;
    let mut parts = vec![match a.effect_unit.as_deref() {
        Some("mm") => format!("difference {} mm", fixed(effect, 3)),
        _ => format!("|r| difference {}", fixed(effect, 3)),
    }];
    if let Some([lo, hi]) = a.interval {
        parts[0] += &format!(" [{}, {}]", fixed(lo, 3), fixed(hi, 3));
    }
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
    Some(parts.join(", "))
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
            summary: summary(&c.primary, alpha),
            evidence: c.primary.evidence.clone(),
            held_out: c.held_out_verdict,
            held_out_text: c.held_out_verdict.text(),
            held_out_evidence: c.held_out.evidence.clone(),
        })
        .collect()
}
