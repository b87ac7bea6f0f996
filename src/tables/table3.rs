//! Table III: peg-in-hole success, rows by increasing PS (ties keep experiment order; the
//! capture model's table keeps the dataset table's order, so its stars test the same pairs):
//! mean and max error, PS = one-sided Clopper-Pearson lower bound at CL, eq. (18)
//! (unrounded, and rounded up to 3 decimals for display), and Conover's exact
//! discrete KS test of the row's Bernoulli outcomes against Bernoulli(m/n) of the
//! previous row, two-sided (`docs/methods.md`). The first row has no comparison.

use serde::{Deserialize, Serialize};

use super::csv::{float_cell, header, int_cell, opt_bool_cell, opt_float_cell, row, text_cell};
use super::error::{TablesError, stats_error};
use super::inputs::{PegCounts, VariantErrors, alpha, check_errors};
use crate::stats::descriptive::{max, mean};
use crate::stats::{conover_bernoulli, ps_display, ps_lower_bound};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table3Row {
    pub variant: String,
    pub label: String,
    pub trials: usize,
    pub successes: usize,
    pub success_fraction: f64,
    pub mean_mm: f64,
    pub max_mm: f64,
    pub ps: f64,
    pub ps_display: String,
    pub conover_statistic: Option<f64>,
    pub conover_p: Option<f64>,
    pub significant: Option<bool>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table3 {
    pub rows: Vec<Table3Row>,
    /// Fields whose values came from the paper rather than from the run (peg outcomes
    /// reconstructed from the paper's counts fix the successes, and so PS and the stars).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<String>,
}

/// One row per variant (every variant needs exactly one `PegCounts`), by increasing PS.
pub fn table3(variants: &[VariantErrors], pegs: &[PegCounts], confidence: f64) -> Result<Table3, TablesError> {
    table3_in_order(variants, pegs, confidence, None)
}

/// As [`table3`], the rows in `order` (variant ids) when given, so that each row's test
/// compares the same pair of variants as another Table III with that order; variants
/// missing from `order` follow by PS.
pub fn table3_in_order(variants: &[VariantErrors], pegs: &[PegCounts], confidence: f64, order: Option<&[String]>) -> Result<Table3, TablesError> {
    let alpha = alpha(confidence)?;
    if let Some(p) = pegs.iter().find(|p| !variants.iter().any(|v| v.id == p.variant)) {
        return Err(TablesError::UnknownPegVariant(p.variant.clone()));
    }
    let mut rows = Vec::with_capacity(variants.len());
    for v in variants {
        check_errors(v)?;
        let mut matching = pegs.iter().filter(|p| p.variant == v.id);
        let (Some(peg), None) = (matching.next(), matching.next()) else {
            return Err(TablesError::PegCountsMissing(v.id.to_string()));
        };
        let ps = ps_lower_bound(peg.trials, peg.successes, confidence).map_err(stats_error(v.id))?;
        let errors = v.errors();
        rows.push(Table3Row {
            variant: v.id.to_string(),
            label: v.label.to_string(),
            trials: peg.trials,
            successes: peg.successes,
            success_fraction: peg.successes as f64 / peg.trials as f64,
            mean_mm: mean(&errors).unwrap_or_default(),
            max_mm: max(&errors).unwrap_or_default(),
            ps,
            ps_display: ps_display(ps),
            conover_statistic: None,
            conover_p: None,
            significant: None,
        });
    }
    // Stable: equal PS keep experiment order.
    rows.sort_by(|a, b| a.ps.total_cmp(&b.ps));
    if let Some(order) = order {
        let position = |id: &str| order.iter().position(|o| o == id).unwrap_or(order.len());
        rows.sort_by_key(|r| position(&r.variant));
    }
    for i in 1..rows.len() {
        let null_p = rows[i - 1].success_fraction;
        let r = &mut rows[i];
        let test = conover_bernoulli(r.trials, r.successes, null_p).map_err(stats_error(&r.variant))?;
        r.conover_statistic = Some(test.statistic);
        r.conover_p = Some(test.p);
        r.significant = Some(test.p < alpha);
    }
    Ok(Table3 { rows, inputs: Vec::new() })
}

impl Table3 {
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "variant",
            "label",
            "trials",
            "successes",
            "success_fraction",
            "mean_mm",
            "max_mm",
            "ps",
            "ps_display",
            "conover_statistic",
            "conover_p",
            "significant",
        ]);
        for r in &self.rows {
            out += &row(&[
                text_cell(&r.variant),
                text_cell(&r.label),
                int_cell(r.trials),
                int_cell(r.successes),
                float_cell(r.success_fraction),
                float_cell(r.mean_mm),
                float_cell(r.max_mm),
                float_cell(r.ps),
                text_cell(&r.ps_display),
                opt_float_cell(r.conover_statistic),
                opt_float_cell(r.conover_p),
                opt_bool_cell(r.significant),
            ]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::inputs::seatings;

    fn peg(id: &str, successes: usize) -> PegCounts {
        PegCounts { variant: id.into(), trials: 160, successes }
    }

    #[test]
    fn ordered_by_ps_with_ties_in_experiment_order() {
        let (a, b) = (seatings("a", &[1.0, 3.0], &[1.0, 1.0]), seatings("b", &[0.5], &[1.0]));
        let (c, d) = (seatings("c", &[0.2], &[1.0]), seatings("d", &[0.4], &[1.0]));
        let v = [VariantErrors::new("a", "a", &a), VariantErrors::new("b", "b", &b), VariantErrors::new("c", "c", &c), VariantErrors::new("d", "d", &d)];
        let pegs = vec![peg("a", 160), peg("b", 79), peg("c", 105), peg("d", 160)];
        let t = table3(&v, &pegs, 0.95).unwrap();
        let names: Vec<&str> = t.rows.iter().map(|r| r.variant.as_str()).collect();
        assert_eq!(names, ["b", "c", "a", "d"]);
        assert_eq!(t.rows[0].significant, None);
        assert_eq!(t.rows[0].ps_display, "0.427");
        assert_eq!((t.rows[2].mean_mm, t.rows[2].max_mm), (2.0, 3.0));
        assert_eq!(t.rows[1].significant, Some(true));
        // 160/160 against 160/160: D = 0, p = 1.
        assert_eq!((t.rows[3].conover_p, t.rows[3].significant), (Some(1.0), Some(false)));
        let json = serde_json::to_value(&t).unwrap();
        for key in ["variant", "label", "trials", "successes", "mean_mm", "max_mm", "ps", "ps_display", "conover_p", "significant"] {
            assert!(json["rows"][0].get(key).is_some(), "missing {key}");
        }
        assert!(t.to_csv().lines().nth(1).unwrap().starts_with("b,b,160,79,0.49375,0.5,0.5,"));
    }

    #[test]
    fn a_given_order_keeps_its_rows_and_tests_those_pairs() {
        let (a, b, c) = (seatings("a", &[1.0], &[1.0]), seatings("b", &[0.5], &[1.0]), seatings("c", &[0.2], &[1.0]));
        let v = [VariantErrors::new("a", "a", &a), VariantErrors::new("b", "b", &b), VariantErrors::new("c", "c", &c)];
        // By PS the rows would read b, c, a; the other table's order is a, b, c.
        let pegs = vec![peg("a", 160), peg("b", 79), peg("c", 105)];
        let order: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
        let t = table3_in_order(&v, &pegs, 0.95, Some(&order)).unwrap();
        let names: Vec<&str> = t.rows.iter().map(|r| r.variant.as_str()).collect();
        assert_eq!(names, ["a", "b", "c"]);
        // b is tested against a (160/160), not against nothing.
        let against_a = conover_bernoulli(160, 79, 1.0).unwrap().p;
        assert_eq!(t.rows[1].conover_p, Some(against_a));
    }

    #[test]
    fn peg_counts_must_match_variants() {
        let a = seatings("a", &[1.0], &[1.0]);
        let v = [VariantErrors::new("a", "a", &a)];
        assert!(matches!(table3(&v, &[], 0.95), Err(TablesError::PegCountsMissing(_))));
        assert!(matches!(table3(&v, &[peg("a", 1), peg("z", 1)], 0.95), Err(TablesError::UnknownPegVariant(_))));
        assert!(matches!(table3(&v, &[peg("a", 1), peg("a", 2)], 0.95), Err(TablesError::PegCountsMissing(_))));
        assert!(matches!(table3(&v, &[peg("a", 161)], 0.95), Err(TablesError::Stats { .. })));
    }
}
