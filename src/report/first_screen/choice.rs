//! Which variant to use (docs/methods.md, "What to use"): among the variants with a
//! held-out score at the most sites, the one with the lowest held-out mean (ties: the
//! first in experiment order). Those variants are compared on the same sites, so their
//! means are comparable; whether the choice is really better than the runner-up is read
//! from the pair's own like-for-like test on their common sites. A variant scored held
//! out at fewer sites whose mean is lower is named beside it, with the same test on the
//! sites both have.

use crate::tables::like_for_like::{LikeForLike, VariantHeldOut};

/// How the chosen variant compares with another on their common sites.
#[derive(Debug, Clone, PartialEq)]
pub enum Separation {
    /// Significantly lower (Wilcoxon p < α, the rank sums leaning the same way as the mean).
    Lower { n_sites: usize, p: f64 },
    /// Significantly higher.
    Higher { n_sites: usize, p: f64 },
    /// Neither; `p` is `None` when the pair could not be tested (`reason`).
    NotDistinguishable { n_sites: usize, p: Option<f64>, reason: Option<String> },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Choice<'a> {
    pub best: &'a VariantHeldOut,
    /// The sites the candidates are scored at (the most any variant has).
    pub sites: usize,
    /// How many variants have that many.
    pub candidates: usize,
    pub runner_up: Option<(&'a VariantHeldOut, Separation)>,
    /// Variants with fewer held-out sites and a lower mean, in experiment order.
    pub fewer_sites: Vec<(&'a VariantHeldOut, Separation)>,
}

/// The variant to use, or `None` when no variant has a held-out mean.
pub fn choose(table: &LikeForLike, alpha: f64) -> Option<Choice<'_>> {
    let scored: Vec<(&VariantHeldOut, f64)> = table.variants.iter().filter_map(|v| v.mean_mm.map(|m| (v, m))).collect();
    let sites = scored.iter().map(|(v, _)| v.sites.len()).max()?;
    let candidates: Vec<(&VariantHeldOut, f64)> = scored.iter().copied().filter(|(v, _)| v.sites.len() == sites).collect();
    // min_by keeps the first of equal means: experiment order breaks ties.
    let &(best, best_mean) = candidates.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let runner_up =
        candidates.iter().filter(|(v, _)| v.variant != best.variant).min_by(|a, b| a.1.total_cmp(&b.1)).map(|(v, _)| (*v, separation(table, best, v, alpha)));
    let fewer_sites = scored.iter().filter(|(v, m)| v.sites.len() < sites && *m < best_mean).map(|(v, _)| (*v, separation(table, best, v, alpha))).collect();
    Some(Choice { best, sites, candidates: candidates.len(), runner_up, fewer_sites })
}

/// `best` against `other` on their common sites (best − other).
fn separation(table: &LikeForLike, best: &VariantHeldOut, other: &VariantHeldOut, alpha: f64) -> Separation {
    let Some(pair) = table.between(&best.variant, &other.variant) else {
        return Separation::NotDistinguishable { n_sites: 0, p: None, reason: Some("no like-for-like comparison".into()) };
    };
    let n_sites = pair.n_sites;
    let (Some(p), Some(d), true) = (pair.wilcoxon_p, pair.mean_diff_mm, pair.assessable) else {
        return Separation::NotDistinguishable { n_sites, p: None, reason: pair.reason.clone() };
    };
    // The rank sums and the mean must lean the same way for the test to have a direction.
    let (plus, minus) = (pair.wilcoxon_r_plus.unwrap_or(d.max(0.0)), pair.wilcoxon_r_minus.unwrap_or((-d).max(0.0)));
    match (p < alpha, d < 0.0 && minus > plus, d > 0.0 && plus > minus) {
        (true, true, _) => Separation::Lower { n_sites, p },
        (true, _, true) => Separation::Higher { n_sites, p },
        _ => Separation::NotDistinguishable { n_sites, p: Some(p), reason: None },
    }
}
