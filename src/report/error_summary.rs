//! Descriptive numbers of one variant's errors, for the error summary table, Fig. 6 and
//! the error maps. The inferential statistics come from `stats`; these only describe.

use std::collections::BTreeMap;

use super::model::ReportModel;
use crate::registration::ScoredSeating;

#[derive(Debug, Clone, PartialEq)]
pub struct ErrorSummary {
    pub n: usize,
    pub min: f64,
    pub median: f64,
    pub mean: f64,
    pub max: f64,
    pub rms: f64,
}

impl ErrorSummary {
    /// `None` for an empty set of errors. Mean and median are `stats::descriptive`'s, the
    /// ones Table II reports, so no column disagrees with it in the last bits.
    pub fn of(errors: &[f64]) -> Option<ErrorSummary> {
        use crate::stats::descriptive::{max, mean, median, min, pairwise_sum};
        let squares: Vec<f64> = errors.iter().map(|e| e * e).collect();
        Some(ErrorSummary {
            n: errors.len(),
            min: min(errors)?,
            median: median(errors)?,
            mean: mean(errors)?,
            max: max(errors)?,
            rms: (pairwise_sum(&squares) / errors.len() as f64).sqrt(),
        })
    }
}

/// The scored seatings of a variant, in model order.
pub fn seatings_of<'a>(model: &'a ReportModel, variant: &'a str) -> impl Iterator<Item = &'a ScoredSeating> {
    model.errors.iter().filter(move |s| s.variant == variant)
}

/// The translation errors of a variant, in model order (empty for an unknown variant).
pub fn errors_of(model: &ReportModel, variant: &str) -> Vec<f64> {
    seatings_of(model, variant).map(|s| s.e_mm).collect()
}

/// Mean error per site (over reps), in first-seen order of the sites.
pub fn mean_error_per_site<'a>(seatings: impl Iterator<Item = &'a ScoredSeating>) -> Vec<(String, f64)> {
    let mut order: Vec<String> = Vec::new();
    let mut sums: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
    for row in seatings {
        let entry = sums.entry(row.site.as_str()).or_insert_with(|| {
            order.push(row.site.to_string());
            (0.0, 0)
        });
        entry.0 += row.e_mm;
        entry.1 += 1;
    }
    order.into_iter().filter_map(|site| sums.get(site.as_str()).map(|&(sum, count)| (site.clone(), sum / count as f64))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let s = ErrorSummary::of(&[3.0, 1.0, 2.0, 4.0]).unwrap();
        assert_eq!((s.n, s.min, s.max), (4, 1.0, 4.0));
        assert!((s.median - 2.5).abs() < 1e-12);
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert!((s.rms - 7.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(ErrorSummary::of(&[2.0, 9.0, 1.0]).unwrap().median, 2.0);
        assert!(ErrorSummary::of(&[]).is_none());
    }

    #[test]
    fn site_means_average_the_reps() {
        let model = ReportModel::example();
        let means = mean_error_per_site(seatings_of(&model, "small-3pt"));
        assert_eq!(means.len(), 16);
        let s01: Vec<f64> = seatings_of(&model, "small-3pt").filter(|r| r.site == "S01").map(|r| r.e_mm).collect();
        assert!((means[0].1 - s01.iter().sum::<f64>() / s01.len() as f64).abs() < 1e-12);
    }
}
