//! Section V / Fig. 8: Pearson r and p between the insertion success FRACTION m/n and
//! the mean error, and the max error, over the variants of Table III.

use serde::{Deserialize, Serialize};

use super::csv::{header, int_cell, opt_float_cell, opt_text_cell, row};
use super::error::{TablesError, stats_error};
use super::table3::Table3;
use crate::stats::pearson;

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
}

pub fn section5(table3: &Table3) -> Result<Section5, TablesError> {
    let fraction: Vec<f64> = table3.rows.iter().map(|r| r.success_fraction).collect();
    let max_error: Vec<f64> = table3.rows.iter().map(|r| r.max_mm).collect();
    let mean_error: Vec<f64> = table3.rows.iter().map(|r| r.mean_mm).collect();
    let with_max = pearson(&fraction, &max_error).map_err(stats_error("Section V (all variants)"))?;
    let with_mean = pearson(&fraction, &mean_error).map_err(stats_error("Section V (all variants)"))?;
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
        header(&["r_max_error", "p_max_error", "r_mean_error", "p_mean_error", "n", "reason", "power_at_paper_r"])
            + &row(&[
                opt_float_cell(self.r_max_error),
                opt_float_cell(self.p_max_error),
                opt_float_cell(self.r_mean_error),
                opt_float_cell(self.p_mean_error),
                int_cell(self.n),
                opt_text_cell(self.reason.as_deref()),
                opt_float_cell(self.power_at_paper_r),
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
        assert!(s.to_csv().starts_with("r_max_error,p_max_error,r_mean_error,p_mean_error,n,reason,power_at_paper_r\n-1.0,0.0,"));
    }

    #[test]
    fn constant_errors_give_null_with_reason() {
        let t = Table3 { rows: vec![row_of(0.25, 1.0, 2.0), row_of(0.5, 1.0, 2.0), row_of(0.75, 1.0, 2.0)], inputs: Vec::new() };
        let s = section5(&t).unwrap();
        assert_eq!((s.r_max_error, s.p_mean_error), (None, None));
        assert!(s.reason.is_some());
    }
}
