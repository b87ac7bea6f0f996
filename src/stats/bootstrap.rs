//! Site bootstrap: percentile intervals of the mean, sample variance, maximum and Pearson
//! r (error against distance) of a set of seatings grouped by site, resampling whole
//! sites with replacement so that a site's seatings move together.
//!
//! Each site is reduced once to its sums ([`SiteSums`]); a resample adds the sums of the
//! sites it draws, so the cost is O(resamples x sites), whatever the seatings per site.
//! Intervals are the a/2 and 1 - a/2 percentiles (a = 1 - confidence) of the resampled
//! statistics, with numpy's default `np.percentile` definition ([`quantile_linear`]).

use std::collections::HashMap;
use std::hash::Hash;

use serde::Serialize;

use super::error::StatsError;
use crate::random::Stream;

/// A centred sum of squares at or below this fraction of the raw sum of squares is
/// rounding noise of the subtraction (a coefficient of variation under 1e-5): the
/// spread is taken as 0 (a zero variance, an undefined r).
const ZERO_SPREAD: f64 = 1e-10;

/// Sums over one site's seatings of the error e and the distance d.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SiteSums {
    pub n: usize,
    pub sum_e: f64,
    pub sum_e2: f64,
    pub max_e: f64,
    pub sum_d: f64,
    pub sum_d2: f64,
    pub sum_ed: f64,
}

impl SiteSums {
    const EMPTY: SiteSums = SiteSums { n: 0, sum_e: 0.0, sum_e2: 0.0, max_e: f64::NEG_INFINITY, sum_d: 0.0, sum_d2: 0.0, sum_ed: 0.0 };

    /// The sums of one site's errors `e` and distances `d` (same length, at least one).
    pub fn from_values(e: &[f64], d: &[f64]) -> Result<Self, StatsError> {
        if e.len() != d.len() {
            return Err(StatsError::LengthMismatch { what: "site sums (errors, distances)".into(), x_len: e.len(), y_len: d.len() });
        }
        super::descriptive::check_sample("site sums errors", e, 1)?;
        super::descriptive::check_sample("site sums distances", d, 1)?;
        let mut sums = Self::EMPTY;
        for (&ei, &di) in e.iter().zip(d) {
            sums.push(ei, di);
        }
        Ok(sums)
    }

    /// Per-site sums of `(site, e, d)` rows, sites in the order they first appear.
    pub fn from_rows<K: Eq + Hash + Clone>(rows: impl IntoIterator<Item = (K, f64, f64)>) -> Result<Vec<(K, SiteSums)>, StatsError> {
        let mut index: HashMap<K, usize> = HashMap::new();
        let mut sites: Vec<(K, SiteSums)> = Vec::new();
        for (row, (site, e, d)) in rows.into_iter().enumerate() {
            for (value, what) in [(e, "site sums error"), (d, "site sums distance")] {
                if !value.is_finite() {
                    return Err(StatsError::NonFinite { what: what.into(), index: row, value });
                }
            }
            let slot = *index.entry(site.clone()).or_insert_with(|| {
                sites.push((site, Self::EMPTY));
                sites.len() - 1
            });
            sites[slot].1.push(e, d);
        }
        if sites.is_empty() {
            return Err(StatsError::EmptySample { what: "site sums rows".into(), needed: 1 });
        }
        Ok(sites)
    }

    fn push(&mut self, e: f64, d: f64) {
        self.n += 1;
        self.sum_e += e;
        self.sum_e2 += e * e;
        self.max_e = self.max_e.max(e);
        self.sum_d += d;
        self.sum_d2 += d * d;
        self.sum_ed += e * d;
    }

    fn add(&mut self, other: &SiteSums) {
        self.n += other.n;
        self.sum_e += other.sum_e;
        self.sum_e2 += other.sum_e2;
        self.max_e = self.max_e.max(other.max_e);
        self.sum_d += other.sum_d;
        self.sum_d2 += other.sum_d2;
        self.sum_ed += other.sum_ed;
    }

