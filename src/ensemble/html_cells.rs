//! Cells the ensemble page's sections share: millimetres, percentages, a rate with its
//! interval.

use crate::formats::ensemble_summary::Rate;

pub fn percent(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// A rate as three cells: the count of its total, the percentage and the interval.
pub fn rate_cells(rate: &Rate) -> String {
    format!(
        "<td class=\"num\">{} of {}</td><td class=\"num\">{}</td><td class=\"num\">{} – {}</td>",
        rate.count,
        rate.of,
        percent(rate.fraction),
        percent(rate.ci[0]),
        percent(rate.ci[1])
    )
}

pub fn mm(x: f64) -> String {
    if x.is_finite() { format!("{x:.3}") } else { "n/a".into() }
}
