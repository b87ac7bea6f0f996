//! Table I: Pearson correlation of translation error with distance from the origin of
//! N, per variant, in experiment order (`docs/methods.md`). Fewer than three scored
//! seatings give no r, with the reason, as a constant variable does.

use serde::{Deserialize, Serialize};

use super::csv::{bool_cell, header, int_cell, opt_float_cell, opt_text_cell, row, text_cell};
use super::error::{TablesError, stats_error};
use super::inputs::{VariantErrors, alpha, check_errors, is_significant};
use crate::stats::pearson;

/// Below this many scored seatings r is null: two points always lie on a line (r = ±1
/// whatever the data), and one has no correlation at all.
pub const MIN_SEATINGS_FOR_R: usize = 3;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Row {
    pub variant: String,
    pub label: String,
    pub n: usize,
    pub r: Option<f64>,
    pub p: Option<f64>,
    pub significant: bool,
    pub reason: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1 {
    pub rows: Vec<Table1Row>,
}

pub fn table1(variants: &[VariantErrors], confidence: f64) -> Result<Table1, TablesError> {
    let alpha = alpha(confidence)?;
    let rows = variants
        .iter()
        .map(|v| {
            check_errors(v)?;
            let n = v.seatings.len();
            if n < MIN_SEATINGS_FOR_R {
                let reason = format!("{n} scored seating{}: a correlation needs at least {MIN_SEATINGS_FOR_R}", if n == 1 { "" } else { "s" });
                return Ok(Table1Row { variant: v.id.to_string(), label: v.label.to_string(), n, r: None, p: None, significant: false, reason: Some(reason) });
            }
            let result = pearson(&v.errors(), &v.distances()).map_err(stats_error(v.id))?;
            Ok(Table1Row {
                variant: v.id.to_string(),
                label: v.label.to_string(),
                n: v.seatings.len(),
                r: result.r,
                p: result.p,
                significant: is_significant(result.p, alpha),
                reason: result.reason,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(Table1 { rows })
}

impl Table1 {
    pub fn to_csv(&self) -> String {
        let mut out = header(&["variant", "label", "n", "r", "p", "significant", "reason"]);
        for r in &self.rows {
            out += &row(&[
                text_cell(&r.variant),
                text_cell(&r.label),
                int_cell(r.n),
                opt_float_cell(r.r),
                opt_float_cell(r.p),
                bool_cell(r.significant),
                opt_text_cell(r.reason.as_deref()),
            ]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::inputs::seatings;

    #[test]
    fn rows_in_experiment_order_with_stars_and_json_shape() {
        let linear = seatings("linear", &[1.0, 2.0, 3.0, 4.5], &[10.0, 20.0, 30.0, 45.0]);
        let flat = seatings("flat", &[1.0, 1.0, 1.0, 1.0], &[10.0, 20.0, 30.0, 40.0]);
        let vee = seatings("v", &[1.0, 1.0, 2.0, 2.0], &[-1.0, 1.0, -2.0, 2.0]);
        let v =
            [VariantErrors::new("linear", "linear label", &linear), VariantErrors::new("flat", "flat label", &flat), VariantErrors::new("v", "v label", &vee)];
        let t = table1(&v, 0.95).unwrap();
        // errors = distances / 10 exactly: r = 1 up to rounding, p vanishes.
        assert!((t.rows[0].r.unwrap() - 1.0).abs() < 1e-15);
        assert!(t.rows[0].p.unwrap() < 1e-12);
        assert!(t.rows[0].significant);
        assert_eq!((t.rows[1].r, t.rows[1].significant), (None, false));
        assert!(t.rows[1].reason.is_some());
        // n = 4: p = 1 - |r| exactly, r = 0 here.
        assert!((t.rows[2].p.unwrap() - 1.0).abs() < 1e-12 && !t.rows[2].significant);
        let json = serde_json::to_value(&t).unwrap();
        let first = &json["rows"][0];
        for key in ["variant", "label", "n", "r", "p", "significant"] {
            assert!(first.get(key).is_some(), "missing {key}");
        }
        assert_eq!(json["rows"][1]["r"], serde_json::Value::Null);
        let csv = t.to_csv();
        assert!(csv.starts_with("variant,label,n,r,p,significant,reason\nlinear,linear label,4,"));
        assert!(csv.lines().nth(2).unwrap().ends_with(",,false,x is constant: the correlation is undefined"));
    }

    #[test]
    fn fewer_than_three_seatings_give_no_r_but_a_reason() {
        for (errors, distances) in [(&[0.4][..], &[10.0][..]), (&[0.4, 0.5][..], &[10.0, 20.0][..])] {
            let few = seatings("few", errors, distances);
            let t = table1(&[VariantErrors::new("few", "few", &few)], 0.95).unwrap();
            let row = &t.rows[0];
            assert_eq!((row.n, row.r, row.p, row.significant), (errors.len(), None, None, false));
            assert!(row.reason.as_deref().unwrap().contains("at least 3"), "{:?}", row.reason);
        }
    }

    #[test]
    fn bad_input() {
        let v = [VariantErrors::new("a", "a", &[])];
        assert!(matches!(table1(&v, 0.95), Err(TablesError::NoErrors(_))));
        let three = seatings("a", &[1.0, 2.0, 3.0], &[1.0, 2.0, 4.0]);
        let v = [VariantErrors::new("a", "a", &three)];
        assert!(matches!(table1(&v, 1.5), Err(TablesError::BadConfidence(_))));
    }
}