    /// Mean, variance (ddof 1; `None` for n < 2), max and r (`None` when e or d has
    /// zero spread) of the seatings these sums describe.
    pub fn statistics(&self) -> SampleStatistics {
        let n = self.n as f64;
        let sxx = centred(self.sum_e2, self.sum_e * self.sum_e / n);
        let syy = centred(self.sum_d2, self.sum_d * self.sum_d / n);
        let sxy = self.sum_ed - self.sum_e * self.sum_d / n;
        let r = (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0));
        SampleStatistics { mean: self.sum_e / n, variance: (self.n >= 2).then(|| sxx / (n - 1.0)), max: self.max_e, r }
    }
}

/// sum of squares minus its mean part, clamped: rounding noise reads as 0.
fn centred(sum_squares: f64, mean_part: f64) -> f64 {
    let s = sum_squares - mean_part;
    if s <= ZERO_SPREAD * sum_squares.abs() { 0.0 } else { s }
}

/// Statistics of one set of seatings computed from its sums.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleStatistics {
    pub mean: f64,
    pub variance: Option<f64>,
    pub max: f64,
    pub r: Option<f64>,
}

/// A percentile interval and how many resamples it was computed from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PercentileInterval {
    pub lo: f64,
    pub hi: f64,
    /// Resamples where the statistic was defined (all of them, except for r and the
    /// variance as documented on [`SiteBootstrap`]).
    pub resamples_used: usize,
}

impl PercentileInterval {
    pub fn bounds(&self) -> [f64; 2] {
        [self.lo, self.hi]
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SiteBootstrap {
    pub resamples: usize,
    pub confidence: f64,
    pub n_sites: usize,
    /// Seatings over all sites.
    pub n: usize,
    /// The statistics of the data themselves (every site once), from the same sums.
    pub point: SampleStatistics,
    pub mean: PercentileInterval,
    /// `None` when no resample has 2 or more seatings (one site with one seating).
    pub variance: Option<PercentileInterval>,
    pub max: PercentileInterval,
    /// Resamples whose errors or distances have zero spread (e.g. a single site drawn
    /// every time, all at one distance) have no r: they are left out, and
    /// `resamples_used` says how many remained. `None` when none remained.
    pub r: Option<PercentileInterval>,
}

/// Site bootstrap of `sites` with `resamples` resamples at `confidence`.
///
/// Resample b draws `sites.len()` site indices with `stream.below(sites.len())`, in
/// order, b = 0, 1, ...; the result depends only on the sites and the stream's state.
pub fn site_bootstrap(sites: &[SiteSums], stream: &mut Stream, resamples: usize, confidence: f64) -> Result<SiteBootstrap, StatsError> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(StatsError::BadConfidence(confidence));
    }
    if resamples == 0 {
        return Err(StatsError::BadParameter { what: "site bootstrap resamples".into(), value: "0".into(), expected: "at least 1 (e.g. 2000)".into() });
    }
    if sites.is_empty() {
        return Err(StatsError::EmptySample { what: "site bootstrap sites".into(), needed: 1 });
    }
    if let Some(index) = sites.iter().position(|s| s.n == 0) {
        return Err(StatsError::EmptySample { what: format!("site bootstrap site #{}", index + 1), needed: 1 });
    }
    let mut total = SiteSums::EMPTY;
    for site in sites {
        total.add(site);
    }
    let k = sites.len();
    let (mut means, mut variances, mut maxima, mut rs) =
        (Vec::with_capacity(resamples), Vec::with_capacity(resamples), Vec::with_capacity(resamples), Vec::with_capacity(resamples));
    for _ in 0..resamples {
        let mut sums = SiteSums::EMPTY;
        for _ in 0..k {
            sums.add(&sites[stream.below(k as u64) as usize]);
        }
        let s = sums.statistics();
        means.push(s.mean);
        maxima.push(s.max);
        variances.extend(s.variance);
        rs.extend(s.r);
    }
    let a = 1.0 - confidence;
    let (q_lo, q_hi) = (a / 2.0, 1.0 - a / 2.0);
    let interval = |mut values: Vec<f64>| -> Option<PercentileInterval> {
        if values.is_empty() {
            return None;
        }
        values.sort_by(f64::total_cmp);
        Some(PercentileInterval { lo: quantile_sorted(&values, q_lo), hi: quantile_sorted(&values, q_hi), resamples_used: values.len() })
    };
    let always = |values: Vec<f64>| interval(values).ok_or_else(|| StatsError::Numerical { what: "site bootstrap".into(), detail: "no resample".into() });
    Ok(SiteBootstrap {
        resamples,
        confidence,
        n_sites: k,
        n: total.n,
        point: total.statistics(),
        mean: always(means)?,
        variance: interval(variances),
        max: always(maxima)?,
        r: interval(rs),
    })
}

