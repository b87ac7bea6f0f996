//! Section V / Fig. 8: Pearson r and p between the insertion success FRACTION m/n and
//! the mean error, and the max error, over the variants of Table III; and whether the
//! two correlations differ (Meng, Rosenthal & Rubin's test of dependent correlations:
//! both share the success fraction and come from the same variants).

use serde::{Deserialize, Serialize};

use super::csv::{header, int_cell, opt_float_cell, opt_text_cell, row};
use super::error::{TablesError, stats_error};
use super::table3::Table3;
use crate::stats::{meng_rosenthal_rubin, pearson};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Section5 {
    pub r_max_error: Option<f64>,
    pub p_max_error: Option<f64>,
    pub r_mean_error: Option<f64>,
    pub p_mean_error: Option<f64>,
    pub n: usize,
    pub reason: Option<String>,
    /// Power of the two-sided test of r (max error) with these `n` points, at the paper's
    /// r, at level 1 − confidence (Fisher z approximation); `None` without the paper's r.
    #[serde(default)]
    pub power_at_paper_r: Option<f64>,
    /// |r_max_error| against |r_mean_error|; `None` where the test is undefined (fewer
    /// than 4 variants, a correlation of ±1, or max and mean error perfectly correlated).
    #[serde(default)]
    pub dependent_correlations: Option<DependentCorrelationsTest>,
}

/// The test of "success correlates as strongly with max error as with mean error".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DependentCorrelationsTest {
    /// "meng-rosenthal-rubin"
    pub test: String,
    /// Pearson r of max against mean error over the same variants.
    pub r_max_mean: f64,
    /// The statistic for |r_max_error| − |r_mean_error|: positive when success follows
    /// max error more closely. Each correlation's sign is folded into its error variable
    /// first, which flips `r_max_mean`'s sign in the formula when the two signs differ.
    pub z: f64,
    /// Two-sided.
    pub p: f64,
}

pub const DEPENDENT_CORRELATIONS_TEST: &str = "meng-rosenthal-rubin";

/// The test of |r_max| = |r_mean| over `n` variants whose max and mean errors correlate
/// by `r_max_mean`.
fn dependent_correlations(
    r_max: Option<f64>,
    r_mean: Option<f64>,
    r_max_mean: Option<f64>,
    n: usize,
) -> Result<Option<DependentCorrelationsTest>, TablesError> {
    let (Some(r1), Some(r2), Some(rx)) = (r_max, r_mean, r_max_mean) else { return Ok(None) };
    // Comparing strengths: flip an error variable's sign where its correlation is negative.
    let sign = |r: f64| if r < 0.0 { -1.0 } else { 1.0 };
    let folded = sign(r1) * sign(r2) * rx;
    let test = meng_rosenthal_rubin(r1.abs(), r2.abs(), folded, n).map_err(stats_error("Section V (dependent correlations)"))?;
    Ok(test.map(|t| DependentCorrelationsTest { test: DEPENDENT_CORRELATIONS_TEST.to_string(), r_max_mean: rx, z: t.z, p: t.p }))
}

pub fn section5(table3: &Table3) -> Result<Section5, TablesError> {
    let fraction: Vec<f64> = table3.rows.iter().map(|r| r.success_fraction).collect();
    let max_error: Vec<f64> = table3.rows.iter().map(|r| r.max_mm).collect();
    let mean_error: Vec<f64> = table3.rows.iter().map(|r| r.mean_mm).collect();
    let with_max = pearson(&fraction, &max_error).map_err(stats_error("Section V (all variants)"))?;
    let with_mean = pearson(&fraction, &mean_error).map_err(stats_error("Section V (all variants)"))?;
    let max_with_mean = pearson(&max_error, &mean_error).map_err(stats_error("Section V (max against mean error)"))?;
    let reasons: Vec<String> =
        [with_max.reason.map(|m| format!("max error: {m}")), with_mean.reason.map(|m| format!("mean error: {m}"))].into_iter().flatten().collect();
    Ok(Section5 {
        r_max_error: with_max.r,
        p_max_error: with_max.p,
        r_mean_error: with_mean.r,
        p_mean_error: with_mean.p,
        n: fraction.len(),
        reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
        power_at_paper_r: None,
        dependent_correlations: dependent_correlations(with_max.r, with_mean.r, max_with_mean.r, fraction.len())?,
    })
}

/// Below this power a test cannot decide: a non-significant result is not evidence
/// against the claim.
pub const DECISIVE_POWER: f64 = 0.8;

impl Section5 {
    /// With the power of its max-error test at the paper's r.
    pub fn with_power(mut self, paper_r: Option<f64>, confidence: f64) -> Result<Section5, TablesError> {
        self.power_at_paper_r = match paper_r {
            Some(r) => crate::stats::pearson_power(r, self.n, 1.0 - confidence).map_err(stats_error("Section V power"))?,
            None => None,
        };
        Ok(self)
    }
}

