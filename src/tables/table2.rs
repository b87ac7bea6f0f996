//! Table II: rows in `table2_order`, each tested against the previous row (`docs/methods.md`):
//! two-sample KS on the error distributions, Levene (median centring) on the variances
//! (variance star), then Student's pooled t-test when Levene is not significant and
//! Welch's when it is (mean star). The first row's comparison fields are null.

use serde::{Deserialize, Serialize};

use super::csv::{float_cell, header, int_cell, opt_bool_cell, opt_float_cell, opt_text_cell, row, text_cell};
use super::error::{TablesError, stats_error};
use super::inputs::{VariantErrors, alpha, check_errors, is_significant};
use crate::stats::descriptive::{mean, sample_variance};
use crate::stats::{KsMethod, TTestKind, ks_2samp, levene_median, ttest_ind};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2Row {
    pub variant: String,
    pub label: String,
    pub n: usize,
    pub mean_mm: f64,
    /// `None` for a single error (variance needs n >= 2).
    pub variance_mm2: Option<f64>,
    pub ks_statistic: Option<f64>,
    pub ks_p: Option<f64>,
    pub ks_significant: Option<bool>,
    pub ks_method: Option<KsMethod>,
    pub levene_statistic: Option<f64>,
    pub levene_p: Option<f64>,
    pub variance_significant: Option<bool>,
    pub t_test: Option<TTestKind>,
    pub t_statistic: Option<f64>,
    pub t_p: Option<f64>,
    pub t_df: Option<f64>,
    pub mean_significant: Option<bool>,
    /// Why a comparison value is null on a row other than the first.
    pub reason: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2 {
    pub rows: Vec<Table2Row>,
}

pub fn table2(variants: &[VariantErrors], table2_order: &[String], confidence: f64) -> Result<Table2, TablesError> {
    let alpha = alpha(confidence)?;
    let ordered = order_variants(variants, table2_order)?;
    let mut rows: Vec<Table2Row> = Vec::with_capacity(ordered.len());
    let mut previous: Option<Vec<f64>> = None;
    for v in ordered {
        check_errors(v)?;
        let errors = v.errors();
        let mut r = Table2Row {
            variant: v.id.to_string(),
            label: v.label.to_string(),
            n: errors.len(),
            mean_mm: mean(&errors).unwrap_or_default(),
            variance_mm2: sample_variance(&errors),
            ks_statistic: None,
            ks_p: None,
            ks_significant: None,
            ks_method: None,
            levene_statistic: None,
            levene_p: None,
            variance_significant: None,
            t_test: None,
            t_statistic: None,
            t_p: None,
            t_df: None,
            mean_significant: None,
            reason: None,
        };
        if let Some(prev) = &previous {
            compare(&mut r, &errors, prev, alpha)?;
        }
        rows.push(r);
        previous = Some(errors);
    }
    Ok(Table2 { rows })
}

/// Fills in the row's tests of `errors` against the previous row's `prev`.
fn compare(r: &mut Table2Row, errors: &[f64], prev: &[f64], alpha: f64) -> Result<(), TablesError> {
    let ks = ks_2samp(errors, prev).map_err(stats_error(&r.variant))?;
    r.ks_statistic = Some(ks.statistic);
    r.ks_p = Some(ks.p);
    r.ks_significant = Some(ks.p < alpha);
    r.ks_method = Some(ks.method);
    let levene = levene_median(&[errors, prev]).map_err(stats_error(&r.variant))?;
    let variances_differ = is_significant(levene.p, alpha);
    r.levene_statistic = levene.statistic;
    r.levene_p = levene.p;
    r.variance_significant = Some(variances_differ);
    let kind = if variances_differ { TTestKind::Welch } else { TTestKind::Student };
    let t = ttest_ind(errors, prev, kind).map_err(stats_error(&r.variant))?;
    r.t_test = Some(kind);
    r.t_statistic = t.statistic;
    r.t_p = t.p;
    r.t_df = t.df;
    r.mean_significant = Some(is_significant(t.p, alpha));
    let reasons: Vec<String> = [levene.reason.map(|m| format!("Levene: {m}")), t.reason.map(|m| format!("t-test: {m}"))].into_iter().flatten().collect();
    r.reason = (!reasons.is_empty()).then(|| reasons.join("; "));
    Ok(())
}

/// The variants in `order` (by id); each id must exist and appear once.
pub(crate) fn order_variants<'a, 'b>(variants: &'a [VariantErrors<'b>], order: &[String]) -> Result<Vec<&'a VariantErrors<'b>>, TablesError> {
    let mut out: Vec<&VariantErrors> = Vec::with_capacity(order.len());
    for id in order {
        if out.iter().any(|v| v.id == id) {
            return Err(TablesError::DuplicateVariant(id.clone()));
        }
        let found = variants
            .iter()
            .find(|v| v.id == id)
            .ok_or_else(|| TablesError::UnknownVariant { id: id.clone(), known: variants.iter().map(|v| v.id).collect::<Vec<_>>().join(", ") })?;
        out.push(found);
    }
    Ok(out)
}

