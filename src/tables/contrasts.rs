//! A family of like-for-like contrasts, each x against y on the sites where both have a
//! held-out score, with Holm over the family (the difference test's p and the
//! equivalence test's p, each adjusted over the family's own members). The table node
//! stores raw p-values; each reader chooses its family: a conclusion's contrasts, Table
//! II's adjacent rows.

use super::like_for_like::{LikeForLike, LikeForLikePair};

/// One contrast of a family: the pair read as x − y, and its Holm-adjusted p's.
#[derive(Debug, Clone, PartialEq)]
pub struct Contrast {
    pub pair: LikeForLikePair,
    pub holm_p: Option<f64>,
    pub significant: bool,
    pub holm_tost_p: Option<f64>,
}

/// The contrasts x − y of `family`, Holm-adjusted over those with a p-value (assessable
/// ones only); `None` where the table has no comparison of the two.
pub fn family(table: Option<&LikeForLike>, family: &[(&str, &str)], alpha: f64) -> Vec<Option<Contrast>> {
    let pairs: Vec<Option<LikeForLikePair>> = family.iter().map(|(x, y)| table.and_then(|l| l.between(x, y))).collect();
    adjust(pairs, alpha)
}

/// Holm over the p's `p` gives of the assessable pairs; `None` where a pair has none.
fn holm_over(pairs: &[Option<LikeForLikePair>], p: fn(&LikeForLikePair) -> Option<f64>) -> Vec<Option<f64>> {
    let tested: Vec<(usize, f64)> =
        pairs.iter().enumerate().filter_map(|(i, pair)| pair.as_ref().filter(|x| x.assessable).and_then(p).map(|p| (i, p))).collect();
    let raw: Vec<f64> = tested.iter().map(|t| t.1).collect();
    // The p-values come from the tests themselves, in [0, 1]; a failure leaves none significant.
    let adjusted = crate::stats::holm(&raw).unwrap_or_else(|_| vec![1.0; raw.len()]);
    let mut out = vec![None; pairs.len()];
    for (&(i, _), q) in tested.iter().zip(adjusted) {
        out[i] = Some(q);
    }
    out
}

/// A family of pairs, each adjusted with Holm over the family at level `alpha`.
pub fn adjust(pairs: Vec<Option<LikeForLikePair>>, alpha: f64) -> Vec<Option<Contrast>> {
    let holm_p = holm_over(&pairs, |p| p.wilcoxon_p);
    let holm_tost_p = holm_over(&pairs, |p| p.tost_p);
    pairs
        .into_iter()
        .zip(holm_p.into_iter().zip(holm_tost_p))
        .map(|(pair, (holm_p, holm_tost_p))| pair.map(|pair| Contrast { pair, holm_p, significant: holm_p.is_some_and(|p| p < alpha), holm_tost_p }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::like_for_like::MIN_SITES;

    fn pair(a: &str, b: &str, p: f64, tost: f64) -> LikeForLikePair {
        LikeForLikePair {
            wilcoxon_p: Some(p),
            tost_p: Some(tost),
            n_sites: MIN_SITES,
            assessable: true,
            ..LikeForLikePair::without_sites(a, a, b, b, String::new())
        }
    }

    #[test]
    fn holm_runs_over_the_family_only() {
        let table = LikeForLike {
            resamples: 0,
            seed: 0,
            confidence: 0.95,
            min_effect_mm: 0.05,
            variants: Vec::new(),
            pairs: vec![pair("x", "y", 0.02, 0.3), pair("x", "z", 0.04, 0.01), pair("y", "z", 0.5, 0.9)],
        };
        let one = family(Some(&table), &[("x", "y")], 0.05);
        let c = one[0].as_ref().unwrap();
        // A family of one: Holm leaves p as it is.
        assert_eq!((c.holm_p, c.significant), (Some(0.02), true));
        let two = family(Some(&table), &[("x", "y"), ("x", "z")], 0.05);
        assert_eq!(two.iter().map(|c| c.as_ref().unwrap().holm_p.unwrap()).collect::<Vec<_>>(), crate::stats::holm(&[0.02, 0.04]).unwrap());
        // The equivalence p's are a family of their own.
        assert_eq!(two.iter().map(|c| c.as_ref().unwrap().holm_tost_p.unwrap()).collect::<Vec<_>>(), crate::stats::holm(&[0.3, 0.01]).unwrap());
        // Read the other way round, the same pair.
        assert_eq!(family(Some(&table), &[("y", "x")], 0.05)[0].as_ref().unwrap().holm_p, Some(0.02));
        assert!(family(Some(&table), &[("x", "nobody")], 0.05)[0].is_none());
        assert!(family(None, &[("x", "y")], 0.05)[0].is_none());
    }
}