impl Section5 {
    pub fn to_csv(&self) -> String {
        let dependent = self.dependent_correlations.as_ref();
        header(&["r_max_error", "p_max_error", "r_mean_error", "p_mean_error", "n", "reason", "power_at_paper_r", "r_max_mean", "mrr_z", "mrr_p"])
            + &row(&[
                opt_float_cell(self.r_max_error),
                opt_float_cell(self.p_max_error),
                opt_float_cell(self.r_mean_error),
                opt_float_cell(self.p_mean_error),
                int_cell(self.n),
                opt_text_cell(self.reason.as_deref()),
                opt_float_cell(self.power_at_paper_r),
                opt_float_cell(dependent.map(|d| d.r_max_mean)),
                opt_float_cell(dependent.map(|d| d.z)),
                opt_float_cell(dependent.map(|d| d.p)),
            ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::table3::Table3Row;

    fn row_of(fraction: f64, mean_mm: f64, max_mm: f64) -> Table3Row {
        Table3Row {
            variant: "v".into(),
            label: "v".into(),
            trials: 4,
            successes: (fraction * 4.0) as usize,
            success_fraction: fraction,
            mean_mm,
            max_mm,
            ps: 0.0,
            ps_display: "0.000".into(),
            conover_statistic: None,
            conover_p: None,
            significant: None,
        }
    }

    #[test]
    fn correlates_fraction_with_errors() {
        // max falls linearly with the fraction (r = -1); mean is a V (r = 0, p = 1 for n = 4).
        let t = Table3 { inputs: Vec::new(), rows: vec![row_of(0.25, 2.0, 4.0), row_of(0.5, 1.0, 3.0), row_of(0.75, 1.0, 2.0), row_of(1.0, 2.0, 1.0)] };
        let s = section5(&t).unwrap();
        assert_eq!((s.r_max_error, s.p_max_error), (Some(-1.0), Some(0.0)));
        assert!(s.r_mean_error.unwrap().abs() < 1e-15);
        assert!((s.p_mean_error.unwrap() - 1.0).abs() < 1e-12);
        let json = serde_json::to_value(&s).unwrap();
        for key in ["r_max_error", "p_max_error", "r_mean_error", "p_mean_error"] {
            assert!(json.get(key).is_some());
        }
        assert!(s.to_csv().starts_with("r_max_error,p_max_error,r_mean_error,p_mean_error,n,reason,power_at_paper_r,r_max_mean,mrr_z,mrr_p\n-1.0,0.0,"));
        // r_max = -1: Fisher's z is infinite, the comparison undefined.
        assert_eq!(s.dependent_correlations, None);
    }

    #[test]
    fn the_two_correlations_are_compared_by_their_strength() {
        // Success follows max error closely and mean error loosely, both negatively.
        let rows = [(0.3, 0.9, 3.0), (0.45, 0.5, 2.6), (0.6, 0.8, 2.1), (0.7, 0.4, 1.9), (0.8, 0.7, 1.5), (0.9, 0.45, 1.2), (0.95, 0.6, 1.0)];
        let t = Table3 { inputs: Vec::new(), rows: rows.iter().map(|&(f, mean, max)| row_of(f, mean, max)).collect() };
        let s = section5(&t).unwrap();
        let (r1, r2) = (s.r_max_error.unwrap(), s.r_mean_error.unwrap());
        assert!(r1 < 0.0 && r2 < 0.0 && r1.abs() > r2.abs());
        let d = s.dependent_correlations.clone().unwrap();
        assert_eq!(d.test, "meng-rosenthal-rubin");
        let means: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let maxes: Vec<f64> = rows.iter().map(|r| r.2).collect();
        assert_eq!(Some(d.r_max_mean), pearson(&maxes, &means).unwrap().r);
        // Both negative: the same as the formula on |r| with r_x unchanged, z > 0.
        let direct = meng_rosenthal_rubin(r1.abs(), r2.abs(), d.r_max_mean, 7).unwrap().unwrap();
        assert_eq!((d.z, d.p), (direct.z, direct.p));
        assert!(d.z > 0.0);
        let json = serde_json::to_value(&s).unwrap();
        for key in ["test", "r_max_mean", "z", "p"] {
            assert!(json["dependent_correlations"].get(key).is_some(), "{key}");
        }
    }

    #[test]
    fn constant_errors_give_null_with_reason() {
        let t = Table3 { rows: vec![row_of(0.25, 1.0, 2.0), row_of(0.5, 1.0, 2.0), row_of(0.75, 1.0, 2.0)], inputs: Vec::new() };
        let s = section5(&t).unwrap();
        assert_eq!((s.r_max_error, s.p_mean_error), (None, None));
        assert!(s.reason.is_some());
    }
}