/// The q quantile (q in [0, 1]) of `xs` with numpy's default ("linear", Hyndman and
/// Fan type 7) definition: x[h] interpolated at h = (n - 1) q of the sorted values.
pub fn quantile_linear(xs: &[f64], q: f64) -> Result<f64, StatsError> {
    super::descriptive::check_sample("quantile", xs, 1)?;
    if !(0.0..=1.0).contains(&q) {
        return Err(StatsError::BadParameter { what: "quantile".into(), value: q.to_string(), expected: "a number in [0, 1]".into() });
    }
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    Ok(quantile_sorted(&sorted, q))
}

/// `quantile_linear` of already sorted, non-empty values; numpy's interpolation in its
/// own arithmetic (from the upper neighbour when the weight is 1/2 or more).
fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let last = sorted.len() - 1;
    let h = last as f64 * q;
    if h >= last as f64 {
        return sorted[last];
    }
    let below = h.floor();
    let i = below as usize;
    let (a, b, t) = (sorted[i], sorted[i + 1], h - below);
    let diff = b - a;
    if t >= 0.5 { b - diff * (1.0 - t) } else { a + diff * t }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::descriptive::{max, mean, sample_variance};
    use crate::stats::pearson::pearson;
    use crate::stats::reference::{self, assert_close};

    /// 16 sites x 5 seatings: site effects dominate, distance from 100 to 400 mm, a
    /// weak trend of error with distance. Deterministic (no draws).
    fn realistic_rows() -> Vec<(usize, f64, f64)> {
        let mut rows = Vec::new();
        for site in 0..16usize {
            let d = 100.0 + 20.0 * site as f64;
            let site_effect = 0.15 * ((site * 7 % 16) as f64 / 16.0 - 0.5);
            for rep in 0..5usize {
                let noise = 0.02 * (((site * 5 + rep) * 13 % 11) as f64 / 11.0 - 0.5);
                rows.push((site, 0.4 + 0.0004 * d + site_effect + noise, d + 0.3 * rep as f64));
            }
        }
        rows
    }

    fn sites_of(rows: &[(usize, f64, f64)]) -> Vec<SiteSums> {
        SiteSums::from_rows(rows.iter().copied()).unwrap().into_iter().map(|(_, s)| s).collect()
    }

    #[test]
    fn quantile_matches_numpy() {
        for case in &reference::load().percentile {
            for (&q, &want) in case.q.iter().zip(&case.values) {
                let got = quantile_linear(&case.x, q).unwrap();
                assert_close(&format!("{} q = {q}", case.name), got, want, 1e-12);
            }
        }
        assert_eq!(quantile_linear(&[3.0, 1.0, 2.0], 0.25).unwrap(), 1.5);
        assert!(quantile_linear(&[], 0.5).is_err());
        assert!(quantile_linear(&[1.0], 1.5).is_err());
    }

    #[test]
    fn identical_sites_give_zero_width_intervals() {
        let one = SiteSums::from_values(&[0.3, 0.5, 0.4], &[100.0, 120.0, 90.0]).unwrap();
        let sites = vec![one; 12];
        let mut stream = Stream::from_seed([7; 32]);
        let got = site_bootstrap(&sites, &mut stream, 500, 0.95).unwrap();
        let variance = got.variance.unwrap();
        let r = got.r.unwrap();
        for (interval, point) in
            [(got.mean, got.point.mean), (got.max, got.point.max)].into_iter().chain([(variance, got.point.variance.unwrap()), (r, got.point.r.unwrap())])
        {
            assert_eq!((interval.lo, interval.hi), (point, point));
            assert_eq!(interval.resamples_used, 500);
        }
        assert_eq!((got.n, got.n_sites), (36, 12));
    }

    #[test]
    fn intervals_contain_the_point_estimate_on_a_realistic_case() {
        let rows = realistic_rows();
        let sites = sites_of(&rows);
        let got = site_bootstrap(&sites, &mut Stream::for_node(2018, "bootstrap test"), 2000, 0.95).unwrap();
        let e: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let d: Vec<f64> = rows.iter().map(|r| r.2).collect();
        // The point statistics from the sums agree with the direct ones.
        assert_close("mean", got.point.mean, mean(&e).unwrap(), 1e-12);
        assert_close("variance", got.point.variance.unwrap(), sample_variance(&e).unwrap(), 1e-9);
        assert_eq!(got.point.max, max(&e).unwrap());
        assert_close("r", got.point.r.unwrap(), pearson(&e, &d).unwrap().r.unwrap(), 1e-9);
        let variance = got.variance.unwrap();
        let r = got.r.unwrap();
        for (name, interval, point) in [
            ("mean", got.mean, got.point.mean),
            ("variance", variance, got.point.variance.unwrap()),
            ("max", got.max, got.point.max),
            ("r", r, got.point.r.unwrap()),
        ] {
            assert!(interval.lo <= point && point <= interval.hi, "{name}: {interval:?} vs {point}");
            assert!(interval.lo < interval.hi, "{name}: zero width");
        }
        // Sixteen sites, not eighty seatings: wider than the iid t interval.
        let iid = crate::stats::intervals::t_interval_mean(&e, 0.95).unwrap().unwrap();
        assert!(got.mean.hi - got.mean.lo > iid[1] - iid[0]);
        assert_eq!(r.resamples_used, 2000);
    }

    #[test]
    fn matches_a_straight_computation_over_expanded_seatings() {
        // Four sites of 1-3 seatings; redo every resample by listing its seatings.
        let rows = [
            ("a", 0.31, 120.0),
            ("b", 0.52, 250.0),
            ("a", 0.35, 121.0),
            ("c", 0.44, 310.0),
            ("d", 0.61, 400.0),
            ("b", 0.49, 251.5),
            ("d", 0.72, 398.0),
            ("d", 0.58, 402.0),
        ];
        let sites = SiteSums::from_rows(rows.iter().copied()).unwrap();
        let names: Vec<&str> = sites.iter().map(|(k, _)| *k).collect();
        assert_eq!(names, ["a", "b", "c", "d"]);
        let sums: Vec<SiteSums> = sites.iter().map(|(_, s)| *s).collect();
        let (b, cl, seed) = (300, 0.9, [3u8; 32]);
        let got = site_bootstrap(&sums, &mut Stream::from_seed(seed), b, cl).unwrap();

        let mut draws = Stream::from_seed(seed);
        let (mut means, mut variances, mut maxima, mut rs) = (vec![], vec![], vec![], vec![]);
        for _ in 0..b {
            let (mut e, mut d) = (vec![], vec![]);
            for _ in 0..names.len() {
                let site = names[draws.below(names.len() as u64) as usize];
                for row in rows.iter().filter(|r| r.0 == site) {
                    e.push(row.1);
                    d.push(row.2);
                }
            }
            means.push(mean(&e).unwrap());
            variances.push(sample_variance(&e).unwrap());
            maxima.push(max(&e).unwrap());
            rs.extend(pearson(&e, &d).unwrap().r);
        }
        let a = 1.0 - cl;
        let check = |name: &str, interval: PercentileInterval, values: &[f64], rel: f64| {
            let lo = quantile_linear(values, a / 2.0).unwrap();
            let hi = quantile_linear(values, 1.0 - a / 2.0).unwrap();
            assert_close(name, interval.lo, lo, rel);
            assert_close(name, interval.hi, hi, rel);
            assert_eq!(interval.resamples_used, values.len(), "{name}");
        };
        check("mean", got.mean, &means, 1e-12);
        check("variance", got.variance.unwrap(), &variances, 1e-9);
        check("max", got.max, &maxima, 0.0);
        check("r", got.r.unwrap(), &rs, 1e-9);
    }

    #[test]
    fn undefined_r_is_left_out_and_counted() {
        // Two single-seating sites: a resample drawing one site twice has zero spread.
        let sites = [SiteSums::from_values(&[0.2], &[10.0]).unwrap(), SiteSums::from_values(&[0.5], &[30.0]).unwrap()];
        let got = site_bootstrap(&sites, &mut Stream::from_seed([1; 32]), 400, 0.95).unwrap();
        let r = got.r.unwrap();
        // Each resample is "ab"/"ba" (r = 1) with probability 1/2, else undefined.
        assert!(r.resamples_used > 150 && r.resamples_used < 250, "{r:?}");
        assert!(1.0 - r.lo < 1e-12 && r.lo == r.hi, "{r:?}");
        assert!(got.variance.unwrap().resamples_used == 400);
        // One site with one seating: no variance and no r in any resample.
        let one = site_bootstrap(&sites[..1], &mut Stream::from_seed([1; 32]), 10, 0.95).unwrap();
        assert!(one.variance.is_none() && one.r.is_none());
        assert_eq!((one.mean.lo, one.mean.hi, one.max.lo), (0.2, 0.2, 0.2));
    }

    #[test]
    fn depends_only_on_the_stream_seed() {
        let sites = sites_of(&realistic_rows());
        let run = |seed: u64| site_bootstrap(&sites, &mut Stream::for_node(seed, "site bootstrap"), 300, 0.95).unwrap();
        assert_eq!(run(11), run(11));
        assert_ne!(run(11).mean, run(12).mean);
    }

    #[test]
    fn bad_input() {
        let site = SiteSums::from_values(&[0.2, 0.3], &[1.0, 2.0]).unwrap();
        let mut stream = Stream::from_seed([0; 32]);
        assert!(matches!(site_bootstrap(&[], &mut stream, 10, 0.95), Err(StatsError::EmptySample { .. })));
        assert!(matches!(site_bootstrap(&[site], &mut stream, 0, 0.95), Err(StatsError::BadParameter { .. })));
        assert!(matches!(site_bootstrap(&[site], &mut stream, 10, 1.0), Err(StatsError::BadConfidence(_))));
        let empty = SiteSums { n: 0, ..site };
        assert!(matches!(site_bootstrap(&[site, empty], &mut stream, 10, 0.95), Err(StatsError::EmptySample { .. })));
        assert!(matches!(SiteSums::from_values(&[0.2], &[]), Err(StatsError::LengthMismatch { .. })));
        assert!(SiteSums::from_values(&[], &[]).is_err());
        assert!(matches!(SiteSums::from_rows([(1, 0.2, 3.0), (2, f64::NAN, 1.0)]), Err(StatsError::NonFinite { index: 1, .. })));
        assert!(SiteSums::from_rows(Vec::<(u8, f64, f64)>::new()).is_err());
    }
}
