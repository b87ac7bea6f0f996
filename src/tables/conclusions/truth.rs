//! Whether a conclusion is true in a simulated testbed, not whether a test detects it
//! (docs/methods.md, "Truth"): each of conclusions 1-3 compares the contrasts its verdict
//! compares ([`super::rules`], the same selection, the same sites: where neither variant
//! trained), but on the noise-free errors, the fitted registrations scored at the seatings
//! the testbed would report without seating noise. A contrast a − b is true when its
//! noise-free mean difference over those sites is below −`min_effect_mm` (a lower by more
//! than the smallest difference that matters); a family (conclusion 2) is true, as its
//! verdict is supported, when one of its contrasts is and none is higher by more than that. Conclusion 4 compares correlations with peg-in-hole success, which has
//! no noise-free counterpart here (the trials' outcomes are random by construction): its
//! truth is undefined.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::rules::{self, Contrasts};
use super::{ConclusionVariant, ConclusionsInput, Evidence, Judging, own_held_out};
use crate::registration::ScoredSeating;
use crate::tables::Table2Row;

/// A conclusion's truth in one testbed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Truth {
    True,
    False,
    /// No contrast to compare, no common site, or (conclusion 4) no noise-free definition.
    Undefined,
}

impl Truth {
    /// The members table's cell.
    pub fn as_str(self) -> &'static str {
        match self {
            Truth::True => "true",
            Truth::False => "false",
            Truth::Undefined => "undefined",
        }
    }
}

/// One contrast a − b on the noise-free errors.
#[derive(Debug, Clone, PartialEq)]
pub struct TrueContrast {
    pub a: String,
    pub b: String,
    /// The sites neither trained on where both have a score.
    pub n_sites: usize,
    /// Mean over those sites of (a − b) per-site noise-free means; `None` without sites.
    pub mean_diff_mm: Option<f64>,
    pub truth: Truth,
    /// a is higher than b by more than the smallest difference that matters.
    pub worse: bool,
}

/// The truth of every conclusion, in the order `judge` gives the verdicts (1 to 4).
/// `noise_free` holds each variant's noise-free scored seatings (experiment order, as
/// `Evidence::errors`); `table2` is the run's Table II, which picks conclusion 2's best
/// three-point fit exactly as the verdict did, so truth and verdict compare one family.
pub fn truths(input: &ConclusionsInput, noise_free: &[&[ScoredSeating]], table2: &[Table2Row]) -> Vec<Truth> {
    let evidence = Evidence { errors: noise_free, table2, like_for_like: None, section5: None, all_pairs: &[] };
    Judging::with(input, evidence, |j| {
        let sites = rules::scored_sites(noise_free);
        vec![
            family_truth(&contrasts(j, rules::more_points(input, &sites))),
            family_truth(&contrasts(j, rules::learning_gains(input, table2))),
            family_truth(&contrasts(j, rules::larger_patterns(input))),
            Truth::Undefined,
        ]
    })
}

/// The noise-free comparison of each selected contrast; none when the rule found none.
fn contrasts(j: Judging, selected: Contrasts) -> Vec<TrueContrast> {
    selected.map(|pairs| pairs.iter().map(|(a, b)| contrast(j, a, b)).collect()).unwrap_or_default()
}

fn contrast(j: Judging, a: &ConclusionVariant, b: &ConclusionVariant) -> TrueContrast {
    let (ours, theirs) = (own_held_out(j, a), own_held_out(j, b));
    let theirs: BTreeMap<&str, f64> = theirs.sites.iter().map(|s| (s.site.as_str(), s.mean_mm)).collect();
    let differences: Vec<f64> = ours.sites.iter().filter_map(|s| theirs.get(s.site.as_str()).map(|y| s.mean_mm - y)).collect();
    let mean_diff_mm = crate::stats::descriptive::mean(&differences);
    let truth = match mean_diff_mm {
        None => Truth::Undefined,
        Some(d) if d < -j.input.min_effect_mm => Truth::True,
        Some(_) => Truth::False,
    };
    let worse = mean_diff_mm.is_some_and(|d| d > j.input.min_effect_mm);
    TrueContrast { a: a.id.clone(), b: b.id.clone(), n_sites: differences.len(), mean_diff_mm, truth, worse }
}

/// True when one contrast is and none is worse (the verdict's rule: one significantly
/// lower, none significantly higher); false when every one is defined and none is true, or
/// when one is worse; else undefined (no contrast, or an undefined one among false ones).
pub fn family_truth(contrasts: &[TrueContrast]) -> Truth {
    if contrasts.iter().any(|c| c.worse) {
        Truth::False
    } else if contrasts.iter().any(|c| c.truth == Truth::True) {
        Truth::True
    } else if !contrasts.is_empty() && contrasts.iter().all(|c| c.truth == Truth::False) {
        Truth::False
    } else {
        Truth::Undefined
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(d: f64, min_effect: f64) -> TrueContrast {
        let truth = if d < -min_effect { Truth::True } else { Truth::False };
        TrueContrast { a: "a".into(), b: "b".into(), n_sites: 5, mean_diff_mm: Some(d), truth, worse: d > min_effect }
    }

    #[test]
    fn a_family_is_true_when_one_gains_and_none_loses() {
        assert_eq!(family_truth(&[c(-0.2, 0.05), c(0.0, 0.05)]), Truth::True);
        // One gain beside one loss beyond the smallest difference that matters: the verdict's
        // "supported" needs none significantly higher, so the truth is not "true" either.
        assert_eq!(family_truth(&[c(-0.2, 0.05), c(0.2, 0.05)]), Truth::False);
        assert_eq!(family_truth(&[c(0.01, 0.05), c(-0.02, 0.05)]), Truth::False);
        assert_eq!(family_truth(&[]), Truth::Undefined);
    }
}
