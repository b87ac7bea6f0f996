//! A family of like-for-like contrasts, each x against y on the sites where both have a
//! held-out score, with Holm over the family (the difference test's p and the
//! equivalence test's p, each adjusted over the family's own members). The table node
//! stores raw p-values; each reader chooses its family: a conclusion's contrasts, Table
//! II's adjacent rows.
//!
//! Beside the signed-rank test, the paired t-test on the same differences is a named
//! sensitivity analysis, Holm-adjusted over the same family; its interval is the t
//! interval at the level Holm's step-down procedure tests that contrast at
//! (`stats::holm_levels`), so the interval excludes 0 exactly when the Holm-adjusted t p
//! is below a.

use super::like_for_like::{LikeForLike, LikeForLikePair};

/// One contrast of a family: the pair read as x − y, and its Holm-adjusted p's.
#[derive(Debug, Clone, PartialEq)]
pub struct Contrast {
    pub pair: LikeForLikePair,
    pub holm_p: Option<f64>,
    pub significant: bool,
    pub holm_tost_p: Option<f64>,
    /// The paired t-test's p, Holm-adjusted over the family's t p's.
    pub holm_t_p: Option<f64>,
    /// The t interval of the mean difference at `t_interval_confidence`, the level Holm
    /// tests this contrast at.
    pub t_interval: Option<[f64; 2]>,
    pub t_interval_confidence: Option<f64>,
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

/// Holm's step-down level of each assessable pair's t-test, and its t interval there.
fn holm_t_intervals(pairs: &[Option<LikeForLikePair>], alpha: f64) -> Vec<Option<([f64; 2], f64)>> {
    let tested: Vec<(usize, &LikeForLikePair, f64)> =
        pairs.iter().enumerate().filter_map(|(i, pair)| pair.as_ref().filter(|x| x.assessable).and_then(|x| x.t_p.map(|p| (i, x, p)))).collect();
    let raw: Vec<f64> = tested.iter().map(|t| t.2).collect();
    let mut out = vec![None; pairs.len()];
    // p's in [0, 1] and a in (0, 1) (the experiment checks its confidence): no failure to report.
    let Ok(levels) = crate::stats::holm_levels(&raw, alpha) else { return out };
    for (&(i, pair, _), level) in tested.iter().zip(levels) {
        let interval = match (pair.mean_diff_mm, pair.t_se_mm, pair.t_df) {
            (Some(mean), Some(se), Some(df)) => crate::stats::t_interval(mean, se, df, level).ok(),
            _ => None,
        };
        out[i] = interval.map(|ci| (ci, level));
    }
    out
}

/// A family of pairs, each adjusted with Holm over the family at level `alpha`.
pub fn adjust(pairs: Vec<Option<LikeForLikePair>>, alpha: f64) -> Vec<Option<Contrast>> {
    let holm_p = holm_over(&pairs, |p| p.wilcoxon_p);
    let holm_tost_p = holm_over(&pairs, |p| p.tost_p);
    let holm_t_p = holm_over(&pairs, |p| p.t_p);
    let t_intervals = holm_t_intervals(&pairs, alpha);
    pairs
        .into_iter()
        .enumerate()
        .map(|(i, pair)| {
            pair.map(|pair| Contrast {
                pair,
                holm_p: holm_p[i],
                significant: holm_p[i].is_some_and(|p| p < alpha),
                holm_tost_p: holm_tost_p[i],
                holm_t_p: holm_t_p[i],
                t_interval: t_intervals[i].map(|t| t.0),
                t_interval_confidence: t_intervals[i].map(|t| t.1),
            })
        })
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
            t_p: Some(p),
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

    /// A pair whose per-site differences are `d` (the t fields as `compare` sets them).
    fn with_differences(a: &str, d: &[f64]) -> LikeForLikePair {
        let zeros = vec![0.0; d.len()];
        let t = crate::stats::ttest_rel(d, &zeros).unwrap();
        LikeForLikePair {
            n_sites: d.len(),
            assessable: true,
            mean_diff_mm: Some(t.mean_difference),
            wilcoxon_p: Some(0.5),
            t_p: t.p,
            t_se_mm: t.standard_error,
            t_df: t.df,
            ..LikeForLikePair::without_sites(a, a, "ref", "ref", String::new())
        }
    }

    #[test]
    fn a_holm_adjusted_t_interval_excludes_zero_exactly_when_the_adjusted_t_p_is_below_the_level() {
        // Clear, borderline and null effects, in families of one to four.
        let effects: [&[f64]; 4] = [
            &[-1.2, -0.9, -1.5, -0.7, -1.1],
            &[-0.3, 0.05, -0.5, -0.2, -0.1, -0.45, 0.1, -0.25, -0.4, -0.05, -0.35],
            &[0.1, -0.2, 0.15, -0.05, 0.0, 0.12],
            &[-0.08, -0.12, -0.02, -0.1, -0.09, -0.03, -0.11],
        ];
        for m in 1..=effects.len() {
            let pairs: Vec<Option<LikeForLikePair>> = effects[..m].iter().enumerate().map(|(i, d)| Some(with_differences(&i.to_string(), d))).collect();
            for alpha in [0.05, 0.01, 0.2] {
                for c in adjust(pairs.clone(), alpha).into_iter().flatten() {
                    let [lo, hi] = c.t_interval.unwrap();
                    let q = c.holm_t_p.unwrap();
                    assert_eq!(lo > 0.0 || hi < 0.0, q < alpha, "family {m}, a {alpha}: adjusted t p {q}, [{lo}, {hi}]");
                    let level = c.t_interval_confidence.unwrap();
                    assert!(level >= 1.0 - alpha && level <= 1.0 - alpha / m as f64 + 1e-15);
                }
            }
        }
        // A family of one: the ordinary t interval at 1 − a.
        let one = adjust(vec![Some(with_differences("x", effects[0]))], 0.05);
        let t = crate::stats::ttest_rel(effects[0], &[0.0; 5]).unwrap();
        assert_eq!(one[0].as_ref().unwrap().t_interval, t.interval(0.95).unwrap());
    }
}
