//! Table II's adjacent rows compared like for like (each pair on the sites where both have
//! a held-out score), Holm over the adjacent rows (`tables::contrasts`), as a table and a
//! sentence.

use super::cells::{Table, align_headers, header, header_titled, number_cell, text_cell};
use super::model::ReportModel;
use crate::format::{fixed, p_value};
use crate::tables::contrasts::{Contrast, family};
use crate::tables::like_for_like::Lean;

fn interval(ci: [f64; 2]) -> String {
    format!("[{}, {}]", fixed(ci[0], 3), fixed(ci[1], 3))
}

/// Table II's adjacent rows as a family: (row, previous row).
fn adjacent_rows(model: &ReportModel) -> Vec<(&str, &str)> {
    model.table2.windows(2).map(|w| (w[1].variant.as_str(), w[0].variant.as_str())).collect()
}

/// The plain sentence and the table of Table II's adjacent rows compared like for like.
pub fn adjacent(model: &ReportModel) -> Option<(String, Table)> {
    model.like_for_like.as_ref()?;
    let rows = adjacent_rows(model);
    let alpha = 1.0 - model.experiment.confidence;
    let contrasts = family(model.like_for_like.as_ref(), &rows, alpha);
    let assessable: Vec<&Contrast> = contrasts.iter().flatten().filter(|c| c.pair.assessable).collect();
    let significant: Vec<String> = assessable
        .iter()
        .filter(|c| c.significant)
        .map(|c| {
            let lean = match c.pair.lean() {
                Some(Lean::Lower) => "lower",
                Some(Lean::Higher) => "higher",
                None => "no direction: the rank sums and the mean disagree",
            };
            format!("{} ({lean})", c.pair.a_label)
        })
        .collect();
    let counts: Vec<String> = contrasts.iter().flatten().map(|c| c.pair.n_sites.to_string()).collect();
    let plain = format!(
        "Held-out and like for like (each pair of adjacent Table II rows on the sites neither trained on, paired per site, Holm over \
         the {} adjacent rows): {} of them have at least 3 common sites ({} sites per pair), {} significant{}.",
        rows.len(),
        assessable.len(),
        counts.join(", "),
        significant.len(),
        if significant.is_empty() { String::new() } else { format!(": {}", significant.join(", ")) }
    );
    let mut notes = Vec::new();
    let dash = || number_cell("-".to_string(), false);
    let table_rows = rows
        .iter()
        .zip(&contrasts)
        .map(|(&(row, previous), c)| {
            let label = super::cells::label_of(model, row);
            let against = text_cell(super::cells::label_of(model, previous));
            let Some(c) = c else {
                notes.push(format!("{label}: no like-for-like comparison."));
                return vec![text_cell(label), against, dash(), dash(), dash(), dash(), dash(), dash(), dash()];
            };
            let p = &c.pair;
            if let Some(reason) = p.reason.as_ref() {
                notes.push(format!("{label}: {reason}."));
            }
            let mm = |x: Option<f64>| number_cell(x.map_or("-".to_string(), |v| fixed(v, 3)), false);
            vec![
                text_cell(label),
                against,
                number_cell(p.n_sites.to_string(), false),
                mm(p.a_mean_mm),
                mm(p.b_mean_mm),
                mm(p.mean_diff_mm),
                number_cell(p.diff_ci.map_or("-".to_string(), interval), false),
                number_cell(if p.assessable { p_value(p.wilcoxon_p) } else { "-".to_string() }, false),
                number_cell(if p.assessable { crate::format::p_value_at(c.holm_p, alpha) } else { "-".to_string() }, c.significant),
            ]
        })
        .collect();
    let table = Table {
        id: "like-for-like".into(),
        headers: vec![
            header("Registration method"),
            header("against"),
            header_titled("common sites", "sites where both have a held-out score: neither trained there, or a refit without the site scored it"),
            header_titled("this row (mm)", "mean over the common sites of its per-site held-out means"),
            header_titled("previous (mm)", "the same for the previous row"),
            header_titled("difference (mm)", "mean over the common sites of this row minus the previous"),
            header_titled("site interval", "percentile interval of the difference, sites resampled"),
            header_titled("Wilcoxon p", "signed-rank on the per-site held-out means"),
            header_titled("Holm p", "Wilcoxon p adjusted over the adjacent rows; star: significant"),
        ],
        rows: table_rows,
        notes,
    };
    Some((plain, align_headers(table)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_adjacent_rows_table_has_one_row_per_pair_of_rows() {
        let model = ReportModel::example_with_like_for_like();
        let (plain, table) = adjacent(&model).unwrap();
        assert_eq!(table.rows.len(), model.table2.len() - 1);
        assert!(plain.contains("Holm over the 6 adjacent rows"), "{plain}");
        assert!(adjacent(&ReportModel::example()).is_none());
    }
}