impl Table2 {
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "variant",
            "label",
            "n",
            "mean_mm",
            "variance_mm2",
            "ks_statistic",
            "ks_p",
            "ks_significant",
            "ks_method",
            "levene_statistic",
            "levene_p",
            "variance_significant",
            "t_test",
            "t_statistic",
            "t_p",
            "t_df",
            "mean_significant",
            "reason",
        ]);
        for r in &self.rows {
            out += &row(&[
                text_cell(&r.variant),
                text_cell(&r.label),
                int_cell(r.n),
                float_cell(r.mean_mm),
                opt_float_cell(r.variance_mm2),
                opt_float_cell(r.ks_statistic),
                opt_float_cell(r.ks_p),
                opt_bool_cell(r.ks_significant),
                opt_text_cell(r.ks_method.map(method_name)),
                opt_float_cell(r.levene_statistic),
                opt_float_cell(r.levene_p),
                opt_bool_cell(r.variance_significant),
                opt_text_cell(r.t_test.map(kind_name)),
                opt_float_cell(r.t_statistic),
                opt_float_cell(r.t_p),
                opt_float_cell(r.t_df),
                opt_bool_cell(r.mean_significant),
                opt_text_cell(r.reason.as_deref()),
            ]);
        }
        out
    }
}

fn method_name(m: KsMethod) -> &'static str {
    match m {
        KsMethod::Exact => "exact",
        KsMethod::Asymp => "asymp",
    }
}

fn kind_name(k: TTestKind) -> &'static str {
    match k {
        TTestKind::Student => "student",
        TTestKind::Welch => "welch",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::ScoredSeating;
    use crate::tables::inputs::seatings;

    fn at_one_mm(variant: &str, errors: &[f64]) -> Vec<ScoredSeating> {
        seatings(variant, errors, &vec![1.0; errors.len()])
    }

    fn ids(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn rows_follow_the_order_and_compare_with_the_previous_row() {
        let wide = at_one_mm("wide", &[0.0, 4.0, 8.0, 12.0, 16.0, 2.0]);
        let narrow = at_one_mm("narrow", &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let shifted = at_one_mm("shifted", &[101.0, 102.0, 103.0, 104.0, 105.0, 106.0]);
        let v =
            [VariantErrors::new("wide", "WIDE", &wide), VariantErrors::new("narrow", "NARROW", &narrow), VariantErrors::new("shifted", "SHIFTED", &shifted)];
        let t = table2(&v, &ids(&["narrow", "shifted", "wide"]), 0.95).unwrap();
        let names: Vec<&str> = t.rows.iter().map(|r| r.variant.as_str()).collect();
        assert_eq!(names, ["narrow", "shifted", "wide"]);
        let first = &t.rows[0];
        assert_eq!((first.ks_p, first.t_test, first.mean_significant), (None, None, None));
        assert_eq!(first.mean_mm, 3.5);
        assert_eq!(first.variance_mm2, Some(3.5));
        // shifted vs narrow: same spread, disjoint: KS D = 1 with p = 2/C(12,6) = 1/462.
        let second = &t.rows[1];
        assert_eq!(second.ks_statistic, Some(1.0));
        assert!((second.ks_p.unwrap() - 1.0 / 462.0).abs() < 1e-15);
        assert_eq!(second.ks_significant, Some(true));
        assert_eq!(second.levene_statistic, Some(0.0));
        assert_eq!((second.variance_significant, second.t_test), (Some(false), Some(TTestKind::Student)));
        assert_eq!(second.mean_significant, Some(true));
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["rows"][1]["t_test"], "student");
        assert_eq!(json["rows"][0]["ks_p"], serde_json::Value::Null);
        let csv = t.to_csv();
        assert_eq!(csv.lines().count(), 4);
        assert!(csv.lines().nth(1).unwrap().starts_with("narrow,NARROW,6,3.5,3.5,,,,,"));
    }

    #[test]
    fn welch_when_levene_is_significant() {
        let tight: Vec<f64> = (0..40).map(|i| 1.0 + 0.001 * i as f64).collect();
        let loose: Vec<f64> = (0..40).map(|i| 1.0 + 0.5 * i as f64).collect();
        let (tight, loose) = (at_one_mm("tight", &tight), at_one_mm("loose", &loose));
        let v = [VariantErrors::new("tight", "TIGHT", &tight), VariantErrors::new("loose", "LOOSE", &loose)];
        let t = table2(&v, &ids(&["tight", "loose"]), 0.95).unwrap();
        assert_eq!(t.rows[1].variance_significant, Some(true));
        assert_eq!(t.rows[1].t_test, Some(TTestKind::Welch));
    }

    #[test]
    fn unknown_or_repeated_variant() {
        let a = at_one_mm("a", &[1.0, 2.0]);
        let v = [VariantErrors::new("a", "A", &a)];
        let err = table2(&v, &ids(&["b"]), 0.95).unwrap_err();
        assert_eq!(err.to_string(), "table2_order names variant 'b', which is not among the variants (a)");
        assert!(matches!(table2(&v, &ids(&["a", "a"]), 0.95), Err(TablesError::DuplicateVariant(_))));
    }
}
