//! Levene's test for equal variances with Brown-Forsythe (median) centring, k groups,
//! p from Fisher's F with (k - 1, N - k) degrees of freedom
//! (`scipy.stats.levene(center="median")`); the variance star of Table II.

use serde::Serialize;

use super::descriptive::{check_sample, mean, median, pairwise_sum};
use super::distributions::fisher_f_sf;
use super::error::StatsError;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeveneResult {
    /// `None` when every absolute deviation equals its group's mean deviation
    /// (e.g. zero variance in every group): W is 0/0 or x/0.
    pub statistic: Option<f64>,
    pub p: Option<f64>,
    pub df_between: usize,
    pub df_within: usize,
    pub reason: Option<String>,
}

/// Brown-Forsythe-Levene W over `groups` (at least 2, each non-empty, N > k).
pub fn levene_median(groups: &[&[f64]]) -> Result<LeveneResult, StatsError> {
    let k = groups.len();
    if k < 2 {
        return Err(StatsError::TooFewGroups { what: "Levene test".into(), groups: k, needed: 2 });
    }
    for (i, g) in groups.iter().enumerate() {
        check_sample(&format!("Levene test group #{}", i + 1), g, 1)?;
    }
    let total: usize = groups.iter().map(|g| g.len()).sum();
    let (df_between, df_within) = (k - 1, total - k);
    let undefined = |reason: &str| LeveneResult { statistic: None, p: None, df_between, df_within, reason: Some(reason.to_string()) };
    if df_within == 0 {
        return Ok(undefined("every group has one value: no within-group degrees of freedom"));
    }
    let deviations: Vec<Vec<f64>> = groups
        .iter()
        .map(|g| {
            let centre = median(g).unwrap_or_default();
            g.iter().map(|&v| (v - centre).abs()).collect()
        })
        .collect();
    let group_means: Vec<f64> = deviations.iter().map(|z| mean(z).unwrap_or_default()).collect();
    let weighted: Vec<f64> = group_means.iter().zip(groups).map(|(zb, g)| zb * g.len() as f64).collect();
    let grand = pairwise_sum(&weighted) / total as f64;
    let between: Vec<f64> = group_means.iter().zip(groups).map(|(zb, g)| g.len() as f64 * (zb - grand) * (zb - grand)).collect();
    let numerator = df_within as f64 * pairwise_sum(&between);
    let within: f64 = deviations.iter().zip(&group_means).map(|(z, zb)| pairwise_sum(&z.iter().map(|v| (v - zb) * (v - zb)).collect::<Vec<_>>())).sum();
    let denominator = df_between as f64 * within;
    if denominator == 0.0 {
        return Ok(undefined("the absolute deviations from the medians do not vary within any group"));
    }
    let w = numerator / denominator;
    Ok(LeveneResult { statistic: Some(w), p: Some(fisher_f_sf(w, df_between as f64, df_within as f64)?), df_between, df_within, reason: None })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_opt_close, assert_opt_p_close};

    #[test]
    fn matches_scipy_levene_median() {
        for case in &reference::load().levene {
            let groups: Vec<&[f64]> = case.groups.iter().map(Vec::as_slice).collect();
            let got = levene_median(&groups).unwrap();
            assert_opt_close(&case.name, got.statistic, case.statistic, STATISTIC_RELATIVE);
            assert_opt_p_close(&case.name, got.p, case.p);
        }
    }

    #[test]
    fn exact_case_and_bad_input() {
        // Deviations {1,0,1} (mean 2/3) and {2,0,2} (mean 4/3): grand 1, between = 3*(1/9)*2,
        // within = 2/3 + 8/3; W = (4 * 2/3) / (1 * 10/3) = 0.8.
        let got = levene_median(&[&[1.0, 2.0, 3.0], &[0.0, 2.0, 4.0]]).unwrap();
        assert!((got.statistic.unwrap() - 0.8).abs() < 1e-12);
        assert!(matches!(levene_median(&[&[1.0, 2.0]]), Err(StatsError::TooFewGroups { .. })));
        assert!(levene_median(&[&[1.0], &[]]).is_err());
        assert!(levene_median(&[&[1.0], &[2.0]]).unwrap().statistic.is_none());
    }
}
